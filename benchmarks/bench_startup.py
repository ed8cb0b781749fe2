"""
Start-up and whole-process speed: what a user waits for.

Every command and node run as a process and timed from its exec, each against its baseline in
the same run.

    python benchmarks/bench_startup.py [--repeats 9] [--long-repeats 3] [--only short,nodes,long]

1. A short run: `arm-control simulate --duration 1 --json` against `python -c "import numpy"`
   plus the run itself (`command_line.main` of the same arguments, timed in this process once its
   imports are done). Targets: at most 0.5 s, and at most 1.5 times the two together.
2. Each node from exec to its first message: the plant (lockstep, config/arm.yaml) to its first
   joint_states (it starts once it sees a controller: this process subscribes to its states and
   publishes commands, none sent), the controller (arm.yaml, whose type is pd; and
   ctc_controller) to its first command after a state (this process sends states from the
   moment it sees the controller's subscription, every 10 ms until a command comes), the
   reference to its first joint_trajectory (taken transient local). Each node runs its
   executable's own main() through a wrapper that notes, on CLOCK_MONOTONIC, when its module
   has been imported: the share that is imports is (imported - exec) / (first message - exec),
   the interpreter's own start included (it starts twice here: the ROS wheels' bootstrapper re-
   executes python to set LD_LIBRARY_PATH). No target: the figures are printed.
3. Long runs: the source's 20 s PD+G sine run, `arm-control simulate --controller pdg
   --reference sine --duration 20 --metrics-from 2 --json`, against benchmarks/pc_pdg_sine.py
   (python-control's plain script of the same closed loop: continuous law, nlsys,
   input_output_response over 1 kHz points), and both again over 300 s. Targets: the package
   3 times faster at 20 s, 1.5 times at 300 s. Their max |e| is printed side by side.

Clocks: wall (time.monotonic, from just before the exec to the exit, or to the message's
receipt for a node) and CPU (user + system of the process, from getrusage of the waited child,
or /proc/<pid>/stat at the message for a node). Each figure is the median of the repeats, the
commands compared run in turn within each repeat; the load average is printed before and after
each case, and each target is judged on both clocks. The children run with Python's bytecode
cache (PYTHONDONTWRITEBYTECODE taken out of their environment, as a user's installation has
it), after one run each that writes it. rclpy runs with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
in a ROS domain of 191-199 (the lock file of test/conftest.py held, so no test takes it).
"""

import os
import sys

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'      # before rclpy: loopback only

import argparse  # noqa: E402
import contextlib  # noqa: E402
import fcntl  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.dirname(sys.executable)
CONFIG = os.path.join(ROOT, 'config', 'arm.yaml')
SHORT = ['simulate', '--duration', '1', '--json']
LONG = ['simulate', '--controller', 'pdg', '--reference', 'sine', '--metrics-from', '2',
        '--json', '--duration']
# A node's own main(), as its executable calls it, with the time its module was imported.
WRAPPER = """
import time
import importlib, sys
module, name = sys.argv[1].split(':')
main = getattr(importlib.import_module(module), name)
print('imported at', time.monotonic(), file=sys.stderr, flush=True)
sys.argv = sys.argv[2:]
sys.exit(main())
"""
NODES = {   # case: (entry point, executable name, first message)
    'plant': ('arm_control.nodes.plant:main', 'plant', 'joint_states'),
    'controller (pd)': ('arm_control.nodes.controller:main', 'controller', 'command'),
    'ctc_controller': ('arm_control.nodes.controller:ctc_main', 'ctc_controller', 'command'),
    'reference': ('arm_control.nodes.reference:main', 'reference', 'joint_trajectory'),
}


def child_env(**extra):
    env = {k: v for k, v in os.environ.items() if k != 'PYTHONDONTWRITEBYTECODE'}
    return {**env, 'MPLBACKEND': 'Agg', **extra}


def timed_process(argv, env):
    """(wall s, cpu s, stdout) of one run of argv to its exit."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    done = subprocess.run(argv, env=env, capture_output=True, text=True, check=True)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    return wall, cpu, done.stdout


def timed_here(argv):
    """(wall s, cpu s) of cli.main(argv) in this process, its output discarded."""
    from arm_control.cli import command_line
    w0, c0 = time.monotonic(), time.process_time()
    with contextlib.redirect_stdout(io.StringIO()):
        command_line.main(argv)
    return time.monotonic() - w0, time.process_time() - c0


def medians(samples):
    """Give the median wall and CPU time of (wall, cpu, ...) samples."""
    return tuple(statistics.median(s[i] for s in samples) for i in (0, 1))


def interleaved(repeats, jobs):
    """Each job once to warm up (writing the bytecode cache), then `repeats` rounds in turn."""
    for job in jobs.values():
        job()
    samples = {name: [] for name in jobs}
    for _ in range(repeats):
        for name, job in jobs.items():
            samples[name].append(job())
    return samples


def load():
    return ', '.join(f'{x:.2f}' for x in os.getloadavg())


def verdict(ok):
    return 'met' if ok else 'MISSED'


def short_case(args, rows):
    env = child_env()
    print(f'case 1: arm-control {" ".join(SHORT)}, {args.repeats} rounds; load {load()}',
          flush=True)
    samples = interleaved(args.repeats, {
        'numpy': lambda: timed_process([sys.executable, '-c', 'import numpy'], env),
        'command': lambda: timed_process([os.path.join(BIN, 'arm-control')] + SHORT, env),
        'run': lambda: timed_here(SHORT)})
    numpy, command, run = (medians(samples[k]) for k in ('numpy', 'command', 'run'))
    bound = [1.5 * (numpy[i] + run[i]) for i in (0, 1)]
    rows += [
        ('1 python -c "import numpy"', f'{numpy[0]:.3f}', f'{numpy[1]:.3f}', '-', '-'),
        ('1 the run itself (cli.main, imports done)', f'{run[0]:.3f}', f'{run[1]:.3f}', '-',
         '-'),
        ('1 arm-control simulate --duration 1 --json', f'{command[0]:.3f}', f'{command[1]:.3f}',
         '<= 0.5 s', f'wall {verdict(command[0] <= 0.5)}, cpu {verdict(command[1] <= 0.5)}'),
        ('1 the same / (import numpy + the run)', f'{command[0] / (numpy[0] + run[0]):.2f}',
         f'{command[1] / (numpy[1] + run[1]):.2f}', '<= 1.5',
         f'wall {verdict(command[0] <= bound[0])}, cpu {verdict(command[1] <= bound[1])}')]
    print(f'  load after: {load()}', flush=True)


@contextlib.contextmanager
def ros_domain():
    """Hold a domain of 191-199 that no test holds (test/conftest.py's lock files), held."""
    locks = os.path.join(tempfile.gettempdir(), 'arm_control_ros_domains')
    os.makedirs(locks, exist_ok=True)
    for domain in range(191, 200):
        with open(os.path.join(locks, str(domain)), 'w') as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                continue
            yield domain
            return
    raise RuntimeError('every ROS domain of 191-199 is held')


def cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


class Probe:
    """This process's side of the node cases: a subscription per first message, states."""

    def __init__(self, domain):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray
        from trajectory_msgs.msg import JointTrajectory
        self.rclpy, self.ctx = rclpy, rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node('bench_startup_probe', context=self.ctx,
                                      start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.got = {}
        for topic, kind, qos in (
                ('joint_states', JointState, QoSProfile(depth=10)),
                ('effort_controller/commands', Float64MultiArray, QoSProfile(depth=10)),
                ('joint_trajectory', JointTrajectory,
                 QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))):
            self.node.create_subscription(kind, topic, self.receiver(topic), qos, raw=True)
        self.states = self.node.create_publisher(JointState, 'joint_states', QoSProfile(depth=10))
        # a lockstep plant starts once a controller is there: a subscriber of its states and a
        # publisher of commands
        self.commands = self.node.create_publisher(Float64MultiArray, 'effort_controller/commands',
                                                   QoSProfile(depth=10))
        self.state = JointState(name=['joint1', 'joint2'], position=[0.0, 0.0],
                                velocity=[0.0, 0.0], effort=[0.0, 0.0])

    def receiver(self, topic):
        def take(raw):
            self.got.setdefault(topic, time.monotonic())
        return take

    def first(self, entry, name, topic, env):
        """(wall s, cpu s, import share) from exec to the first message on `topic`."""
        self.got.clear()
        argv = [sys.executable, '-c', WRAPPER, entry, name, '--ros-args', '--params-file',
                CONFIG]
        start, k, sent = time.monotonic(), 0, 0.0
        node = subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                text=True)
        try:
            while topic not in self.got:
                if node.poll() is not None or time.monotonic() - start > 30:
                    raise RuntimeError(f'{name}: no {topic} within 30 s (exit {node.poll()})')
                # a state once the controller subscribes (beside this process's own
                # subscription), and again every 10 ms until a command comes
                if (topic == 'effort_controller/commands' and
                        self.node.count_subscribers('joint_states') > 1):
                    now = time.monotonic()
                    if now - sent >= 0.01:
                        k += 1
                        self.state.header.stamp.nanosec = k * 1_000_000
                        self.states.publish(self.state)
                        sent = now
                self.executor.spin_once(timeout_sec=0.001)
            wall, cpu = self.got[topic] - start, cpu_seconds(node.pid)
        finally:
            node.terminate()
            _, err = node.communicate(timeout=30)
            end = time.monotonic() + 0.3    # what the node sent last is taken, not the next's
            while time.monotonic() < end:
                self.executor.spin_once(timeout_sec=0.01)
        if os.environ.get('BENCH_STARTUP_LOG'):
            print(f'--- {name}: first message after {self.got[topic] - start:.3f} s\n{err}',
                  file=sys.stderr)
        imported = float(next(line.split()[-1] for line in err.splitlines()
                              if line.startswith('imported at')))
        return wall, cpu, (imported - start) / wall

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.ctx)


def nodes_case(args, rows):
    with ros_domain() as domain:
        env = child_env(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        print(f'case 2: each node from exec to its first message, domain {domain}, '
              f'{args.repeats} rounds; load {load()}', flush=True)
        probe = Probe(domain)
        try:
            topics = {'joint_states': 'joint_states', 'command': 'effort_controller/commands',
                      'joint_trajectory': 'joint_trajectory'}
            samples = interleaved(args.repeats, {
                case: (lambda e=entry, n=name, m=message: probe.first(e, n, topics[m], env))
                for case, (entry, name, message) in NODES.items()})
        finally:
            probe.close()
    for case, (_, _, message) in NODES.items():
        wall, cpu = medians(samples[case])
        share = statistics.median(s[2] for s in samples[case])
        rows.append((f'2 {case}: exec to its first {message}', f'{wall:.3f}', f'{cpu:.3f}', '-',
                     f'imports {share:.0%} (interpreter start included)'))
    print(f'  load after: {load()}', flush=True)


def long_case(args, rows):
    env = child_env()
    command = os.path.join(BIN, 'arm-control')
    script = os.path.join(ROOT, 'benchmarks', 'pc_pdg_sine.py')
    for duration, repeats, target in ((20, args.repeats, 3.0), (300, args.long_repeats, 1.5)):
        print(f'case 3: {duration} s of PD+G on the sine, {repeats} rounds; load {load()}',
              flush=True)
        samples = interleaved(repeats, {
            'package': lambda d=duration: timed_process([command] + LONG + [str(d)], env),
            'python-control': lambda d=duration: timed_process(
                [sys.executable, script, '--duration', str(d)], env)})
        package, python_control = medians(samples['package']), medians(samples['python-control'])
        errors = {k: json.loads(samples[k][-1][2])['max_abs_error'] for k in samples}
        ratio = [python_control[i] / package[i] for i in (0, 1)]
        rows += [
            (f'3 {duration} s: python-control plain script', f'{python_control[0]:.2f}',
             f'{python_control[1]:.2f}', '-', 'max|e| ' + ', '.join(
                 f'{e:.5f}' for e in errors['python-control'])),
            (f'3 {duration} s: arm-control simulate', f'{package[0]:.2f}', f'{package[1]:.2f}',
             '-', 'max|e| ' + ', '.join(f'{e:.5f}' for e in errors['package'])),
            (f'3 {duration} s: python-control / arm-control', f'{ratio[0]:.2f}x',
             f'{ratio[1]:.2f}x', f'>= {target:g}x',
             f'wall {verdict(ratio[0] >= target)}, cpu {verdict(ratio[1] >= target)}')]
        print(f'  load after: {load()}', flush=True)


def machine():
    with open('/proc/cpuinfo') as f:
        cpu = next((line.split(':', 1)[1].strip() for line in f
                    if line.startswith('model name')), '?')
    import numpy
    return (f'machine: {len(os.sched_getaffinity(0))} CPUs, {cpu}; Python '
            f'{platform.python_version()}, numpy {numpy.__version__}')


def table(rows):
    heads = ('case', 'wall (s)', 'cpu (s)', 'target', 'result')
    cells = [heads] + rows
    widths = [max(len(r[i]) for r in cells) for i in range(len(heads))]
    lines = [' | '.join(c.ljust(w) for c, w in zip(r, widths)) for r in cells]
    return '\n'.join(lines[:1] + ['-+-'.join('-' * w for w in widths)] + lines[1:])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--repeats', type=int, default=9, help='rounds of the short cases (9)')
    ap.add_argument('--long-repeats', type=int, default=3, help='rounds of the 300 s runs (3)')
    ap.add_argument('--only', default='short,nodes,long', help='cases to run, comma-separated')
    args = ap.parse_args()
    print(machine(), flush=True)
    rows, cases = [], {'short': short_case, 'nodes': nodes_case, 'long': long_case}
    for name in args.only.split(','):
        cases[name](args, rows)
    print()
    print(table(rows))
    print('\nmedians of the rounds; wall from exec, cpu of the process (user + system); '
          f'load average at the end {load()}')


if __name__ == '__main__':
    main()

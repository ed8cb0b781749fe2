"""
Parameter changes against the control loop: how long the loop goes without a command.

    python benchmarks/bench_params.py [--robot source_2dof|ur5_like] [--changes 8] [--window 3]
                                      [--only place,import,loop]

1. place: `control.place`'s own time (median of 20 calls) on the 2-DOF arm's four poles and on
   ur5_like's twelve (distinct poles, which need it), and a whole runtime change of ctc.poles:
   validated and built (`validation.change`, which designs every law, place included; the node
   takes the law it built), in this process.
2. import: `import control` in a fresh interpreter after the controller's own imports: its wall
   time and what it adds to the resident memory.
3. loop: `plant` (realtime, 500 Hz) and `ctc_controller` as processes, this process taking the
   commands raw and timing their receipt. The longest gap between two commands and the commands
   per second over a quiet window (the baseline, same run) and over a burst of `--changes`
   SetParameters requests sent one after the other as `ros2 param set` sends them: ctc.poles
   sets that need `control.place` (the first starts the process that places them, which
   imports python-control), alternating with the arm's default poles; the same from the first
   answer on. Each request's answer time, and the controller's resident memory after start and
   after the burst.

Every process runs with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST in a ROS domain of 150-169 (the
lock file of test/conftest.py held, so no test takes it).
"""

import os
import sys

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'      # before rclpy: loopback only

import argparse  # noqa: E402
import contextlib  # noqa: E402
import fcntl  # noqa: E402
import itertools  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

BINDIR = os.path.dirname(sys.executable)
CONFIG = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config',
                      'arm.yaml')
RATE_HZ = 500.0
# ctc.poles that need control.place (not one pair n times), by robot; n joints
PLACED = {'source_2dof': [-4.0, -5.0, -9.0, -10.0],
          'ur5_like': [-8.0 - 0.2 * i for i in range(6)] + [-16.0 - 0.2 * i for i in range(6)]}
IMPORT = """
import time
def rss():
    with open('/proc/self/status') as f:
        return next(int(line.split()[1]) for line in f if line.startswith('VmRSS')) / 1024
import arm_control.nodes.controller
before, t = rss(), time.monotonic()
import control
print(time.monotonic() - t, rss() - before)
"""


def load():
    return ', '.join(f'{x:.2f}' for x in os.getloadavg())


def rss_mb(pid):
    with open(f'/proc/{pid}/status') as f:
        return next(int(line.split()[1]) for line in f if line.startswith('VmRSS')) / 1024


def median_ms(call, repeats=20):
    call()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        call()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def place_case(rows):
    import control
    from arm_control.configure import validation
    from arm_control.control import ctc_design
    from arm_control.params import declarations
    print(f'case 1: control.place and a whole change of ctc.poles; load {load()}', flush=True)
    specs = declarations.CONTROLLER
    for robot, poles in PLACED.items():
        A, B = ctc_design.double_integrator(len(poles) // 2)
        place = median_ms(lambda: control.place(A, B, poles))
        given = {'type': 'ctc'} if robot == 'source_2dof' else {'type': 'ctc', 'robot': robot}
        p = validation.validate(specs, validation.complete(specs, given))
        other = itertools.count(1)      # poles of their own each time: no K kept for them
        check = median_ms(lambda: validation.change(specs, p, {'ctc.poles': [
            x * (1 + 1e-9 * next(other)) for x in poles]}), 5)
        rows += [(f'1 {robot}: control.place, {len(poles)} poles', f'{place:.1f} ms'),
                 (f'1 {robot}: a change validated (every law designed, place included)',
                  f'{check:.1f} ms')]


def import_case(rows):
    print(f'case 2: import control in a fresh interpreter; load {load()}', flush=True)
    out = subprocess.run([sys.executable, '-c', IMPORT], capture_output=True, text=True,
                         check=True).stdout.split()
    rows.append(('2 import control (after the controller\'s imports)',
                 f'{float(out[0]):.2f} s, +{float(out[1]):.0f} MB resident'))


@contextlib.contextmanager
def ros_domain():
    """Hold a domain of 150-169 that no test holds (test/conftest.py's lock files), held."""
    locks = os.path.join(tempfile.gettempdir(), 'arm_control_ros_domains')
    os.makedirs(locks, exist_ok=True)
    for domain in range(150, 170):
        with open(os.path.join(locks, str(domain)), 'w') as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                continue
            yield domain
            return
    raise RuntimeError('every ROS domain of 150-169 is held')


class Loop:
    """plant and ctc_controller as processes; this process's node takes the commands."""

    def __init__(self, domain, robot, logdir):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile
        from rcl_interfaces.srv import SetParameters
        from std_msgs.msg import Float64MultiArray
        self.rclpy, self.ctx = rclpy, rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node('bench_params', context=self.ctx,
                                      start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.received = []
        self.node.create_subscription(Float64MultiArray, 'effort_controller/commands',
                                      lambda raw: self.received.append(time.monotonic()),
                                      QoSProfile(depth=1000), raw=True)
        self.client = self.node.create_client(SetParameters, '/controller/set_parameters')
        params = os.path.join(logdir, 'params.yaml')
        with open(params, 'w') as f:
            f.write(f'plant:\n  ros__parameters:\n    mode: realtime\n    rate_hz: {RATE_HZ}\n'
                    f'/**:\n  ros__parameters:\n    robot: {robot}\n')
        # the source's arm with config/arm.yaml, as the nodes are run; another arm without it
        args = ['--ros-args', '--params-file', CONFIG, '--params-file', params] \
            if robot == 'source_2dof' else ['--ros-args', '--params-file', params]
        env = {**os.environ, 'ROS_DOMAIN_ID': str(domain), 'PYTHONUNBUFFERED': '1'}
        self.logs = [open(os.path.join(logdir, f'{n}.log'), 'w') for n in ('controller', 'plant')]
        self.procs = [subprocess.Popen([os.path.join(BINDIR, exe)] + args, env=env,
                                       stdout=log, stderr=subprocess.STDOUT)
                      for exe, log in zip(('ctc_controller', 'plant'), self.logs)]

    def spin_until(self, done, timeout, what):
        end = time.monotonic() + timeout
        while not done():
            if time.monotonic() > end or any(p.poll() is not None for p in self.procs):
                raise RuntimeError(f'timed out waiting for {what} (exits '
                                   f'{[p.poll() for p in self.procs]})')
            self.executor.spin_once(timeout_sec=0.01)

    def spin_for(self, seconds):
        end = time.monotonic() + seconds
        self.spin_until(lambda: time.monotonic() > end, seconds + 5, 'the window')

    def set_poles(self, poles):
        """Send ctc.poles as `ros2 param set` does; (seconds to the answer, successful)."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        request = SetParameters.Request(parameters=[
            Parameter('ctc.poles', value=list(poles)).to_parameter_msg()])
        start = time.monotonic()
        future = self.client.call_async(request)
        self.spin_until(future.done, 60, 'the parameter service')
        return time.monotonic() - start, future.result().results[0]

    def close(self):
        for p in self.procs:
            p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for log in self.logs:
            log.close()
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.ctx)


def gaps(times, start, end):
    """(longest gap between receipts, receipts per second) of those within [start, end]."""
    t = np.array([x for x in times if start <= x <= end])
    return (float(np.max(np.diff(t))) if len(t) > 1 else end - start), len(t) / (end - start)


def loop_case(args, rows):
    from arm_control import robots
    with ros_domain() as domain, tempfile.TemporaryDirectory() as logdir:
        print(f'case 3: {args.robot}, a burst of {args.changes} changes of ctc.poles, domain '
              f'{domain}; load {load()}', flush=True)
        loop = Loop(domain, args.robot, logdir)
        try:
            loop.spin_until(lambda: loop.client.service_is_ready() and len(loop.received) > 100,
                            60, 'commands and the parameter service')
            loop.spin_for(1.0)
            started = rss_mb(loop.procs[0].pid)
            t0 = time.monotonic()
            loop.spin_for(args.window)
            quiet = gaps(loop.received, t0, time.monotonic())
            default = robots.default_design(args.robot)['ctc.poles']
            answers, t0 = [], time.monotonic()
            for k in range(args.changes):
                seconds, result = loop.set_poles(PLACED[args.robot] if k % 2 == 0 else default)
                if not result.successful:
                    raise RuntimeError(f'refused: {result.reason}')
                answers.append(seconds)
            t1 = time.monotonic()
            loop.spin_for(0.2)
            burst, later = gaps(loop.received, t0, t1), gaps(loop.received, t0 + answers[0], t1)
            after = rss_mb(loop.procs[0].pid)
        finally:
            loop.close()
    rows += [
        ('3 quiet window (baseline): longest gap between commands, commands/s',
         f'{1e3 * quiet[0]:.1f} ms, {quiet[1]:.0f}/s'),
        (f'3 burst of {args.changes}: longest gap between commands, commands/s',
         f'{1e3 * burst[0]:.1f} ms, {burst[1]:.0f}/s'),
        ('3 the longest gap, burst / quiet', f'{burst[0] / quiet[0]:.2f}'),
        ('3 the same after the first answer (the placing process started)',
         f'{1e3 * later[0]:.1f} ms, {later[1]:.0f}/s; / quiet {later[0] / quiet[0]:.2f}'),
        ('3 answers: the first (the placing process started), then the median',
         f'{answers[0]:.2f} s, {statistics.median(answers[1:]):.3f} s'),
        ('3 controller resident memory: after start, after the burst',
         f'{started:.0f} MB, {after:.0f} MB')]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--robot', default='source_2dof', choices=sorted(PLACED))
    ap.add_argument('--changes', type=int, default=8, help='changes in the burst (8)')
    ap.add_argument('--window', type=float, default=3.0, help='quiet window (s, 3)')
    ap.add_argument('--only', default='place,import,loop', help='cases, comma-separated')
    args = ap.parse_args()
    rows, cases = [], {'place': lambda: place_case(rows), 'import': lambda: import_case(rows),
                       'loop': lambda: loop_case(args, rows)}
    for name in args.only.split(','):
        cases[name]()
    width = max(len(r[0]) for r in rows)
    print()
    for case, figure in rows:
        print(f'{case.ljust(width)} | {figure}')
    print(f'\nload average at the end {load()}')


if __name__ == '__main__':
    main()

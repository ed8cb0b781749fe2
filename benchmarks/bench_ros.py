"""
ROS benchmarks: the nodes' loops against bare rclpy loops, measured in the same run.

Lockstep (case 3): `plant` and `controller` as processes, steps per second, against a bare rclpy
ping-pong of the same message types between two processes of this file (sensor_msgs/JointState
one way, std_msgs/Float64MultiArray back, spun by rclpy.spin as a bare loop is written). In
`--rounds` rounds of the bare loop then the nodes, the figure the median of the rounds' ratios:
the machine's speed moves within a minute, and the two sides of a round see about the same
machine. Each round also runs the bare loop spun by the controller's executor
(`nodes.executor.LoopExecutor`; the plant spins rclpy's EventsExecutor), to show what that
executor alone gives (shown, not judged).
Measured with nothing subscribed to the controller's `~/reference` and `~/error`, and
with a sink process subscribed to both (as a recorder would be). Target: 0.8 of the ping-pong
without the sink (the bare loop has no third process; the sink case is shown, not judged). With
a FollowJointTrajectory goal active too (the probe's, a 1000 s trajectory holding q0 with path
tolerances that every state checks, feedback at the default 20 Hz of the loop's time): steps
per second against the case without a goal, and the controller's CPU per step more, the cost of
the tolerance checks and the feedback (shown, not judged).

Lockstep on the 6-DOF arm (case 5): the same with `robot:=ur5_like` (CTC by default: the law that
calls the arm's Pinocchio model at every state, the plant integrating it by RK4), against the
bare ping-pong with 6-joint messages. Target: 0.7 of it.

Realtime (case 4): the plant in `realtime` at 500 Hz and 1 kHz, the controller in its own
process: p50 and p99 latency from a state's stamp (the plant's system clock at publication) to
the probe's receipt of the command that answers it (`answers_stamp_ns=` in the command's
layout), and the share of periods missed (a state stamp more than 1.5 periods after the one
before), and the share of states answered, against the same bare ping-pong driven by a
timer, in `--rounds` rounds as lockstep: the figures are the median of the rounds' ratios. At
500 Hz the latency is also measured to the command's publication (its DDS source timestamp):
the receipt adds a hop to a third process, which the loop itself does not make. Targets at
500 Hz: p99 at most the bare loop's and under 1 ms (judged on both), under 1 % missed.

Steps per second: the probe subscribes to joint_states only long enough to take one stamp
before and one after the window, so nothing but the loop runs in between (stamps advance 1 ms a
step). Latency: the probe takes both topics raw and spins rclpy's C++ EventsExecutor, to add
little delay and CPU of its own; for the publication times, which that executor does not give,
it spins a SingleThreadedExecutor (cases of their own, as it costs more CPU).

    python benchmarks/bench_ros.py [--window 8] [--warmup 2] [--rounds 5]
                                   [--only lockstep|lockstep6|realtime]
                                   [--check]

Every process runs with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, each case in a ROS domain of
its own (170-190), and every process started is stopped before the next case.
"""

import os
import sys

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'      # before rclpy: loopback only
if not (os.environ.get('ROS_DOMAIN_ID', '').isdigit()
        and 170 <= int(os.environ['ROS_DOMAIN_ID']) <= 190):
    os.environ['ROS_DOMAIN_ID'] = '170'                          # the benchmark's own range

import argparse  # noqa: E402
import shutil  # noqa: E402
import signal  # noqa: E402
import struct  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402
from rclpy.clock import Clock, ClockType  # noqa: E402
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # noqa: E402
from rclpy.experimental import EventsExecutor  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from rclpy.signals import SignalHandlerOptions  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(ROOT, 'config', 'arm.yaml')
BINDIR = os.path.dirname(sys.executable)
DOMAINS = range(170, 191)
ANSWERS = 'answers_stamp_ns='
DT_NS = 1_000_000               # lockstep stamps advance by one period of arm.yaml's 1 kHz


# --- the bare loop and the sink: processes started by the benchmark ----------------------------

def role_state(mode, rate_hz, joints):
    """Play the plant's side of the ping-pong: a JointState per command (lockstep) or per tick."""
    node = rclpy.create_node('pp_state')
    pub = node.create_publisher(JointState, 'joint_states', QoSProfile(depth=10))
    names, zeros = [f'joint{j + 1}' for j in range(joints)], [0.0] * joints
    steady = Clock(clock_type=ClockType.STEADY_TIME)
    s = {'k': 0, 'started': False, 'sent': 0}

    def publish(t_ns):
        msg = JointState(name=names, position=zeros, velocity=zeros, effort=zeros)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
        pub.publish(msg)
        s['sent'] = steady.now().nanoseconds

    def on_command(msg):
        if mode == 'lockstep':
            s['k'] += 1
            publish(s['k'] * DT_NS)

    sub = node.create_subscription(Float64MultiArray, 'effort_controller/commands', on_command,
                                   QoSProfile(depth=10))

    def kick():     # start once matched; resend if an answer never came (like lockstep_timeout)
        if not s['started']:
            if pub.get_subscription_count() and sub.get_publisher_count():
                s['started'] = True
                publish(0)
        elif steady.now().nanoseconds - s['sent'] > 1_000_000_000:
            publish(s['k'] * DT_NS)

    if mode == 'lockstep':
        node.create_timer(0.1, kick, clock=steady)
    else:
        node.create_timer(1.0 / rate_hz, lambda: publish(node.get_clock().now().nanoseconds),
                          clock=steady)
    return node


def role_answer(mode, rate_hz, joints):
    """Play the controller's side of the ping-pong: a Float64MultiArray for each JointState."""
    node = rclpy.create_node('pp_answer')
    pub = node.create_publisher(Float64MultiArray, 'effort_controller/commands',
                                QoSProfile(depth=10))

    def on_state(msg):
        t_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        pub.publish(Float64MultiArray(data=[0.0] * joints, layout=MultiArrayLayout(dim=[
            MultiArrayDimension(label=f'{ANSWERS}{t_ns}', size=joints, stride=joints)])))

    node.create_subscription(JointState, 'joint_states', on_state, QoSProfile(depth=10))
    return node


def role_sink(mode, rate_hz, joints):
    """
    Subscribe to the controller's ~/reference and ~/error, raw, and do nothing with them.

    A subscriber to the controller's ~/reference and ~/error that does nothing with them, and
    takes them raw (no deserialization). Not EventsExecutor: in this rclpy it keeps spinning,
    busy, after SIGTERM has shut its context down.
    """
    node = rclpy.create_node('bench_sink')
    for msg_type, topic in ((JointTrajectory, 'controller/reference'),
                            (JointState, 'controller/error')):
        node.create_subscription(msg_type, topic, lambda msg: None, QoSProfile(depth=10),
                                 raw=True)
    return node


ROLES = {'state': role_state, 'answer': role_answer, 'sink': role_sink}


def run_role(role, mode, rate_hz, joints, executor='rclpy'):
    """
    Spin a role's node until shutdown.

    By rclpy.spin (rclpy's SingleThreadedExecutor), as a bare loop is written, or with executor
    'loop' as the nodes spin (`nodes.executor.LoopExecutor`).
    """
    rclpy.init()
    node = None
    try:
        node = ROLES[role](mode, rate_hz, joints)
        if executor == 'loop':
            from arm_control.nodes.executor import LoopExecutor
            spinner = LoopExecutor()
            spinner.add_node(node)
            while rclpy.ok():
                spinner.spin_once()
        else:
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


# --- the benchmark ----------------------------------------------------------------------------

class Case:
    """Processes of one case in a domain of their own, and a probe context in that domain."""

    def __init__(self, domain, commands, logdir, probe='events', env=None):
        self.domain, self.procs, self.logs = domain, [], []
        env = dict(os.environ, **(env or {}), ROS_DOMAIN_ID=str(domain),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('bench_probe', context=self.ctx,
                                      start_parameter_services=False)
        # The probe's own cost and delay enter the figures: by default it takes messages raw
        # (no deserialization) and spins rclpy's C++ EventsExecutor. `single` spins a
        # SingleThreadedExecutor instead, which also gives the DDS source timestamps.
        self.probe = probe
        self.executor = (EventsExecutor(context=self.ctx) if probe == 'events' else
                         SingleThreadedExecutor(context=self.ctx))
        self.executor.add_node(self.node)
        try:
            for name, cmd in commands:
                log = open(os.path.join(logdir, f'{domain}-{name}.log'), 'w')
                self.logs.append(log)
                self.procs.append((name, subprocess.Popen(cmd, env=env, stdout=log,
                                                          stderr=subprocess.STDOUT)))
        except BaseException:
            self.close()
            raise

    def pid(self, name):
        return next(p.pid for n, p in self.procs if n == name)

    def check_alive(self):
        for name, p in self.procs:
            if p.poll() is not None:
                raise RuntimeError(f'{name} exited with {p.returncode} (log: '
                                   f'{self.logs[[n for n, _ in self.procs].index(name)].name})')

    def spin_until(self, done, timeout, what):
        end = time.monotonic() + timeout
        while not done():
            if time.monotonic() > end:
                self.check_alive()
                raise RuntimeError(f'domain {self.domain}: timed out waiting for {what}')
            self.executor.spin_once(timeout_sec=0.05)

    def close(self):
        for _, p in self.procs:
            if p.poll() is None:
                p.terminate()
        for _, p in self.procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for log in self.logs:
            log.close()
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def state_stamp(raw):
    """header.stamp of a serialized sensor_msgs/JointState (CDR after a 4-byte encapsulation)."""
    sec, nanosec = struct.unpack_from('<iI', raw, 4)
    return sec * 1_000_000_000 + nanosec


def answered_stamp(raw):
    """Read the `answers_stamp_ns=` label of a serialized Float64MultiArray's first dimension."""
    if struct.unpack_from('<I', raw, 4)[0] == 0:
        return None
    length = struct.unpack_from('<I', raw, 8)[0]
    label = raw[12:12 + length - 1].decode()
    return int(label[len(ANSWERS):]) if label.startswith(ANSWERS) else None


def cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def sample_stamp(case, timeout=30.0):
    """
    Wait for the first joint_states after subscribing: (wall time, stamp).

    Then unsubscribe, so nothing but the loop itself runs during the window.
    """
    got = []
    sub = case.node.create_subscription(
        JointState, 'joint_states', lambda raw: got.append((time.monotonic(), state_stamp(raw))),
        QoSProfile(depth=10), raw=True)
    try:
        case.spin_until(lambda: got, timeout, 'joint_states')
    finally:
        case.node.destroy_subscription(sub)
    return got[0]


def lockstep_rate(case, names, warmup, window):
    """Count steps per second from the state stamps advancing over a wall window after warm-up."""
    t0, s0 = sample_stamp(case, timeout=60.0)          # the loop runs (startup included)
    while True:                                         # and has left its start
        time.sleep(0.2)
        t1, s1 = sample_stamp(case)
        if s1 > s0:
            break
        if time.monotonic() - t0 > 30:
            raise RuntimeError(f'domain {case.domain}: lockstep stamps do not advance')
    if 'sink' in names:                                 # the sink listens before the window
        case.spin_until(lambda: all(case.node.count_subscribers(t) for t in
                                    ('controller/reference', 'controller/error')), 30.0, 'sink')
    time.sleep(warmup)
    w0, s0 = sample_stamp(case)
    c0 = {n: cpu_seconds(case.pid(n)) for n in names}
    time.sleep(window)
    w1, s1 = sample_stamp(case)
    c1 = {n: cpu_seconds(case.pid(n)) for n in names}
    case.check_alive()
    steps = (s1 - s0) / DT_NS
    rate = steps / (w1 - w0)
    cpu_us = {n: 1e6 * (c1[n] - c0[n]) / steps for n in names}
    return rate, cpu_us


def send_goal(case, joints=2):
    """
    Send the controller a 1000 s goal holding q0 (arm.yaml's zeros), path tolerances on.

    Returns the list its feedback goes in, once the goal is accepted.
    """
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointTolerance
    from trajectory_msgs.msg import JointTrajectoryPoint
    names = [f'joint{j + 1}' for j in range(joints)]
    client = ActionClient(case.node, FollowJointTrajectory, 'controller/follow_joint_trajectory')
    case.spin_until(client.server_is_ready, 30.0, 'the action server')
    goal = FollowJointTrajectory.Goal(
        trajectory=JointTrajectory(joint_names=names, points=[JointTrajectoryPoint(
            positions=[0.0] * joints, velocities=[0.0] * joints)]),
        path_tolerance=[JointTolerance(name=n, position=10.0, velocity=100.0) for n in names])
    goal.trajectory.points[0].time_from_start.sec = 1000
    feedback = []
    sent = client.send_goal_async(goal, feedback.append)
    case.spin_until(sent.done, 30.0, 'the goal accepted')
    if not sent.result().accepted:
        raise RuntimeError('the goal was rejected')
    return feedback


def realtime_latency(case, names, rate_hz, warmup, window):
    """Latency state stamp -> command received, periods missed, over a window after warm-up."""
    states, commands = [], []   # stamps; (answered stamp, receipt, DDS source timestamp or 0)

    def on_state(raw):
        states.append(state_stamp(raw))

    def on_command(raw):
        commands.append((answered_stamp(raw), time.time_ns(), 0))

    def on_command_info(raw, info):
        commands.append((answered_stamp(raw), time.time_ns(), info['source_timestamp']))

    case.node.create_subscription(JointState, 'joint_states', on_state, QoSProfile(depth=1000),
                                  raw=True)
    case.node.create_subscription(Float64MultiArray, 'effort_controller/commands',
                                  on_command if case.probe == 'events' else on_command_info,
                                  QoSProfile(depth=1000), raw=True)
    case.spin_until(lambda: len(commands) > 10, 60.0, 'commands')
    end = time.monotonic() + warmup
    case.spin_until(lambda: time.monotonic() > end, warmup + 5, 'warm-up')
    first_state, first_command = len(states), len(commands)
    c0 = {n: cpu_seconds(case.pid(n)) for n in names}
    p0 = time.process_time()
    end = time.monotonic() + window
    case.spin_until(lambda: time.monotonic() > end, window + 5, 'window')
    c1 = {n: cpu_seconds(case.pid(n)) for n in names}
    p1 = time.process_time()
    case.check_alive()
    s = np.array(states[first_state:], dtype=np.int64)
    missed = float(np.mean(np.diff(s) > 1.5e9 / rate_hz))
    published = set(states)
    window_commands = commands[first_command:]
    lat = np.array([(c[1] - c[0], c[2] - c[0]) for c in window_commands
                    if c[0] is not None and c[0] in published], dtype=np.float64) * 1e-6   # ms
    answered = len({c[0] for c in window_commands} & set(s.tolist())) / max(len(s), 1)
    r = {'p50': float(np.percentile(lat[:, 0], 50)), 'p99': float(np.percentile(lat[:, 0], 99)),
         'missed': missed, 'states': len(s), 'answered': answered,
         'rate': (len(s) - 1) / ((s[-1] - s[0]) * 1e-9) if len(s) > 1 else 0.0,
         'cpu': {n: (c1[n] - c0[n]) / window for n in names}, 'probe_cpu': (p1 - p0) / window}
    if case.probe != 'events':
        r['p50_pub'] = float(np.percentile(lat[:, 1], 50))
        r['p99_pub'] = float(np.percentile(lat[:, 1], 99))
    return r


def machine():
    model = '?'
    with open('/proc/cpuinfo') as f:
        for line in f:
            if line.startswith('model name'):
                model = line.split(':', 1)[1].strip()
                break
    return len(os.sched_getaffinity(0)), model, os.getloadavg()


class Bench:
    """The cases, each in the next domain of 170-190, with their logs in one directory."""

    def __init__(self, args):
        self.args = args
        self.logdir = tempfile.mkdtemp(prefix='bench_ros_')
        first = DOMAINS.index(int(os.environ['ROS_DOMAIN_ID']))
        self.domains = list(DOMAINS[first:]) + list(DOMAINS[:first])
        self.used, self.loads = 0, []
        self.me = [sys.executable, os.path.abspath(__file__)]

    def nodes(self, rate_hz=None, sink=False, robot=None):
        """
        Start the plant and controller from .venv/bin.

        arm.yaml plus an overlay for realtime; on another arm than the source's (arm.yaml's),
        `robot` and its defaults.
        """
        params = ['--ros-args'] + (['-p', f'robot:={robot}'] if robot else
                                   ['--params-file', CONFIG])
        if rate_hz:
            overlay = os.path.join(self.logdir, f'realtime_{rate_hz:g}.yaml')
            with open(overlay, 'w') as f:
                f.write(f'plant:\n  ros__parameters:\n    mode: realtime\n'
                        f'    rate_hz: {float(rate_hz)}\n')
            params += ['--params-file', overlay]
        controller = self.args.controller6 if robot else self.args.controller
        cmds = [('controller', [os.path.join(BINDIR, controller)] + params),
                ('plant', [os.path.join(BINDIR, 'plant')] + params)]
        return cmds + ([('sink', self.me + ['--role', 'sink'])] if sink else [])

    def bare(self, rate_hz=None, joints=2):
        mode = ['--mode', 'realtime', '--rate', str(rate_hz)] if rate_hz else []
        mode += ['--joints', str(joints)]
        return [('answer', self.me + ['--role', 'answer'] + mode),
                ('state', self.me + ['--role', 'state'] + mode)]

    def run(self, commands, measure, env=None, probe='events'):
        domain = self.domains[self.used % len(self.domains)]
        self.used += 1
        self.loads.append(os.getloadavg()[0])
        case = Case(domain, commands, self.logdir, probe, env)
        try:
            return measure(case)
        finally:
            case.close()

    def rounds(self, bare, nodes, count, extra=None):
        """
        Run `count` rounds of the bare loop, then the nodes, then `extra` (if given).

        Returns the lists of their (steps/s, CPU per step) results, one per round.
        """
        results = ([], [], [])
        for _ in range(count):
            results[0].append(self.lockstep(bare))
            results[1].append(self.lockstep(nodes))
            if extra is not None:
                results[2].append(extra())
        return results

    def lockstep(self, commands, env=None, goal=False, executor=None):
        if executor:
            commands = [(n, cmd + ['--executor', executor]) for n, cmd in commands]
        names = [n for n, _ in commands]
        print(f'  lockstep: {" + ".join(names)}{", a goal" if goal else ""} (load '
              f'{os.getloadavg()[0]:.2f}) ...', file=sys.stderr, flush=True)

        def measure(case):
            if goal:
                sample_stamp(case, timeout=60.0)            # the loop runs: its states are late
                send_goal(case)
            return lockstep_rate(case, names, self.args.warmup, self.args.window)
        rate, cpu = self.run(commands, measure, env)
        print(f'    {rate:7.0f} steps/s, CPU per step ' +
              ', '.join(f'{n} {us:.0f} us' for n, us in cpu.items()), file=sys.stderr)
        return rate, cpu

    def realtime(self, commands, rate_hz, env=None, probe='events'):
        names = [n for n, _ in commands]
        print(f'  realtime {rate_hz:g} Hz: {" + ".join(names)}, {probe} probe (load '
              f'{os.getloadavg()[0]:.2f}) ...', file=sys.stderr, flush=True)
        r = self.run(commands, lambda c: realtime_latency(c, names, rate_hz, self.args.warmup,
                                                          self.args.window), env, probe)
        pub = (f' (to publication {r["p50_pub"]:.3f}, {r["p99_pub"]:.3f})'
               if 'p50_pub' in r else '')
        print(f'    p50 {r["p50"]:.3f} ms, p99 {r["p99"]:.3f} ms{pub}, missed '
              f'{100 * r["missed"]:.2f} %, {r["states"]} states at {r["rate"]:.1f} Hz, '
              f'{100 * r["answered"]:.1f} % answered; CPU ' +
              ', '.join(f'{n} {100 * c:.0f} %' for n, c in r['cpu'].items()) +
              f', probe {100 * r["probe_cpu"]:.0f} %', file=sys.stderr)
        return r


def ratios(values, baselines):
    """Give the median and the range of each round's value over its baseline's."""
    r = [a / b for a, b in zip(values, baselines)]
    return float(np.median(r)), min(r), max(r)


def steps(results):
    """Give the steps/s of each round's (steps/s, CPU) result."""
    return [rate for rate, _ in results]


def medians(results):
    """Each process's median CPU per step over the rounds."""
    return {n: float(np.median([c[n] for _, c in results])) for n in results[0][1]}


def table(rows):
    header = ('case', 'figure', 'baseline (bare rclpy)', 'ratio', 'target', 'result')
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    line = '| ' + ' | '.join('{:%d}' % w for w in widths) + ' |'
    return '\n'.join([line.format(*header), '| ' + ' | '.join('-' * w for w in widths) + ' |']
                     + [line.format(*r) for r in rows])


def main():
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--window', type=float, default=8.0, help='measured seconds per case')
    ap.add_argument('--warmup', type=float, default=2.0, help='seconds before each window')
    ap.add_argument('--rounds', type=int, default=5,
                    help='rounds of bare loop and nodes, one after the other, of each case')
    ap.add_argument('--rates', type=float, nargs='+', default=[500.0, 1000.0],
                    help='realtime rates (Hz)')
    ap.add_argument('--only', choices=('lockstep', 'lockstep6', 'realtime'),
                    help='run one kind of case')
    ap.add_argument('--controller', default='controller', help='controller executable')
    ap.add_argument('--controller6', default='ctc_controller',
                    help='controller executable on the 6-DOF arm (ctc_controller)')
    ap.add_argument('--check', action='store_true', help='exit 1 if a target is missed')
    ap.add_argument('--keep-logs', action='store_true',
                    help="keep the processes' logs (always kept when a case fails)")
    ap.add_argument('--role', choices=sorted(ROLES), help=argparse.SUPPRESS)
    ap.add_argument('--mode', default='lockstep', help=argparse.SUPPRESS)
    ap.add_argument('--rate', type=float, default=1000.0, help=argparse.SUPPRESS)
    ap.add_argument('--joints', type=int, default=2, help=argparse.SUPPRESS)
    ap.add_argument('--executor', choices=('rclpy', 'loop'), default='rclpy',
                    help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.role:
        return run_role(args.role, args.mode, args.rate, args.joints, args.executor)

    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))     # so `finally` stops the children
    nproc, model, load = machine()
    t_start = time.monotonic()
    bench = Bench(args)
    print(f'bench_ros: {nproc} CPUs, {model}, load average {load[0]:.2f} {load[1]:.2f} '
          f'{load[2]:.2f}', file=sys.stderr)
    rows, notes = [], []

    def row(case, figure, baseline, ratio, target, met):
        rows.append((case, figure, baseline, ratio, target,
                     '-' if met is None else ('met' if met else 'MISSED')))

    def cpu(d, scale=1.0, unit='us'):
        return ', '.join(f'{n} {v * scale:.0f} {unit}' for n, v in d.items())

    def cases():
        if args.only in (None, 'lockstep'):
            # Rounds of bare loop and nodes one after the other, the ratio of each round: this
            # VM's speed moves by tens of percent within a minute, and both sides of a round
            # see about the same machine. The goal and sink cases run once, in the middle.
            pp, ls, loop = bench.rounds(bench.bare(), bench.nodes(), args.rounds,
                                        lambda: bench.lockstep(bench.bare(), executor='loop'))
            ls_goal = bench.lockstep(bench.nodes(), goal=True)
            ls_sink = bench.lockstep(bench.nodes(sink=True))
            base, rate = (float(np.median([r for r, _ in x])) for x in (pp, ls))
            ratio, low, high = ratios(steps(ls), steps(pp))
            row('3 lockstep, a FollowJointTrajectory goal active', f'{ls_goal[0]:.0f} steps/s',
                f'{rate:.0f} steps/s (no goal)', f'{ls_goal[0] / rate:.2f}', '-', None)
            notes.append(f'lockstep with a goal: controller CPU per step '
                         f'{ls_goal[1]["controller"]:.0f} us against '
                         f'{np.median([c["controller"] for _, c in ls]):.0f} us without '
                         f'(median): tolerance checks, feedback, the execute task resumed at '
                         f'each wake.')
            row(f'3 lockstep, nothing on ~/reference, ~/error (median of {args.rounds} rounds, '
                f'their range)', f'{rate:.0f} steps/s',
                f'{base:.0f} steps/s', f'{ratio:.2f} ({low:.2f} to {high:.2f})', '>= 0.80',
                ratio >= 0.8)
            # the target compares like with like: the bare loop has no third process
            row('3 lockstep, a sink on ~/reference, ~/error', f'{ls_sink[0]:.0f} steps/s',
                f'{base:.0f} steps/s', f'{ls_sink[0] / base:.2f}', '-', None)
            loop_ratio = ratios(steps(loop), steps(pp))
            row('3 the bare loop spun by the controller\'s executor (LoopExecutor)',
                f'{np.median([r for r, _ in loop]):.0f} steps/s', f'{base:.0f} steps/s',
                f'{loop_ratio[0]:.2f} ({loop_ratio[1]:.2f} to {loop_ratio[2]:.2f})', '-', None)
            notes.append('lockstep, each round bare / nodes / bare on LoopExecutor, steps/s: '
                         + '; '.join(f'{b:.0f} / {n:.0f} / {x:.0f}' for (b, _), (n, _), (x, _)
                                     in zip(pp, ls, loop)) + '.')
            notes.append(f'lockstep CPU per step (median of the rounds): bare {cpu(medians(pp))};'
                         f' nodes {cpu(medians(ls))}; bare on LoopExecutor {cpu(medians(loop))};'
                         f' with the sink {cpu(ls_sink[1])}.')
        if args.only in (None, 'lockstep6'):
            pp, ls, _ = bench.rounds(bench.bare(joints=6), bench.nodes(robot='ur5_like'),
                                     args.rounds)
            ratio, low, high = ratios(steps(ls), steps(pp))
            row(f'5 lockstep on ur5_like ({args.controller6}), 6-joint messages (median of '
                f'{args.rounds} rounds, their range)', f'{np.median([r for r, _ in ls]):.0f} '
                f'steps/s', f'{np.median([r for r, _ in pp]):.0f} steps/s',
                f'{ratio:.2f} ({low:.2f} to {high:.2f})', '>= 0.70', ratio >= 0.7)
            notes.append('lockstep on ur5_like, each round bare / nodes, steps/s: '
                         + '; '.join(f'{b:.0f} / {n:.0f}' for (b, _), (n, _) in zip(pp, ls))
                         + f'. CPU per step (medians): bare {cpu(medians(pp))}; nodes '
                         f'{cpu(medians(ls))}.')
        if args.only in (None, 'realtime'):
            for rate_hz in args.rates:
                at500 = rate_hz == 500.0
                name = f'4 realtime {rate_hz:g} Hz'
                # rounds of bare loop and nodes, as lockstep's; at 500 Hz each round also runs
                # both with the single probe, for the latency to the command's publication
                runs = {k: [] for k in ('bare', 'nodes', 'bare_pub', 'nodes_pub')}
                for _ in range(args.rounds):
                    runs['bare'].append(bench.realtime(bench.bare(rate_hz), rate_hz))
                    runs['nodes'].append(bench.realtime(bench.nodes(rate_hz), rate_hz))
                    if at500:
                        runs['bare_pub'].append(bench.realtime(bench.bare(rate_hz), rate_hz,
                                                               probe='single'))
                        runs['nodes_pub'].append(bench.realtime(bench.nodes(rate_hz), rate_hz,
                                                                probe='single'))

                def median(kind, key):
                    return float(np.median([r[key] for r in runs[kind]]))

                def ratio(key, kind=''):
                    """Give the median of the rounds' nodes / bare with their range, and it."""
                    m, low, high = ratios([n[key] for n in runs['nodes' + kind]],
                                          [b[key] for b in runs['bare' + kind]])
                    return f'{m:.2f} ({low:.2f} to {high:.2f})', m
                rounds = f'median of {args.rounds} rounds, their range'
                text, _ = ratio('p50')
                row(f'{name}, p50 latency ({rounds})', f'{median("nodes", "p50"):.3f} ms',
                    f'{median("bare", "p50"):.3f} ms', text, '-', None)
                text, m = ratio('p99')
                row(f'{name}, p99 latency ({rounds})', f'{median("nodes", "p99"):.3f} ms',
                    f'{median("bare", "p99"):.3f} ms', text,
                    'at most bare' if at500 else '-', m <= 1.0 if at500 else None)
                if at500:
                    row(f'{name}, p99 latency, 1 ms', f'{median("nodes", "p99"):.3f} ms', '-',
                        '-', '< 1 ms', median('nodes', 'p99') < 1.0)
                    text, m = ratio('p99_pub', '_pub')
                    p99 = median('nodes_pub', 'p99_pub')
                    row(f'{name}, p99 latency to the command\'s publication ({rounds})',
                        f'{p99:.3f} ms', f'{median("bare_pub", "p99_pub"):.3f} ms', text,
                        'at most bare', m <= 1.0)
                    notes.append(f'realtime {rate_hz:g} Hz, to the command\'s publication (DDS '
                                 f'source timestamp; single probe), medians: p50/p99 '
                                 f'{median("nodes_pub", "p50_pub"):.3f}/{p99:.3f} ms, bare '
                                 f'{median("bare_pub", "p50_pub"):.3f}/'
                                 f'{median("bare_pub", "p99_pub"):.3f} ms.')
                row(f'{name}, periods missed (median)', f'{100 * median("nodes", "missed"):.2f} %',
                    f'{100 * median("bare", "missed"):.2f} %', '-',
                    '< 1 %' if at500 else '-', median('nodes', 'missed') < 0.01 if at500 else None)
                row(f'{name}, states answered (median)',
                    f'{100 * median("nodes", "answered"):.1f} %',
                    f'{100 * median("bare", "answered"):.1f} %', '-', '-', None)
                notes.append(
                    f'realtime {rate_hz:g} Hz, each round bare / nodes p99 (ms): ' + '; '.join(
                        f'{b["p99"]:.1f} / {n["p99"]:.1f}'
                        for b, n in zip(runs['bare'], runs['nodes']))
                    + f'. Medians: states at {median("nodes", "rate"):.1f} Hz (bare '
                    f'{median("bare", "rate"):.1f}); CPU ' + ', '.join(
                        f'{k} {100 * np.median([r["cpu"][k] for r in runs["nodes"]]):.0f} %'
                        for k in runs['nodes'][0]['cpu']) + ' (bare ' + ', '.join(
                        f'{k} {100 * np.median([r["cpu"][k] for r in runs["bare"]]):.0f} %'
                        for k in runs['bare'][0]['cpu'])
                    + f'), probe {100 * median("nodes", "probe_cpu"):.0f} %.')

    try:
        cases()
    except BaseException:
        print(f'bench_ros: stopped; the logs of its processes are in {bench.logdir}',
              file=sys.stderr)
        raise
    if not args.keep_logs:
        shutil.rmtree(bench.logdir, ignore_errors=True)
    load_end = os.getloadavg()
    print(f'\nmachine: {nproc} CPUs, {model}; load average at start {load[0]:.2f} '
          f'{load[1]:.2f} {load[2]:.2f}, at end {load_end[0]:.2f} {load_end[1]:.2f} '
          f'{load_end[2]:.2f}; 1-min load before each case {min(bench.loads):.2f} to '
          f'{max(bench.loads):.2f}')
    print(table(rows))
    print()
    for note in notes:
        print(f'- {note}')
    print(f'- took {time.monotonic() - t_start:.0f} s' + (
        '; latency = probe receipt (time.time_ns) of the command - stamp of the state it '
        'answers; missed = stamp gap > 1.5 periods' if args.only != 'lockstep' else ''))
    met = all(r[5] != 'MISSED' for r in rows)
    return 0 if met or not args.check else 1


if __name__ == '__main__':
    sys.exit(main())

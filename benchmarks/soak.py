"""
Soak: the realtime loop (plant, PD+G controller, sine reference as processes) at 500 Hz.

Reports the resident memory growth of the plant and controller after a warm-up, the share of
plant periods missed (a state stamp more than 1.5 periods after the one before), and the
longest gap between states as received, with the longest gap between their stamps (the plant's
own pause) beside it. Targets: growth under 10 MB, no gap over 10 periods as received.

Beside the loop, one process per CPU, pinned to it, does nothing but sleep 1 ms at a time and
records every pause of that CPU longer than PAUSE: the VM's CPU not run by its host (this kernel
logs "hrtimer: interrupt took 35 ms" on such a machine), or the scheduler not running a sleeper.
The soak reports the longest of them and, for the gaps between states, how long each is once
the pauses inside it are taken out: what is left to the loop itself. On a CPU that pauses
alone, a loop process on the other CPU may have run on, so that figure is a lower bound.

    python benchmarks/soak.py [--seconds 1800] [--rate 500] [--check]
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'      # before rclpy: loopback only
os.environ['ROS_DOMAIN_ID'] = str(201 + os.getpid() % 30)       # a domain of its own

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

PAUSE = 0.004   # s: a sleep of 1 ms that takes longer than this is a pause of the machine
SLEEPER = f"""
import os, signal, sys, time
signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
os.sched_setaffinity(0, {{int(sys.argv[1])}})
last = time.monotonic()
while True:
    time.sleep(0.001)
    now = time.monotonic()
    if now - last > {PAUSE}:   # one write: a SIGTERM inside print() left half a line
        sys.stdout.write(f'{{last}} {{now - last}}\\n')
        sys.stdout.flush()
    last = now
"""
CONFIG = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config',
                      'arm.yaml')


def rss_mb(pid):
    with open(f'/proc/{pid}/status') as f:
        kb = next(int(line.split()[1]) for line in f if line.startswith('VmRSS'))
    return kb / 1024


def paused(t0, t1, pauses):
    """Seconds of [t0, t1] within the union of the pauses (start, duration), sorted by start."""
    total, end = 0.0, t0
    for p0, d in pauses:
        lo, hi = max(p0, end), min(p0 + d, t1)
        if hi > lo:
            total, end = total + hi - lo, hi
    return total


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--seconds', type=float, default=1800.0)
    ap.add_argument('--rate', type=float, default=500.0)
    ap.add_argument('--warmup', type=float, default=5.0)
    ap.add_argument('--check', action='store_true', help='exit 1 if a target is missed')
    args = ap.parse_args()
    overlay = tempfile.NamedTemporaryFile('w', suffix='.yaml', delete=False)
    overlay.write(f'plant:\n  ros__parameters:\n    mode: realtime\n    rate_hz: {args.rate}\n'
                  'reference:\n  ros__parameters:\n    kind: sine\n    sine:\n'
                  f'      duration: {args.seconds + 60.0}\n')
    overlay.close()
    bindir = os.path.dirname(sys.executable)
    procs = {name: subprocess.Popen(
        [os.path.join(bindir, name), '--ros-args', '--params-file', CONFIG, '--params-file',
         overlay.name], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for name in ('reference', 'pdg_controller', 'plant')}
    sleepers = [subprocess.Popen([sys.executable, '-c', SLEEPER, str(cpu)], stdout=subprocess.PIPE,
                                 text=True) for cpu in sorted(os.sched_getaffinity(0))]
    rclpy.init()
    node = rclpy.create_node('soak_probe')
    period = 1.0 / args.rate
    stamps, arrivals = [], []

    def on_state(msg):
        stamps.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        arrivals.append(time.monotonic())
    node.create_subscription(JointState, 'joint_states', on_state, QoSProfile(depth=1000))
    try:
        deadline = time.monotonic() + 60.0
        while len(stamps) < 10:
            if time.monotonic() > deadline:
                raise SystemExit('soak: no joint states within 60 s of starting the loop (see '
                                 'tools/own_shm.sh for a cause: stale Fast DDS files in /dev/shm)')
            rclpy.spin_once(node, timeout_sec=0.1)
        start = time.monotonic()
        while time.monotonic() < start + args.warmup:
            rclpy.spin_once(node, timeout_sec=0.1)
        rss0 = {n: rss_mb(procs[n].pid) for n in ('plant', 'pdg_controller')}
        first, shown = len(stamps), 0
        while time.monotonic() < start + args.warmup + args.seconds:
            rclpy.spin_once(node, timeout_sec=0.1)
            elapsed = time.monotonic() - start - args.warmup
            if elapsed >= shown:
                print(f'\r  soak: {elapsed:6.0f} / {args.seconds:g} s', end='', file=sys.stderr)
                shown += max(1.0, args.seconds / 20)
        print(file=sys.stderr)
        rss1 = {n: rss_mb(procs[n].pid) for n in rss0}
    finally:
        for p in procs.values():
            p.terminate()
        for name, p in procs.items():
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                print(f'soak: {name} did not stop within 20 s of SIGTERM; killed', file=sys.stderr)
        for p in sleepers:
            p.terminate()
        pauses = sorted(tuple(map(float, line.split())) for p in sleepers
                        for line in p.communicate()[0].splitlines())
        node.destroy_node()
        rclpy.try_shutdown()
        os.unlink(overlay.name)
    s, a = np.diff(stamps[first:]), np.diff(arrivals[first:])
    missed = float(np.mean(s > 1.5 * period))
    gap = float(np.max(a)) / period
    growth = max(rss1[n] - rss0[n] for n in rss0)
    print(f'soak of {args.seconds:g} s at {args.rate:g} Hz, {len(s) + 1} states')
    for n in rss0:
        print(f'  {n:15s} RSS {rss0[n]:7.1f} -> {rss1[n]:7.1f} MB ({rss1[n] - rss0[n]:+.1f})')
    print(f'  periods missed by the plant: {100 * missed:.3f} %')
    print(f'  longest gap between states: {gap:.1f} periods ({gap * period * 1e3:.1f} ms)')
    print(f'  of which the plant\'s own (between stamps): {np.max(s) / period:.1f} periods; '
          f'the rest is delivery and this probe\'s scheduling')
    t = np.array(arrivals[first:])
    inside = [(p0, d) for p0, d in pauses if t[0] <= p0 <= t[-1]]
    left = a.copy()        # each gap less the pauses inside it: only gaps a pause touches
    touched = {i for p0, d in inside      # the gaps [t[i], t[i+1]] a pause overlaps
               for i in range(max(np.searchsorted(t, p0, 'right') - 1, 0),
                              min(np.searchsorted(t, p0 + d), len(left)))}
    for i in touched:
        left[i] -= paused(t[i], t[i + 1], inside)
    left = float(np.max(left))
    print(f'  the machine itself: {len(inside)} pauses of a CPU over {PAUSE * 1e3:g} ms, at most '
          f'{max((d for _, d in inside), default=0.0) * 1e3:.1f} ms; the longest gap between '
          f'states less those pauses: {left / period:.1f} periods')
    met = growth < 10 and gap <= 10
    print(f'  targets (growth < 10 MB, gap <= 10 periods): {"met" if met else "MISSED"}')
    return 0 if met or not args.check else 1


if __name__ == '__main__':
    sys.exit(main())

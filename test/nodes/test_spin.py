"""How `nodes.spin` spins a node: no timer per wake-up, and a stop signal seen within POLL."""

import signal
import subprocess
import sys
import textwrap

import pytest

from conftest import new_domain_id, release_domain_id, subprocess_env

# A process that spins a node through spin.main and prints, once stopped, how many rclpy timers
# were made in all. The node: a steady timer of 1 ms that sends SIGTERM to its own process at its
# 200th call ('fast'), or no timer ('none'), or only a timer on ROS time, which stands still
# under use_sim_time without /clock ('simtime'); the last two are stopped by the test. Or no timer
# and a destroy_node that never returns, as rclpy's has in the middleware, with FINISH 1 s
# ('stuck').
SCRIPT = textwrap.dedent('''
    import os, signal, sys, threading
    import rclpy
    from rclpy.node import Node
    from rclpy.clock import Clock, ClockType
    from rclpy.parameter import Parameter
    from rclpy.timer import Timer
    from arm_control.nodes import spin

    made, calls, kind = [0], [0], sys.argv[1]
    init = Timer.__init__

    def counted(self, *args, **kwargs):
        made[0] += 1
        init(self, *args, **kwargs)
    Timer.__init__ = counted

    def tick():
        calls[0] += 1
        if calls[0] == 200:
            os.kill(os.getpid(), signal.SIGTERM)

    class Stuck(Node):
        def destroy_node(self):
            print('destroying', flush=True)
            threading.Event().wait()

    def make_node():
        node = (Stuck if kind == 'stuck' else Node)('spun', parameter_overrides=[
            Parameter('use_sim_time', value=kind == 'simtime')])
        if kind == 'fast':
            node.create_timer(0.001, tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
        elif kind == 'simtime':
            node.create_timer(0.01, tick)
        print('spinning', flush=True)
        return node
    spin.FINISH = 1.0 if kind == 'stuck' else spin.FINISH
    status = spin.main(make_node, [])
    print('made', made[0], 'calls', calls[0], 'status', status, flush=True)
''')


@pytest.fixture
def domain():
    d = new_domain_id()
    yield d
    release_domain_id(d)


def spin(domain, kind):
    return subprocess.Popen([sys.executable, '-c', SCRIPT, kind], env=subprocess_env(domain),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def test_the_spin_makes_no_timer_at_each_wake_up(domain):
    """Spin 200 callbacks of the node's own 1 ms timer with no other timer made."""
    p = spin(domain, 'fast')
    out = p.communicate(timeout=60)[0]
    last = out.strip().splitlines()[-1].split()
    assert last[0] == 'made', out
    made, calls, status = int(last[1]), int(last[3]), int(last[5])
    assert status == 0 and calls >= 200, out
    assert made == 1, out       # the node's own timer: rclpy made one per spin_once(timeout)


@pytest.mark.parametrize('kind', ['none', 'simtime'])
def test_a_node_without_a_wall_clock_timer_still_stops_on_sigterm(domain, kind):
    """Stop a node that has no timer, or one on a ROS time that stands still: POLL's timer."""
    p = spin(domain, kind)
    try:
        assert p.stdout.readline().strip() == 'spinning'
        p.send_signal(signal.SIGTERM)
        out = p.communicate(timeout=20)[0]
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    last = out.strip().splitlines()[-1].split()
    assert last[0] == 'made' and int(last[1]) == 1 + (kind == 'simtime'), out
    assert int(last[5]) == 0 and p.returncode == 0, out


def test_a_node_whose_destruction_never_ends_exits_finish_seconds_after_the_stop(domain):
    """Still destroying FINISH s after a Ctrl-C: exit with the node's status, in one line."""
    p = spin(domain, 'stuck')
    try:
        assert p.stdout.readline().strip() == 'spinning'
        p.send_signal(signal.SIGINT)
        assert p.stdout.readline().strip() == 'destroying'
        p.send_signal(signal.SIGINT)        # launch's own, absorbed as ever
        out = p.communicate(timeout=20)[0]
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 0, out
    assert out.splitlines() == ['-c: the node is still being destroyed 1 s after the stop, in '
                                'rclpy or the middleware; exiting without waiting for it'], out

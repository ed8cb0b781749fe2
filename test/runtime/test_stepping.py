"""
The plant's two modes without ROS (`runtime.stepping`): realtime, lockstep, what they share.

Realtime's catch-up and command timeout; the hold of a diverged state; lockstep's start,
answers, waits, states sent again, resets and opt-in misses.
"""

import numpy as np
import pytest

from arm_control.configure import builders
from arm_control.params import declarations, schema
from arm_control.runtime import stepping

DT = 1_000_000          # ns: the default 1 kHz
JOINTS = ['joint1', 'joint2']
T0 = 10**12             # ns of wall time at the first call


def plant():
    return builders.build_plant(schema.defaults(declarations.PLANT))


def offline(torques):
    """Give the plant after the steps of `torques`, one per step."""
    arm = plant()
    for tau in torques:
        arm.step(np.array(tau, float), DT * 1e-9)
    return arm


def realtime(timeout=0.005):
    return stepping.Realtime(plant(), DT, JOINTS, timeout)


def test_realtime_holds_the_arm_until_the_first_command():
    s = realtime()
    assert s.tick(T0) and s.tick(T0 + 50 * DT) and s.k == 0 and not s.started
    assert np.array_equal(s.plant.q, plant().q)


def test_realtime_late_tick_takes_the_missed_steps_under_the_command_then_zero():
    """
    Take the 10 steps of a tick 10 periods late: the command's, then zero torque.

    The command while younger than the timeout (5 periods), zero torque after; the state is
    the offline plant's after the same steps.
    """
    s = realtime()
    s.on_command(np.array([0.5, -0.5]), None, T0)
    assert s.tick(T0) and s.k == 1
    assert s.tick(T0 + 10 * DT) and s.k == 11
    assert s.counts == {'late ticks': 1, 'missed periods': 9, 'zero torque steps': 5}
    assert np.array_equal(s.plant.q, offline([[0.5, -0.5]] * 6 + [[0.0, 0.0]] * 5).q)


def test_realtime_ticks_on_time_take_one_step_each():
    s = realtime(timeout=1.0)
    s.on_command(np.array([0.2, 0.2]), None, T0)
    for k in range(5):
        s.tick(T0 + k * DT + DT // 3)       # within half a period of the tick's time
    assert s.k == 5 and not s.counts


def test_realtime_reset_counts_periods_from_the_next_tick():
    s = realtime()
    s.on_command(np.array([0.5, -0.5]), None, T0)
    s.tick(T0)
    assert not s.reset(T0)
    s.tick(T0 + 50 * DT)
    assert s.k == 2 and np.array_equal(s.plant.q, offline([[0.0, 0.0]]).q)


@pytest.mark.parametrize('mode', [stepping.Lockstep, stepping.Realtime])
def test_a_diverged_step_is_not_taken_and_holds_until_reset(mode):
    s = mode(plant(), DT, JOINTS, 1.0)
    q, k = s.plant.q.copy(), s.k
    real = s.plant.step

    def blow_up(tau, dt):
        s.plant.q = np.array([np.nan, 0.0])
    s.plant.step = blow_up
    assert not s.advance((s.zero, 1))
    assert s.diverged and s.k == k and np.array_equal(s.plant.q, q)
    s.plant.step = real
    assert not s.advance((s.zero, 1)) and s.k == k     # held, even with a finite step
    s.reset(T0)
    assert s.advance((s.zero, 1)) and not s.diverged and s.k == k + 1


def lockstep(said=None, timeout=0.0):
    report = None if said is None else (lambda level, kind, text: said.append((kind, text)))
    return stepping.Lockstep(plant(), DT, JOINTS, timeout, report)


RESEND = int(stepping.RESEND * 1e9)     # ns


def test_lockstep_waits_for_its_listeners_then_steps_once_per_command():
    s = lockstep()
    assert not s.on_command(np.array([0.5, -0.5]), None, T0) and s.k == 0     # not started
    assert not s.watch(T0, 1, 0) and not s.watch(T0, 0, 1) and not s.started
    assert s.watch(T0, 1, 1) and s.started and s.k == 0        # its first state, unstepped
    for k in range(3):
        assert s.on_command(np.array([0.5, -0.5]), s.now_ns(), T0 + k)
    assert s.k == 3 and s.now_ns() == 3 * DT
    assert np.array_equal(s.plant.q, offline([[0.5, -0.5]] * 3).q)


def test_lockstep_drops_a_command_for_another_state():
    said = []
    s = lockstep(said)
    s.watch(T0, 1, 1)
    s.on_command(np.array([0.1, 0.1]), 0, T0)
    assert not s.on_command(np.array([0.9, 0.9]), 0, T0)        # answers t = 0, now 1 ms
    assert s.k == 1 and s.command.tolist() == [0.1, 0.1]
    assert s.counts['late commands'] == 1 and said[-1][0] == 'late command'


def test_lockstep_waits_for_a_slow_command_however_long_it_takes():
    """
    Wait for the command of a state for an hour of wall time: no step, one log line.

    The command that comes then is taken, and the run is the offline one.
    """
    said = []
    s = lockstep(said)
    s.watch(T0, 1, 1)
    s.on_command(np.array([0.5, 0.5]), 0, T0)
    for wall in range(T0, T0 + 3600 * 10**9, 10**8):
        assert not s.watch(wall, 1, 1)
    assert s.k == 1 and s.misses == 0 and not s.counts
    assert [kind for kind, _ in said] == ['waiting']
    assert 'no command for step 1 within 1.0 s: waiting' in said[0][1]
    assert s.on_command(np.array([0.2, -0.2]), DT, T0 + 3600 * 10**9) and s.k == 2
    assert np.array_equal(s.plant.q, offline([[0.5, 0.5], [0.2, -0.2]]).q)


def test_lockstep_steps_under_zero_torque_after_its_opt_in_timeout():
    said = []
    s = lockstep(said, timeout=1.0)
    s.watch(T0, 1, 1)
    s.on_command(np.array([0.5, 0.5]), None, T0)
    assert not s.watch(T0 + 10**9, 1, 1) and s.misses == 0     # 1 s: not beyond the timeout
    assert s.watch(T0 + 10**9 + 1, 1, 1) and s.misses == 1 and s.k == 2
    assert 'no command within 1.0 s at step 1' in said[-1][1]
    assert np.array_equal(s.plant.q, offline([[0.5, 0.5], [0.0, 0.0]]).q)
    assert not s.watch(T0 + 10**9 + 2, 1, 1) and s.misses == 1     # the wait starts again


def test_lockstep_without_a_controller_waits_and_says_so():
    """
    Wait with no command publisher left: no step, however long; said once.

    A controller that comes back gets the state again at once.
    """
    said = []
    s = lockstep(said)
    s.watch(T0, 1, 1)
    s.on_command(np.array([0.5, 0.5]), 0, T0)
    for wall in range(T0, T0 + 60 * 10**9, 10**8):
        assert not s.watch(wall, 0, 0)
    assert s.alone and s.k == 1 and s.misses == 0
    assert said == [('controller gone', 'no controller publishes commands: waiting at step 1')]
    assert s.watch(T0 + 60 * 10**9, 1, 1) and s.k == 1       # back: the state sent again
    assert not s.alone and [kind for kind, _ in said[1:]] == ['controller back', 'sent again']


def test_lockstep_sends_a_state_again_once_the_graph_changed():
    """
    Send the waiting state again when a controller joined: every RESEND until answered.

    Its stamp is the same (no step); the answer steps, and a second answer to it is dropped
    without a warning.
    """
    said = []
    s = lockstep(said)
    s.watch(T0, 2, 1)
    s.on_command(np.array([0.5, 0.5]), 0, T0)              # state 1 sent at T0
    assert not s.watch(T0 + RESEND // 2, 2, 1)
    assert not s.watch(T0 + RESEND // 2 + 1, 3, 2)          # a controller joins: not yet due
    assert s.watch(T0 + RESEND, 3, 2) and s.k == 1 and s.now_ns() == DT     # sent again
    assert not s.watch(T0 + RESEND + RESEND // 2, 3, 2)
    assert s.watch(T0 + 2 * RESEND, 3, 2) and s.k == 1      # and again, until it is answered
    assert s.counts['states sent again'] == 2
    assert s.on_command(np.array([0.2, 0.2]), DT, T0 + 2 * RESEND) and s.k == 2
    assert not s.on_command(np.array([0.2, 0.2]), DT, T0 + 2 * RESEND) and s.k == 2
    assert s.counts['second answers'] == 1 and 'late commands' not in s.counts
    assert not s.watch(T0 + 4 * RESEND, 3, 2)               # state 2: the graph as it was sent
    assert [kind for kind, _ in said] == ['sent again', 'sent again', 'waiting']


def test_lockstep_sends_its_first_state_again_until_answered():
    """The first state: a controller's publisher may not be matched yet when it goes out."""
    s = lockstep()
    assert s.watch(T0, 1, 1)
    assert not s.watch(T0 + RESEND - 1, 1, 1) and s.watch(T0 + RESEND, 1, 1) and s.k == 0


def test_lockstep_reset_publishes_the_reset_state_as_the_next_step():
    """
    Publish the reset state as step k + 1; the command for step k is dropped.

    A plant held diverged goes on the same way: it has a state to answer again.
    """
    s = lockstep()
    s.watch(T0, 1, 1)
    s.on_command(np.array([0.5, 0.5]), 0, T0)
    assert s.reset(T0) and s.k == 2 and np.array_equal(s.plant.q, plant().q)
    assert not s.on_command(np.array([0.5, 0.5]), DT, T0)       # it answers the state before
    assert s.on_command(np.array([0.1, 0.1]), 2 * DT, T0) and s.k == 3
    assert np.array_equal(s.plant.q, offline([[0.1, 0.1]]).q)
    s.plant.step = lambda tau, dt: setattr(s.plant, 'q', np.array([np.nan, 0.0]))
    assert not s.on_command(np.array([0.1, 0.1]), 3 * DT, T0) and s.diverged
    del s.plant.step
    assert s.reset(T0) and s.k == 4 and not s.diverged
    assert s.on_command(np.array([0.1, 0.1]), 4 * DT, T0) and s.k == 5

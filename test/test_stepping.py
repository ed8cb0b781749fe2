"""
The plant's realtime mode without ROS, and what both modes share.

Realtime's catch-up and command timeout, and the hold of a diverged state (lockstep's own:
test_lockstep).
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

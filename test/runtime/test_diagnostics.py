"""diagnostics: the levels the plant and the controller report, without ROS."""

import collections
import math

import pytest

from arm_control.runtime import diagnostic_windows, diagnostics
from arm_control.params import declarations, schema
from arm_control.runtime.diagnostics import ERROR, OK, WARN

N = 1000        # the events of a window: shares of it are exact at the thresholds used below


def plant(mode='lockstep', started=True, diverged=False, alone=False, **counts):
    """Judge the plant on a clean window of N steps, with `counts` changed; (p, Status)."""
    p = schema.defaults(declarations.PLANT).replace({'mode': mode})
    grown = collections.Counter({'steps': N, 'published': N, 'commands': N, **counts})
    return p, lambda p: diagnostics.plant(p, 1.0, grown, grown, started, diverged, alone)


def controller(law='pid', update=20e-6, age=1e-3, since=1e-3, **counts):
    """Judge the controller on a clean window of N states, with `counts` changed."""
    p = schema.defaults(declarations.CONTROLLER).replace({'type': law})
    grown = collections.Counter({'states': N, **counts})
    return p, lambda p: diagnostics.controller(p, 1.0, grown, grown, (N, update, 2 * update),
                                               (N, age, 2 * age), since, law in ('pid', 'ctc'))


# check -> the status with its figure at n / N of the window (or at a time of n / N s)
SHARES = {
    'missed_commands': lambda n: plant(misses=n),
    'missed_commands (realtime)': lambda n: plant('realtime', **{'zero torque steps': n}),
    'missed_periods': lambda n: plant('realtime', **{'missed periods': n}),
    'refused_commands': lambda n: plant(refused=n),
    'saturation': lambda n: controller(saturated=n),
    'frozen_integrators': lambda n: controller(frozen=n),
    'refused_states': lambda n: controller(states=N - n, **{'refused state': n}),
    'refused_states (repeated stamps)': lambda n: controller(states=N - n, duplicate=n),
    'update_time': lambda n: controller(update=n / N),
    'state_age': lambda n: controller(age=n / N),
    'state_age (since the last)': lambda n: controller(since=n / N),
}


@pytest.mark.parametrize('check', SHARES)
def test_each_check_at_and_around_its_thresholds(check):
    """
    Keep a figure at a threshold at the level below it; one event more reaches it.

    Only this check's parameters decide, and the message names the figure and the threshold.
    """
    name = check.split()[0]
    p, status = SHARES[check](0)
    assert status(p) == (OK, 'OK', status(p).values)
    p = p.replace({f'diagnostics.{name}.warn': 0.25, f'diagnostics.{name}.error': 0.5})
    for n, want in ((250, OK), (251, WARN), (500, WARN), (501, ERROR)):
        _, status = SHARES[check](n)
        got = status(p)
        assert got.level == want, (n, got)
        if want != OK:
            threshold = '25' if want == WARN else '50'
            assert f' > {threshold}' in got.message and ';' not in got.message, got.message


def test_the_refused_trajectories_count_at_and_around_its_thresholds():
    """The defaults: one refused trajectory in a window is WARN, three are ERROR."""
    for n, want in ((0, OK), (1, WARN), (2, WARN), (3, ERROR)):
        p, status = controller(**{'refused trajectory': n})
        assert status(p).level == want, n
    p = p.replace({'diagnostics.refused_trajectories.error': 3})
    assert status(p).level == WARN


@pytest.mark.parametrize('value, want', [(0.0, OK), (0.01, OK), (math.nextafter(0.01, 1), WARN),
                                         (0.1, WARN), (math.nextafter(0.1, 1), ERROR)])
def test_level_is_above_a_threshold_not_at_it(value, want):
    assert diagnostics.level(value, 0.01, 0.1) == want
    assert diagnostics.level(value, 0.5, 0.1) == (ERROR if want == ERROR else OK)  # warn > error


def test_default_thresholds_as_documented():
    """
    Judge the default thresholds: any refused command or state or lockstep miss is WARN.

    A dead controller ERROR; a step response's saturation (3.5 % of PD's run) OK.
    """
    assert plant(refused=1)[1](plant()[0]).level == WARN
    assert plant(refused=N // 10 + 1)[1](plant()[0]).level == ERROR
    assert plant(misses=1)[1](plant()[0]).level == WARN
    assert plant(steps=10, misses=10)[1](plant()[0]).level == ERROR       # nothing answers
    assert controller(**{'refused state': 1})[1](controller()[0]).level == WARN
    assert controller(saturated=35)[1](controller()[0]).level == OK
    assert controller(update=2e-3)[1](controller()[0]).level == ERROR     # > a 1 kHz period


def test_states_with_a_level_of_their_own():
    p, status = plant(started=False)
    assert status(p).level == WARN and 'waiting for 1 joint_states' in status(p).message
    p, status = plant('realtime', started=False)
    assert status(p).level == WARN and 'first command' in status(p).message
    p, status = plant(steps=0, alone=True)          # its controller gone: waiting for one
    assert (status(p).level, status(p).message) == (
        WARN, 'waiting for a controller: none publishes commands')
    p, status = plant(steps=0)                      # its controller there, but silent
    assert (status(p).level, status(p).message) == (
        ERROR, 'no step in 1.00 s: waiting for a command')
    p = p.replace({'lockstep_timeout': 2.0})
    assert status(p).message == 'no step in 1.00 s: waiting for a command (lockstep_timeout 2 s)'
    p, status = plant(diverged=True, refused=5)
    assert status(p).level == ERROR and status(p).message.startswith('integration diverged')
    p, status = plant(steps=0, published=0, commands=0)
    assert status(p).level == ERROR and 'no step' in status(p).message
    p, status = controller(since=None)
    assert status(p).level == WARN and status(p).message == 'waiting for joint_states'
    p, status = controller(**{'law failed': 2})
    assert status(p).level == ERROR and 'failed 2 times' in status(p).message


def test_the_values_say_what_was_counted():
    p, status = plant('realtime', **{'late ticks': 3, 'missed periods': 7})
    values = dict(status(p).values)
    assert values['mode'] == 'realtime' and values['late ticks'] == '3 (3 since start)'
    assert values['missed periods'] == '7 (7 since start)'
    assert values['rate achieved (Hz)'] == '1000.0' and values['real-time factor'] == '1'
    p, status = controller('pd', saturated=250)
    values = dict(status(p).values)
    assert values['law'] == 'pd' and values['frozen integrators'] == '-'
    assert values['saturated commands'] == '25 %'
    assert values['update time mean, max (us)'] == '20.0, 40.0'
    p, status = controller('ctc', frozen=100)
    assert dict(status(p).values)['frozen integrators'] == '10 %'
    assert dict(status(p).values)['law'] == 'ctc, conditional_integration'
    p, status = controller(**{'accepted trajectory': 2, 'repeated trajectory': 5})
    values = dict(status(p).values)
    assert values['accepted trajectories'] == '2 (2 since start)'
    assert values['repeated trajectories (ignored)'] == '5 (5 since start)'


def test_window_counts_growth_and_a_counter_that_starts_again():
    window = diagnostic_windows.Window(10**9)
    counts = {'states': 5, 'frozen': 3}
    assert window.take(2 * 10**9, counts) == (1.0, counts)
    seconds, grown = window.take(int(2.5e9), {'states': 9, 'frozen': 1})   # a new law's
    assert seconds == 0.5 and grown == {'states': 4, 'frozen': 1}
    assert grown['refused state'] == 0          # never counted: none


def test_durations_since_the_last_take():
    d = diagnostic_windows.Durations()
    assert d.take() == (0, None, None)
    for ns in (3000, 1000, 2000):
        d.add(ns)
    assert d.take() == (3, pytest.approx(2e-6), pytest.approx(3e-6))
    d.add(500)
    assert d.take() == (1, pytest.approx(5e-7), pytest.approx(5e-7))

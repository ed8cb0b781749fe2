"""
Test what a parameter may make a node do, in the core; every refusal names its parameter.

A node may allocate (reference.MAX_POINTS), publish (finite states only), integrate (a stable
RK4 step) and command (within the arm's limit, with gains the limit lets a law use) only so
far. No ROS here.
"""

import tracemalloc

import numpy as np
import pytest

from arm_control.configure import builders, validation
from arm_control.sim import effects
from arm_control.params import declarations, schema
from arm_control.reference.sample import MAX_POINTS
from arm_control.params.schema import ConfigError

P, C, R = (schema.defaults(s)
           for s in (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE))


def refusal(specs, base, **new):
    """Give the reason `validation.change` refuses `new` with (it must refuse it)."""
    with pytest.raises(ConfigError) as err:
        validation.change(specs, base, new)
    return str(err.value)


# ---------------------------------------------------------------------------------------------
# Allocation: a reference of more than reference.MAX_POINTS points is refused before it is made

@pytest.mark.parametrize('duration', [1e9, 1e308, (MAX_POINTS + 1) * 0.01])
def test_a_sine_of_too_many_points_is_refused_without_allocating_it(duration):
    """
    A sine of 1e9 s (745 GiB of 0.01 s points) or 1e308 s (a count overflows) is refused.

    Both are refused naming sine.duration and sine.dt, and the check allocates less than 1 MB.
    """
    tracemalloc.start()
    try:
        reason = refusal(declarations.REFERENCE, R, **{'kind': 'sine', 'sine.duration': duration})
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert 'sine.duration' in reason and 'sine.dt' in reason and str(MAX_POINTS) in \
        reason
    assert peak < 1e6


def test_a_sine_of_max_points_is_taken():
    """A sine of exactly MAX_POINTS points is a valid reference; one more point is not."""
    last = (MAX_POINTS - 1) * 0.01
    p = validation.change(declarations.REFERENCE, R, {'kind': 'sine', 'sine.duration': last}).p
    assert len(builders.trajectory_points(p)[0]) == MAX_POINTS
    refusal(declarations.REFERENCE, R, **{'kind': 'sine', 'sine.duration': last + 0.01})


def test_too_many_waypoints_are_refused():
    """More than MAX_POINTS waypoint times are refused naming waypoints.times."""
    n = MAX_POINTS + 1
    reason = refusal(declarations.REFERENCE, R, **{
        'kind': 'waypoints', 'waypoints.times': [0.1 * (k + 1) for k in range(n)],
        'waypoints.positions': [0.0] * (2 * n)})
    assert reason.startswith('waypoints.times')


# ---------------------------------------------------------------------------------------------
# Publication: no sensor parameter can make a reading non-finite

@pytest.mark.parametrize('name, value', [('sensor.resolution', 5e-324),
                                         ('sensor.resolution', 2.0),
                                         ('sensor.position_noise', 1e308),
                                         ('sensor.velocity_noise', 1e308)])
def test_a_sensor_that_could_read_non_finite_is_refused(name, value):
    """A subnormal resolution (q / 5e-324 is inf) or an overflowing noise is refused."""
    assert refusal(declarations.PLANT, P, **{name: value}).startswith(name)


@pytest.mark.parametrize('value', [0.0, 1e-9, 1.0])
def test_a_sensor_resolution_of_zero_or_in_range_is_taken(value):
    """0 is the exact encoder (off), 1e-9 rad and 1 rad the edges of the range."""
    validation.change(declarations.PLANT, P, {'sensor.resolution': value})


def test_a_non_finite_reading_is_not_given_out():
    """The sensor's last guard: a reading that overflows gives the state itself (finite)."""
    q, dq = np.array([0.3, -1.2]), np.array([0.5, 0.1])
    for sensor in (effects.Sensor(resolution=5e-324), effects.Sensor(position_noise=1e308),
                   effects.Sensor(velocity_noise=1e308)):
        with np.errstate(over='ignore', invalid='ignore'):     # the overflow it guards
            readings = [sensor.measure(q, dq) for _ in range(50)]
        assert all(np.isfinite(r).all() for pair in readings for r in pair)
    q_read, _ = effects.Sensor(resolution=0.25).measure(q, dq)     # in range: rounded
    np.testing.assert_array_equal(q_read, [0.25, -1.25])


# ---------------------------------------------------------------------------------------------
# Integration: the arm's parameters have a real arm's ranges, and the step must be stable

@pytest.mark.parametrize('name, value', [('arm.L', [1e308, 1e308]), ('arm.m', [1e308, 0.37]),
                                         ('arm.I', [0.0227, 1e308]), ('arm.g', 1e308),
                                         ('arm.tau_max', 1e308), ('backlash.stiffness', 1e308),
                                         ('initial_velocity', [1e308, 0.0]),
                                         ('command_timeout', 1e308)])
def test_values_beyond_a_real_arm_are_refused(name, value):
    """A value beyond its range is refused with the parameter's name and the bound."""
    reason = refusal(declarations.PLANT, P, **{name: value})
    assert reason.startswith(f'{name}: ') and 'maximum' in reason


def test_a_list_parameter_without_a_value_says_how_ros_reads_an_empty_list():
    """-p topics:=[] reaches the node as a parameter not set (None): the reason says so."""
    reason = refusal(declarations.RECORDER, schema.defaults(declarations.RECORDER), topics=None)
    assert reason == ('topics: expected a list of str, got no value (ROS reads an empty list, '
                      '-p NAME:=[], as a parameter not set)'), reason


# ---------------------------------------------------------------------------------------------
# Commands: within the arm's limit, with gains the limit lets a law use

@pytest.mark.parametrize('value', [5.0, 1.1800001])
def test_a_torque_limit_above_the_arms_is_refused(value):
    """An effort controller may not command more than arm.tau_max; 1e308 is beyond the range."""
    assert 'arm.tau_max' in refusal(declarations.CONTROLLER, C, torque_limit=value)
    assert refusal(declarations.CONTROLLER, C, torque_limit=1e308).startswith('torque_limit')
    validation.change(declarations.CONTROLLER, C, {'torque_limit': 1.0})


def test_with_voltage_commands_the_limit_is_the_supply():
    """With voltage commands torque_limit is not the command's limit: motor.v_max is."""
    p = validation.change(declarations.CONTROLLER, C, {'command_interface': 'voltage',
                                                       'torque_limit': 5.0}).p
    assert builders.command_limit(p) == p.motor.v_max


def test_gains_beyond_what_the_limit_can_use_are_refused():
    """
    Gains 1e12 times the source's (eq. 38 with pd.K = 1e-12) are refused, naming pd.K.

    The bound is an error of LINEAR_RANGE reaching the limit: Kp = Jp wn^2 / K = 1.18 / 1e-3 on
    joint 1 (Jp = 0.0263) at wn = 211.8 rad/s.
    """
    assert 'pd.K' in refusal(declarations.CONTROLLER, C, **{'pd.K': 1e-12})
    wn = float(np.sqrt(C.torque_limit / builders.LINEAR_RANGE / C.pd.Jp[0]))
    validation.change(declarations.CONTROLLER, C, {'pd.wn': [0.99 * wn, 12.0]})
    assert 'pd.wn' in refusal(declarations.CONTROLLER, C, **{'pd.wn': [1.01 * wn, 12.0]})
    assert 'ctc.poles' in refusal(declarations.CONTROLLER, C, **{'ctc.poles': [-1e3] * 4})


def test_every_refusal_names_its_parameter():
    """pd.wn of 1e200 once gave numpy's "Array must not contain infs or NaNs"."""
    assert refusal(declarations.CONTROLLER, C, **{'pd.wn': [1e200, 1e200]}).startswith('pd.wn')


# ---------------------------------------------------------------------------------------------
# Realtime: a step the machine cannot take within the period is refused

def test_a_realtime_plant_refuses_a_step_it_cannot_take_in_its_period():
    """
    A realtime step of 1000 substeps at 500 Hz is refused, naming substeps and a count that fits.

    It is some 6 ms of RK4 per 2 ms period. substeps 1 (about 10 us) is taken; lockstep is not
    timed.
    """
    p = P.replace({'mode': 'realtime', 'rate_hz': 500.0})
    with pytest.raises(ConfigError, match='^substeps: .*rate_hz 500') as err:
        builders.check_keeps_up(builders.Built(p.replace({'substeps': 1000})))
    fits = int(str(err.value).split('substeps ')[-1].split()[0])
    assert 1 <= fits < 1000
    builders.check_keeps_up(builders.Built(p.replace({'substeps': 1})))
    builders.check_keeps_up(builders.Built(p.replace({'mode': 'lockstep', 'substeps': 1000})))

"""
Build the simulated arm from the plant's parameters, and check that it can run.

The arm is its model (closed form or URDF), its motors, effects and joint stops; the checks
say whether it can run (a realtime step in time).
"""

import time

import numpy as np

from . import arm_plant, effects
from .arms import arm_of
from .model import ArmModel
from .motor import Motor
from .param_schema import ConfigError
from .units import efforts


def build_model(p):
    """
    Build the arm's model from the parameters, masses scaled and with the payload.

    The model is the closed form of the source's arm from `arm.*`, or the model of a URDF arm
    (`arm_of`) with the figures the parameters give it instead of its URDF's (arm.b, arm.fc,
    arm.tau_max, arm.g). A node's own section may give it other values than `/**` does (a
    controller's model that differs from the plant).

    Parameters
    ----------
    p : param_schema.Params
        The plant's parameters (or a controller's: its model of the arm).

    Returns
    -------
    model.ArmModel or urdf_model.UrdfModel
        The model, its masses times arm.mass_scale, carrying a point mass of arm.payload (kg).

    """
    arm, scale = arm_of(p), p.arm.mass_scale
    if arm.closed_form:
        return ArmModel(L=tuple(p.arm.L), m=tuple(scale * m for m in p.arm.m),
                        lc=tuple(p.arm.lc), I=tuple(scale * i for i in p.arm.I),
                        b=tuple(p.arm.b), fc=tuple(p.arm.fc), fs=tuple(p.arm.fs),
                        coulomb=p.arm.coulomb, coulomb_band=p.arm.coulomb_band,
                        g=p.arm.g, tau_max=p.arm.tau_max).with_payload(p.arm.payload)
    model = arm.model
    if p.arm.g != model.g:
        model = model.with_gravity(p.arm.g)
    if p.arm.b != model.b.tolist() or p.arm.fc != model.fc.tolist():
        model = model.with_friction(p.arm.b, p.arm.fc)
    if p.arm.tau_max != model.tau_max.tolist():
        model = model.with_torque_limits(p.arm.tau_max)
    if scale != 1.0:
        model = model.with_mass_scale(scale)
    return model.with_payload(p.arm.payload) if p.arm.payload else model


def robot_urdf(p):
    """
    Give the URDF of the arm the parameters name.

    A URDF arm's text is as it came; the source's arm is as its closed form prints it from
    arm.* and joints, without arm.payload and arm.mass_scale: a load or a mass error set on one
    node is that node's own, not the arm's.

    Parameters
    ----------
    p : param_schema.Params
        A node's parameters (robot, robot_description, joints, arm.*).

    Returns
    -------
    str
        The URDF text.

    """
    arm = arm_of(p)
    if not arm.closed_form:
        return arm.urdf
    return build_model(p.replace({'arm.payload': 0.0, 'arm.mass_scale': 1.0})).urdf(
        joints=p.joints)


def build_motor(p):
    """
    Build the joints' DC motor (`motor.*`, eqs. 33-34) for voltage commands.

    Parameters
    ----------
    p : param_schema.Params
        Parameters with command_interface and motor.* (a plant's or a controller's).

    Returns
    -------
    motor.Motor or None
        The motor with command_interface 'voltage'; None with effort commands.

    """
    if p.command_interface != 'voltage':
        return None
    return Motor(*(getattr(p.motor, k) for k in ('Jm', 'Bm', 'Km', 'Ra', 'r', 'v_max')))


def build_plant(p, q0=None, dq0=None):
    """
    Build the simulated arm of the plant's parameters, each effect on only where it is set.

    With joint_limits the arm gets the stops of `effects.JointLimits.for_model` where it has
    position limits.

    Parameters
    ----------
    p : param_schema.Params
        The plant's parameters.
    q0 : array_like, shape (n,), optional
        Initial joint angles (rad); None: initial_position.
    dq0 : array_like, shape (n,), optional
        Initial joint rates (rad/s); None: initial_velocity.

    Returns
    -------
    arm_plant.Plant
        The plant, at (q0, dq0), stepping `substeps` RK4 steps a period.

    Raises
    ------
    ValueError
        With joint_limits, a q0 outside a joint's limits, naming initial_position.

    """
    gap, noise = p.backlash.gap, (p.sensor.resolution, p.sensor.position_noise,
                                  p.sensor.velocity_noise)
    model, q0 = build_model(p), p.initial_position if q0 is None else q0
    return arm_plant.Plant(
        model, q0, p.initial_velocity if dq0 is None else dq0, p.substeps,
        motor=build_motor(p), deadzone=np.array(p.deadzone) if any(p.deadzone) else None,
        backlash=effects.Backlash(tuple(gap), p.backlash.stiffness, p.backlash.damping,
                                  p.backlash.inertia) if any(gap) else None,
        sensor=effects.Sensor(*noise, p.sensor.seed) if any(noise) else None,
        limits=joint_limits(model, q0) if p.joint_limits else None)


def joint_limits(model, q0):
    """
    Build the stops at the model's position limits (`effects.JointLimits.for_model` at q0).

    Parameters
    ----------
    model : model.ArmModel or urdf_model.UrdfModel
        The arm's model, whose `position_limits` (rad) place the stops.
    q0 : array_like, shape (n,)
        Initial joint angles (rad).

    Returns
    -------
    effects.JointLimits or None
        The stops; None if no joint has a limit (the source's arm).

    Raises
    ------
    ValueError
        A q0 outside a joint's limits, naming initial_position and the joint.

    """
    lower, upper = model.position_limits
    if not (np.isfinite(lower).any() or np.isfinite(upper).any()):
        return None
    q0 = np.asarray(q0, float)
    for j in np.flatnonzero((q0 < lower) | (q0 > upper)):
        raise ValueError(f'initial_position: {model.joint_names[j]} starts at {q0[j]:g}, '
                         f'outside its limits [{lower[j]:g}, {upper[j]:g}] (joint_limits)')
    return effects.JointLimits.for_model(model, q0)


# A realtime plant's step may take at most this share of its period: the rest is the node's
# publishing and the other processes on the machine. Measured here at 500 Hz: a step of 59 % of
# the period (substeps 200) published 3 to 10 states a second, one of 29 % (100) kept up.
REALTIME_SHARE = 0.5


def check_keeps_up(p, rounds=5):
    """
    Check that a realtime plant's step takes at most REALTIME_SHARE of its period here.

    The step is timed now: the median of `rounds` rounds of steps (each 2 ms or one step). A
    late tick takes the steps of the periods it missed, so a plant slower than its rate falls
    further behind at every tick. A lockstep plant (mode other than 'realtime') passes untimed.

    Parameters
    ----------
    p : param_schema.Params
        The plant's parameters (mode, rate_hz, substeps and all build_plant reads).
    rounds : int, optional
        Rounds of steps timed.

    Raises
    ------
    param_schema.ConfigError
        A step too slow, naming substeps and rate_hz and the substeps that would fit.

    """
    if p.mode != 'realtime':
        return
    plant, period, zero = build_plant(p), 1.0 / p.rate_hz, np.zeros(len(p.joints))
    seconds, count = [], 1
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(count):
            plant.step(zero, period)
        seconds.append((time.perf_counter() - start) / count)
        count = max(1, int(2e-3 / max(seconds[-1], 1e-9)))
    step = float(np.median(seconds))
    if step > REALTIME_SHARE * period:
        fits = int(p.substeps * REALTIME_SHARE * period / step)
        fix = f'substeps {fits} would fit' if fits else 'not even one substep fits'
        raise ConfigError(f'substeps: a step of {p.substeps} substeps takes {step * 1e3:.3g} '
                          f'ms here, over {REALTIME_SHARE:.0%} of the realtime period of '
                          f'{period * 1e3:.3g} ms (rate_hz {p.rate_hz:g}): the plant could '
                          f'not keep up; {fix}')


def describe_plant(p):
    """
    Say in one line what the plant's commands are and which effects are on, for its log.

    Parameters
    ----------
    p : param_schema.Params
        The plant's parameters (command_interface, the effects', joint_limits).

    Returns
    -------
    str
        The line.

    """
    values = p.to_dict()     # the effects by name, as the log names them
    on = [f'{k} {values[k]}' for k in ('deadzone', 'backlash.gap', 'arm.fc', 'sensor.resolution',
                                       'sensor.position_noise', 'sensor.velocity_noise') if any(
        np.atleast_1d(values[k]))]
    closed_form = 'arm.coulomb' in p
    stiction = closed_form and p.arm.coulomb == 'stiction' and any(p.arm.fs)
    if closed_form and (any(p.arm.fc) or stiction):
        on.append(f'coulomb {p.arm.coulomb}')
    if p.joint_limits:
        on.append('joint limits')
    limit = (f'|tau| <= {efforts(p.arm.tau_max, arm_of(p).model)}'
             if p.command_interface != 'voltage' else
             f'|v| <= {p.motor.v_max} V to DC motors (eqs. 33-34)')
    return f'{p.command_interface} commands, {limit}; ' + (
        ', '.join(on) if on else 'no dead-zone, backlash, Coulomb friction, joint limits or '
                                 'sensor effects')

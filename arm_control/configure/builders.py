"""
Build what a set of parameters describes: the simulated arm, the control law, the reference.

The plant's arm is its model (closed form or URDF), its motors, effects and joint stops; the
checks say whether it can run (a realtime step in time). The law's gains are designed (eqs. 38,
46-47), its closed loop checked stable and linear within its command limit. The reference node's
`kind` is step, sine, waypoints or trajectory (a file).
"""

import functools
import itertools
import time

import numpy as np

from ..sim import arm_plant, effects
from . import arms
from ..control import computed_torque, ctc_design, design, independent_joint
from ..messages import joint_messages
from ..reference import signals
from ..reference.sample import MAX_POINTS, Sample
from ..reference.trajectory import Trajectory
from .arms import arm_of
from ..model.closed_form import ArmModel
from ..model.motor import Motor
from ..params.schema import ConfigError
from ..params.declarations import TYPES
from ..model.units import efforts


def build_model(p):
    """
    Build the arm's model from the parameters, masses scaled and with the payload.

    The model is the closed form of the source's arm from `arm.*`, or the model of a URDF arm
    (`arm_of`) with the figures the parameters give it instead of its URDF's (arm.b, arm.fc,
    arm.tau_max, arm.g). A node's own section may give it other values than `/**` does (a
    controller's model that differs from the plant).

    Parameters
    ----------
    p : schema.Params
        The plant's parameters (or a controller's: its model of the arm).

    Returns
    -------
    model.ArmModel or urdf.UrdfModel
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
    p : schema.Params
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
    p : schema.Params
        Parameters with command_interface and motor.* (a plant's or a controller's).

    Returns
    -------
    motor.Motor or None
        The motor with command_interface 'voltage'; None with effort commands.

    """
    if p.command_interface != 'voltage':
        return None
    return Motor(*(getattr(p.motor, k) for k in ('Jm', 'Bm', 'Km', 'Ra', 'r', 'v_max')))


def build_plant(p, q0=None, dq0=None, model=None):
    """
    Build the simulated arm of the plant's parameters, each effect on only where it is set.

    With joint_limits the arm gets the stops of `effects.JointLimits.for_model` where it has
    position limits.

    Parameters
    ----------
    p : schema.Params
        The plant's parameters.
    q0 : array_like, shape (n,), optional
        Initial joint angles (rad); None: initial_position.
    dq0 : array_like, shape (n,), optional
        Initial joint rates (rad/s); None: initial_velocity.
    model : model.ArmModel or urdf.UrdfModel, optional
        The arm's model, `build_model(p)`; None: built here.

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
    model = build_model(p) if model is None else model
    q0 = p.initial_position if q0 is None else q0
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
    model : model.ArmModel or urdf.UrdfModel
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


def check_keeps_up(built, rounds=5):
    """
    Check that a realtime plant's step takes at most REALTIME_SHARE of its period here.

    The step of the plant built (`Built.plant`) is timed now: the median of `rounds` rounds of
    steps (each 2 ms or one step), after which the plant is reset to its initial state. A late
    tick takes the steps of the periods it missed, so a plant slower than its rate falls
    further behind at every tick. A lockstep plant (mode other than 'realtime') passes untimed.

    Parameters
    ----------
    built : Built
        The plant's parameters (mode, rate_hz, substeps and all build_plant reads) and the
        plant they build.
    rounds : int, optional
        Rounds of steps timed.

    Raises
    ------
    schema.ConfigError
        A step too slow, naming substeps and rate_hz and the substeps that would fit.

    """
    p = built.p
    if p.mode != 'realtime':
        return
    plant, period, zero = built.plant, 1.0 / p.rate_hz, np.zeros(len(p.joints))
    seconds, count = [], 1
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(count):
            plant.step(zero, period)
        seconds.append((time.perf_counter() - start) / count)
        count = max(1, int(2e-3 / max(seconds[-1], 1e-9)))
    plant.reset()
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
    p : schema.Params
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


def command_limit(p):
    """
    Give the controller's bound on its commands.

    Parameters
    ----------
    p : schema.Params
        The controller's parameters (command_interface, torque_limit, motor.v_max).

    Returns
    -------
    float or ndarray, shape (n,)
        torque_limit (N m; an array of one per joint on a URDF arm) with effort commands, or
        motor.v_max (V) with voltage commands.

    """
    if p.command_interface == 'voltage':
        return p.motor.v_max
    limit = p.torque_limit
    return np.array(limit, float) if isinstance(limit, list) else limit


def joint_design(p):
    """
    Give (Jp, B, K) of eq. 34 for eq. 38's design of the PD gains.

    Parameters
    ----------
    p : schema.Params
        The controller's parameters (command_interface, pd.Jp, pd.B, pd.K, motor.*).

    Returns
    -------
    Jp : ndarray
        Inertia each joint presents (kg m^2): pd.Jp, or with voltage commands the motor's
        (`Motor.joint_model` of pd.Jp and pd.B).
    B : float or ndarray
        Damping (N m s/rad): pd.B, or the motor's.
    K : float or ndarray
        Input gain: pd.K with effort commands; the motor's (N m/V) with voltage commands,
        where pd.K is not used.

    """
    motor = build_motor(p)
    if motor is None:
        return np.asarray(p.pd.Jp, float), p.pd.B, p.pd.K
    return motor.joint_model(p.pd.Jp, p.pd.B)


def controller_model(p, model):
    """
    Give the arm as CTC and PD+G see it, and the joint torque per unit of command.

    Parameters
    ----------
    p : schema.Params
        The controller's parameters (command_interface, motor.*).
    model : model.ArmModel or urdf.UrdfModel
        The controller's model of the arm (`builders.build_model`).

    Returns
    -------
    model : model.ArmModel or urdf.UrdfModel
        The arm itself with effort commands; with voltage commands, with the motor's rotor
        inertia and damping (`Motor.arm`).
    gain : float or ndarray
        1 with effort commands; the motor's joint torque per volt (N m/V) with voltage.

    """
    motor = build_motor(p)
    return (model, 1.0) if motor is None else (motor.arm(model), motor.gain)


# The smallest error (rad) and error rate (rad/s) at which a law's command may reach its limit:
# a design that saturates below it is a relay for every error the source's figures show
# (0.01-0.05 rad), its gains beyond what the limit lets it use.
LINEAR_RANGE = 1e-3
_GAINS = {'ctc': 'ctc.poles'}   # what sets each law's gains; eq. 38's pd.* for the others


def check_controller(built):
    """
    Check the controller's parameters as a whole, on the model and the laws they build.

    Its torque limit (with effort commands) must be within the arm's, and every law (so a
    later switch of type cannot fail) designed, stable, and linear over LINEAR_RANGE. Each law
    is reset after its check: `Built.law_of` gives it as it was built.

    Parameters
    ----------
    built : Built
        The controller's parameters and what they build.

    Raises
    ------
    ValueError
        A torque_limit above arm.tau_max, or a law unstable or saturating within LINEAR_RANGE
        (`design.UnstableDesign`), naming the parameters.

    """
    p, model = built.p, built.model
    over = np.asarray(p.torque_limit) > np.asarray(p.arm.tau_max)
    if p.command_interface == 'effort' and over.any():
        at = f' on {p.joints[int(np.argmax(over))]}' if over.ndim else ''
        raise ValueError(f'torque_limit: {efforts(p.torque_limit, model)} is above the arm\'s '
                         f'actuator limit arm.tau_max = {efforts(p.arm.tau_max, model)}{at}')
    for kind in TYPES:
        law = built.law_of(kind)
        _check_linear_range(law, command_limit(p), f'{kind.upper()} ('
                            f'{_GAINS.get(kind, "pd.wn, pd.zeta, pd.Jp, pd.B, pd.K")})')
        law.reset()


def _check_linear_range(law, limit, what):
    """
    Refuse a law whose command would saturate within LINEAR_RANGE of the reference.

    The law is refused if its command on a joint moves by more than that joint's `limit` (a
    scalar or one per joint) for an error (or error rate) of LINEAR_RANGE on one joint,
    measured on the law itself at rest at q = 0.
    """
    n = len(np.atleast_1d(law.Kp if hasattr(law, 'Kp') else law.Ki))
    zero, limit = np.zeros(n), np.broadcast_to(limit, (n,))

    def command(e, de):
        law.reset()
        return np.asarray(law.update(0.0, zero, zero, Sample(e, de, zero)))

    rest = command(zero, zero)
    for j, unit in itertools.product(range(n), ('rad', 'rad/s')):
        error = LINEAR_RANGE * np.eye(n)[j]
        moved = np.abs((command(error, zero) if unit == 'rad' else command(zero, error)) - rest)
        worst = int(np.argmax(np.where(moved <= limit, -np.inf, moved / limit)))
        if not moved[worst] <= limit[worst]:
            on = f' on joint {worst + 1}' if worst != j else ''
            raise design.UnstableDesign(
                f'{what}: an error of {LINEAR_RANGE:g} {unit} on joint {j + 1} moves its command'
                f'{on} by {moved[worst]:.4g}, more than the limit {limit[worst]:g}: its gains '
                f'are beyond what the limit lets it use')


def build_law(p, model):
    """
    Build the control law selected by `type`, its gains designed, its closed loop checked.

    PD, PID and PD+G take eq. 38's gains from pd.wn and pd.zeta (`joint_design`); CTC takes
    its state feedback from ctc.poles.

    Parameters
    ----------
    p : schema.Params
        The controller's parameters (type, antiwindup, pd.*, pid.ki, ctc.*, the limit's).
    model : model.ArmModel or urdf.UrdfModel
        The controller's model of the arm (`builders.build_model`).

    Returns
    -------
    independent_joint.PD, independent_joint.PID, independent_joint.PDG or computed_torque.CTC
        The law.

    Raises
    ------
    design.UnstableDesign
        A closed loop not stable (a ValueError), naming the offending poles.

    """
    kind, limit, aw = p.type, command_limit(p), p.antiwindup
    model, gain = controller_model(p, model)
    if kind == 'ctc':
        K = ctc_design.ctc_state_feedback(p.ctc.poles)
        design.check_stable(ctc_design.ctc_poles(K, p.ctc.ki),
                            'CTC with its integrator (ctc.poles, ctc.ki)')
        return computed_torque.CTC(model, K, p.ctc.ki, limit, aw, gain)
    Jp, B, K = joint_design(p)
    Kp, Kd = design.pd_gains(p.pd.zeta, p.pd.wn, Jp, B, K)
    Ki = p.pid.ki if kind == 'pid' else None
    for i, poles in enumerate(design.independent_joint_poles(Kp, Kd, Jp, B, K, Ki)):
        design.check_stable(poles, f'{kind.upper()} on joint {i + 1} (pd.*, pid.ki)')
    if kind == 'pid':
        return independent_joint.PID(Kp, Kd, Ki, limit, aw)
    if kind == 'pdg':
        return independent_joint.PDG(Kp, Kd, model, gain)
    return independent_joint.PD(Kp, Kd)


def trajectory_points(p):
    """
    Give the reference of `kind` as JointTrajectory points in the order of `joints`.

    More than reference.MAX_POINTS points are refused before any is made; a trajectory file's
    as the controller refuses them.

    Parameters
    ----------
    p : schema.Params
        The reference node's parameters (kind, joints and the kind's own).

    Returns
    -------
    times : ndarray, shape (m,)
        Time from start of each point (s).
    positions : ndarray, shape (m, n)
        q at each point (rad).
    velocities, accelerations, effort : ndarray, shape (m, n), or None
        q' (rad/s), q'' (rad/s^2) and a feed-forward torque (N m) at each point; None: not
        given.

    Raises
    ------
    schema.ConfigError
        Too many points, waypoints of the wrong length, or a trajectory file that is missing
        or unusable, naming the parameter.

    """
    if p.kind == 'step':
        return np.zeros(1), np.array([p.step.target]), None, None, None
    if p.kind == 'sine':
        ratio = p.sine.duration / p.sine.dt
        count = round(ratio) + 1 if ratio < 2 * MAX_POINTS else ratio
        if count > MAX_POINTS:
            raise ConfigError(f'sine.duration / sine.dt = {p.sine.duration:g} s / '
                              f'{p.sine.dt:g} s gives {count:.6g} points, more than the '
                              f'{MAX_POINTS} a trajectory may have')
        return (*signals.sine_points(p.sine.amplitude, p.sine.omega, p.sine.phase,
                                     p.sine.offset, p.sine.duration, p.sine.dt),
                None)
    if p.kind == 'trajectory':
        if not p.trajectory.file:
            raise ConfigError('trajectory.file: kind trajectory needs the path of a file')
        from ..messages.trajectory_file import trajectory_file
        try:
            return joint_messages.trajectory_arrays(trajectory_file(p.trajectory.file),
                                                    p.joints, arms.arm_of(p).mimic)
        except ValueError as err:
            raise ConfigError(f'trajectory.file: {err}') from None
    times, flat = np.asarray(p.waypoints.times, float), np.asarray(p.waypoints.positions)
    if times.size > MAX_POINTS:
        raise ConfigError(f'waypoints.times: {times.size} points, more than the '
                          f'{MAX_POINTS} a trajectory may have')
    n = len(p.joints)
    if flat.size != n * times.size:
        raise ConfigError(f'waypoints.positions needs {n} values per time (the joints '
                          f'{p.joints}), {n * times.size} in all, got {flat.size}')
    return times, flat.reshape(-1, n), None, None, None


def build_trajectory(p):
    """
    Build the reference of `kind` as the controller samples it (joint_trajectory_controller rules).

    Parameters
    ----------
    p : schema.Params
        The reference node's parameters.

    Returns
    -------
    trajectory.Trajectory
        The trajectory of `trajectory_points`, from t = 0.

    Raises
    ------
    schema.ConfigError
        As `trajectory_points`.
    ValueError
        Points that `trajectory.Trajectory` refuses.

    """
    return Built(p).trajectory


class Built:
    """
    What a node's parameters describe, each part built the first time it is asked for, then kept.

    The checks of `validation.build` run on these parts, and the node or the offline run uses
    the same ones: the model, the plant on that model, the laws on it, the reference's points.
    A part the parameters do not describe raises as its builder does when asked for.

    Parameters
    ----------
    p : schema.Params
        A node's parameters (validated or not: `validation.build` checks them).

    Attributes
    ----------
    p : schema.Params
        The parameters.

    """

    def __init__(self, p):
        self.p, self._laws = p, {}

    def __reduce__(self):
        # pickled as its parameters, what it builds rebuilt where it is unpickled (a Pinocchio
        # model does not pickle, and a cluster's worker builds its own)
        return Built, (self.p,)

    @functools.cached_property
    def model(self):
        """Give the arm's model, model.ArmModel or urdf.UrdfModel, of `build_model`."""
        return build_model(self.p)

    @functools.cached_property
    def plant(self):
        """Give the simulated arm on `model` (`build_plant`): an arm_plant.Plant at its start."""
        return build_plant(self.p, model=self.model)

    @property
    def law(self):
        """Give the law of `type`, `law_of(p.type)`."""
        return self.law_of(self.p.type)

    def law_of(self, kind):
        """
        Give the law of type `kind` on `model`, built at the first call (`build_law`).

        Parameters
        ----------
        kind : {'pd', 'pid', 'pdg', 'ctc'}
            The law.

        Returns
        -------
        independent_joint.PD, independent_joint.PID, independent_joint.PDG or computed_torque.CTC
            The law, the same object at every call.

        """
        if kind not in self._laws:
            self._laws[kind] = build_law(self.p.replace({'type': kind}), self.model)
        return self._laws[kind]

    @functools.cached_property
    def points(self):
        """Give the reference's times and fields, as `trajectory_points` gives them."""
        return trajectory_points(self.p)

    @functools.cached_property
    def trajectory(self):
        """Give the reference of `points` as the controller samples it (trajectory.Trajectory)."""
        times, positions, velocities, accelerations, effort = self.points
        return Trajectory(times, positions, velocities, accelerations, effort=effort)

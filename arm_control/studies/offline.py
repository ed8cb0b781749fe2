"""
Simulate the closed loop offline from the three nodes' parameters.

The parameters are as `validation.load` returns them, or what `validation.build` built from
them: the plant, the controller and the reference they describe, simulated by
`simulate.simulate`, the reference as the controller follows it.
"""

import numpy as np

from ..configure import builders
from ..messages import cdr
from ..params import schema
from ..reference import signals
from ..sim import simulate
from ..runtime import tracking


def reference_of(p):
    """
    Build the exact reference of `kind` from the reference parameters `p`.

    A step or a sine exactly; the points of waypoints or a trajectory file sampled from t = 0
    (`followed` samples them as a controller does, from the state it starts at).

    Parameters
    ----------
    p : schema.Params or builders.Built
        The reference node's parameters, or those and what they build.

    Returns
    -------
    reference.Step, reference.Sine or reference.Trajectory
        The reference.

    """
    built = _built(p)
    p = built.p
    if p.kind == 'step':
        return signals.Step(p.step.target)
    if p.kind == 'sine':
        return signals.Sine(p.sine.amplitude, p.sine.omega, p.sine.phase,
                            p.sine.offset)
    return built.trajectory


def _built(p):
    """Give `p` if it is a builders.Built, else what the parameters `p` build."""
    return p if isinstance(p, builders.Built) else builders.Built(p)


def followed(msg, joints, q0, dq0):
    """
    Give the reference a controller follows when it has the trajectory `msg` at its first state.

    The controller's own rules (`tracking.Tracker`: joints by name, from the measured state, the
    degree the fields give).

    Parameters
    ----------
    msg : cdr.JointTrajectory
        The trajectory.
    joints : sequence of str
        The controller's joint names.
    q0 : array_like, shape (n,)
        Joint positions of the first state, at t = 0 (rad).
    dq0 : array_like, shape (n,)
        Joint velocities of the first state (rad/s).

    Returns
    -------
    reference.Trajectory
        The trajectory as the controller samples it.

    Raises
    ------
    ValueError
        As the controller refuses a trajectory.

    """
    tracker = tracking.Tracker(joints)
    tracker.trajectory(msg)
    tracker.state(0, np.array(q0, float), np.array(dq0, float))
    return tracker.reference


def run(plant_p, controller_p, reference_p, rate=None, duration=None, ref=None, progress=None):
    """
    Simulate with the three nodes' parameters (as `validation.load` returns them).

    Or with the reference `ref` instead of the reference node's; a trajectory file as the
    controller follows it (`followed`). The plant's and the controller's joints must be the
    same (their arms may differ: a controller's model of another URDF). Given what
    `validation.build` built, the run steps that plant with that law (the plant from its
    initial state: a plant is run once).

    Parameters
    ----------
    plant_p : schema.Params or builders.Built
        The plant node's parameters: the arm simulated, its effects, rate and initial state.
    controller_p : schema.Params or builders.Built
        The controller node's parameters: the law, its gains and its model of the arm.
    reference_p : schema.Params or builders.Built
        The reference node's parameters: what is followed when `ref` is None.
    rate : float, optional
        Control rate (Hz); None: the plant's rate_hz.
    duration : float
        Length of the run (s); needed: with the default None `simulate.simulate` raises
        TypeError.
    ref : reference.Step, reference.Sine or reference.Trajectory, optional
        The reference followed instead of the reference node's.
    progress : callable, optional
        Told how far the run has got, as `simulate.simulate` tells it.

    Returns
    -------
    simulate.Run
        The run.

    Raises
    ------
    schema.ConfigError
        If the plant's and the controller's joints differ.

    """
    plant, controller, reference = (_built(p) for p in (plant_p, controller_p, reference_p))
    plant_p, controller_p, reference_p = plant.p, controller.p, reference.p
    if plant_p.joints != controller_p.joints:
        raise schema.ConfigError(f'joints: the controller\'s {controller_p.joints} are '
                                 f'not the plant\'s {plant_p.joints}')
    if ref is None and reference_p.kind == 'trajectory':
        ref = followed(cdr.JointTrajectory(0, reference_p.joints, *reference.points),
                       controller_p.joints, plant_p.initial_position, plant_p.initial_velocity)
    return simulate.simulate(plant.plant, controller.law,
                             reference_of(reference) if ref is None else ref,
                             duration, plant_p.rate_hz if rate is None else rate, progress)

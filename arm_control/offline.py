"""
The closed loop offline from the three nodes' parameters (as `config.load` returns them): the
plant, the controller and the reference they describe, simulated by `simulate.simulate`, the
reference as the controller follows it.
"""

import numpy as np

from . import cdr, config, reference, simulate, tracking


def reference_of(p):
    """The exact reference of `kind` (step or sine) from the reference parameters `p`; the
    points of waypoints or a trajectory file sampled from t = 0 (`followed` samples them as a
    controller does, from the state it starts at)."""
    if p['kind'] == 'step':
        return reference.Step(p['step.target'])
    if p['kind'] == 'sine':
        return reference.Sine(p['sine.amplitude'], p['sine.omega'], p['sine.phase'],
                              p['sine.offset'])
    return config.build_trajectory(p)


def followed(msg, joints, q0, dq0):
    """
    The reference a controller follows when it has the trajectory `msg` (a
    `cdr.JointTrajectory`) at its first state, (q0, dq0) at t = 0: its own rules
    (`tracking.Tracker`: joints by name, from the measured state, the degree the fields give).
    Raises ValueError as the controller refuses a trajectory.
    """
    tracker = tracking.Tracker(joints)
    tracker.trajectory(msg)
    tracker.state(0, np.array(q0, float), np.array(dq0, float))
    return tracker.reference


def run(plant_p, controller_p, reference_p, rate=None, duration=None, ref=None):
    """
    Simulate with the three nodes' parameters (as `config.load` returns them), or with the
    reference `ref` instead of the reference node's; a trajectory file as the controller
    follows it (`followed`). The plant's and the controller's joints must be the same (their
    arms may differ: a controller's model of another URDF).
    """
    if plant_p['joints'] != controller_p['joints']:
        raise config.ConfigError(f'joints: the controller\'s {controller_p["joints"]} are not '
                                 f'the plant\'s {plant_p["joints"]}')
    if ref is None and reference_p['kind'] == 'trajectory':
        ref = followed(cdr.JointTrajectory(0, reference_p['joints'], *config.trajectory_points(
            reference_p)), controller_p['joints'], plant_p['initial_position'],
            plant_p['initial_velocity'])
    law = config.build_law(controller_p, config.build_model(controller_p))
    return simulate.simulate(config.build_plant(plant_p), law,
                             reference_of(reference_p) if ref is None else ref,
                             duration, plant_p['rate_hz'] if rate is None else rate)

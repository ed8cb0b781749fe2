"""
Switch the law while the loop runs: the torque jump, and what bumpless transfer costs after.

The bumpless transfer is `independent_joint`'.

The runs are the controller node's own loop without ROS: a `tracking.Tracker` answers each state
of the offline plant, following the reference node's trajectory, and at `at` seconds the law is
switched as `ros2 param set /controller type ...` does (`Tracker.switch`).
"""

import numpy as np

from ..configure import builders
from ..messages import cdr
from ..runtime import tracking

LAWS = ('pd', 'pid', 'pdg', 'ctc')


def _check_times(at, after, rate):
    """Refuse a switch before 0 s or less than one step after it, naming at or after."""
    if not at >= 0.0:
        raise ValueError(f'--at {at}: the switch needs a time >= 0 s')
    if not round(after * rate) >= 1:
        raise ValueError(f'--after {after}: at least one control step ({1 / rate:g} s) must '
                         f'run after the switch')


def switch_run(plant_p, controller_p, reference_p, old, new, at=10.0, after=20.0,
               bumpless=False):
    """
    Run `old` until `at` s, then `new` for `after` s more, at the plant's rate.

    Parameters
    ----------
    plant_p : schema.Params
        The plant node's parameters.
    controller_p : schema.Params
        The controller node's parameters (its type is replaced by `old`, then `new`).
    reference_p : schema.Params
        The reference node's parameters: the trajectory followed (`builders.trajectory_points`).
    old : str
        The law before the switch: one of LAWS.
    new : str
        The law after the switch: one of LAWS.
    at : float, optional
        Time of the switch (s).
    after : float, optional
        Time run after the switch (s).
    bumpless : bool, optional
        Switch with bumpless transfer (`tracking.Tracker.switch`).

    Returns
    -------
    jump : ndarray, shape (n,)
        Per joint, the new law's first command less the one the old law gives at that state
        (N m, after the limit).
    e : ndarray, shape (steps after the switch, n)
        The tracking error from the switch on (rad).

    Raises
    ------
    ValueError
        A switch before 0 s, or less than one control step run after it, naming at or after.

    """
    rate, limit = plant_p.rate_hz, builders.command_limit(controller_p)
    _check_times(at, after, rate)
    plant, model = builders.build_plant(plant_p), builders.build_model(controller_p)
    trackers = [tracking.Tracker(controller_p.joints, builders.build_law(
        controller_p.replace({'type': old}), model), limit)
        for _ in range(2)]   # and one that stays
    msg = cdr.JointTrajectory(0, controller_p.joints,
                              *builders.trajectory_points(reference_p))
    for tracker in trackers:
        tracker.trajectory(msg)
    dt_ns, switch = int(round(1e9 / rate)), int(round(at * rate))
    new_law, errors = builders.build_law(controller_p.replace({'type': new}), model), []
    for k in range(switch + int(round(after * rate))):
        q, dq = plant.measure()
        if k == switch:
            trackers[0].switch(new_law, bumpless)
        step = trackers[0].state(k * dt_ns, q, dq)
        if k <= switch:
            kept = trackers[1].state(k * dt_ns, q, dq)
        if k == switch:
            jump = step.command - kept.command
        if k >= switch:
            errors.append(step.ref.q - q)
        plant.step(step.command, 1.0 / rate)
    return jump, np.array(errors)


def compare(plant_p, controller_p, reference_p, at=10.0, after=20.0, progress=None):
    """
    Run every switch between two of LAWS, and into a law with an integrator also bumpless.

    Parameters
    ----------
    plant_p : schema.Params
        The plant node's parameters, of every run (`switch_run`).
    controller_p : schema.Params
        The controller node's parameters, its type set to each law in turn.
    reference_p : schema.Params
        The reference node's parameters: the trajectory of every run.
    at : float, optional
        Time of the switch (s).
    after : float, optional
        Time run after the switch (s).
    progress : callable, optional
        Called with a description of each switch ('pd -> pid (bumpless)') before it runs.

    Returns
    -------
    list of dict
        One dict per (old, new, bumpless): 'old', 'new', 'bumpless', 'jump' the largest
        |new - old| over the joints (N m) and, after the switch, 'max_abs_error' and
        'rms_error' over the `after` seconds and 'late_max_abs_error' over their last quarter
        (rad), where a slow integrator's bias shows.

    Raises
    ------
    ValueError
        A switch before 0 s, or less than one control step run after it (`switch_run`).

    """
    _check_times(at, after, plant_p.rate_hz)   # before the first run, not after it
    rows = []
    for old in LAWS:
        for new in LAWS:
            for bumpless in (False, True) if new in ('pid', 'ctc') else (False,):
                if old == new:
                    continue
                if progress:
                    progress(f'{old} -> {new}{" (bumpless)" if bumpless else ""}')
                jump, e = switch_run(plant_p, controller_p, reference_p, old, new, at, after,
                                     bumpless)
                rows.append({'old': old, 'new': new, 'bumpless': bumpless,
                             'jump': float(np.max(np.abs(jump))),
                             'max_abs_error': float(np.max(np.abs(e))),
                             'rms_error': float(np.sqrt(np.mean(e ** 2))),
                             'late_max_abs_error': float(np.max(np.abs(e[-len(e) // 4:])))})
    return rows

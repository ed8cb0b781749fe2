"""
Switching the law while the loop runs: the torque jump at the switch, and what the bumpless
transfer of `control_laws` costs afterwards.

The runs are the controller node's own loop without ROS: a `tracking.Tracker` answers each state
of the offline plant, following the reference node's trajectory, and at `at` seconds the law is
switched as `ros2 param set /controller type ...` does (`Tracker.switch`).
"""

import numpy as np

from . import cdr, controllers, plants, references, tracking

LAWS = ('pd', 'pid', 'pdg', 'ctc')


def switch_run(plant_p, controller_p, reference_p, old, new, at=10.0, after=20.0,
               bumpless=False):
    """
    Run `old` until `at` s, then `new` for `after` s more, at the plant's rate.

    Returns
    -------
    jump : per joint, the new law's first command less the one the old law gives at that
        state (N m, after the limit)
    e : array (steps after the switch, joints), the tracking error from the switch on
    """
    rate, limit = plant_p.rate_hz, controllers.command_limit(controller_p)
    plant, model = plants.build_plant(plant_p), plants.build_model(controller_p)
    trackers = [tracking.Tracker(controller_p.joints, controllers.build_law(
        controller_p.replace({'type': old}), model), limit)
        for _ in range(2)]   # and one that stays
    msg = cdr.JointTrajectory(0, controller_p.joints,
                              *references.trajectory_points(reference_p))
    for tracker in trackers:
        tracker.trajectory(msg)
    dt_ns, switch = int(round(1e9 / rate)), int(round(at * rate))
    new_law, errors = controllers.build_law(controller_p.replace({'type': new}), model), []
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
    Every switch between two of LAWS, without and (into a law with an integrator) with
    bumpless transfer: one dict per (old, new, bumpless) with the largest jump |new - old| over
    the joints (N m) and, after the switch, max |e| and RMS e over the `after` seconds and
    max |e| over their last quarter (rad), where a slow integrator's bias shows.
    """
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

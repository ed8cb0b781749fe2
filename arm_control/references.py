"""The reference node's trajectory from its parameters (`kind`: step, sine, waypoints, file)."""

import numpy as np

from . import reference, tracking
from .param_schema import ConfigError


def trajectory_points(p):
    """
    The reference of `kind` as JointTrajectory points in the order of `joints`: times,
    positions, velocities, accelerations, effort (None: not given). More than
    reference.MAX_POINTS points are refused before any is made; a trajectory file's, as the
    controller refuses them.
    """
    if p.kind == 'step':
        return np.zeros(1), np.array([p.step.target]), None, None, None
    if p.kind == 'sine':
        ratio = p.sine.duration / p.sine.dt
        count = round(ratio) + 1 if ratio < 2 * reference.MAX_POINTS else ratio
        if count > reference.MAX_POINTS:
            raise ConfigError(f'sine.duration / sine.dt = {p.sine.duration:g} s / '
                              f'{p.sine.dt:g} s gives {count:.6g} points, more than the '
                              f'{reference.MAX_POINTS} a trajectory may have')
        return (*reference.sine_points(p.sine.amplitude, p.sine.omega, p.sine.phase,
                                       p.sine.offset, p.sine.duration, p.sine.dt),
                None)
    if p.kind == 'trajectory':
        if not p.trajectory.file:
            raise ConfigError('trajectory.file: kind trajectory needs the path of a file')
        from .bag import trajectory_file
        try:
            return tracking.trajectory_arrays(trajectory_file(p.trajectory.file),
                                              p.joints)
        except ValueError as err:
            raise ConfigError(f'trajectory.file: {err}') from None
    times, flat = np.asarray(p.waypoints.times, float), np.asarray(p.waypoints.positions)
    if times.size > reference.MAX_POINTS:
        raise ConfigError(f'waypoints.times: {times.size} points, more than the '
                          f'{reference.MAX_POINTS} a trajectory may have')
    n = len(p.joints)
    if flat.size != n * times.size:
        raise ConfigError(f'waypoints.positions needs {n} values per time (the joints '
                          f'{p.joints}), {n * times.size} in all, got {flat.size}')
    return times, flat.reshape(-1, n), None, None, None


def build_trajectory(p, t0=0.0, start=None):
    """The reference of `kind` as the controller samples it (joint_trajectory_controller rules)."""
    times, positions, velocities, accelerations, effort = trajectory_points(p)
    return reference.Trajectory(times, positions, velocities, accelerations, t0=t0, start=start,
                                effort=effort)

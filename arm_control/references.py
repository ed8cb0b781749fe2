"""
Build the reference node's trajectory from its parameters.

`kind` is step, sine, waypoints or trajectory (a file).
"""

import numpy as np

from . import arms, reference, tracking
from .param_schema import ConfigError


def trajectory_points(p):
    """
    Give the reference of `kind` as JointTrajectory points in the order of `joints`.

    More than reference.MAX_POINTS points are refused before any is made; a trajectory file's
    as the controller refuses them.

    Parameters
    ----------
    p : param_schema.Params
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
    param_schema.ConfigError
        Too many points, waypoints of the wrong length, or a trajectory file that is missing
        or unusable, naming the parameter.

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
        from .trajectory_file import trajectory_file
        try:
            return tracking.trajectory_arrays(trajectory_file(p.trajectory.file),
                                              p.joints, arms.arm_of(p).mimic)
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
    """
    Build the reference of `kind` as the controller samples it (joint_trajectory_controller rules).

    Parameters
    ----------
    p : param_schema.Params
        The reference node's parameters.
    t0 : float, optional
        Start time of the trajectory (s).
    start : sample.Sample, optional
        The state at t0, from which q_d goes to the first point (`trajectory.Trajectory`).

    Returns
    -------
    trajectory.Trajectory
        The trajectory of `trajectory_points`.

    Raises
    ------
    param_schema.ConfigError
        As `trajectory_points`.
    ValueError
        Points that `trajectory.Trajectory` refuses.

    """
    times, positions, velocities, accelerations, effort = trajectory_points(p)
    return reference.Trajectory(times, positions, velocities, accelerations, t0=t0, start=start,
                                effort=effort)

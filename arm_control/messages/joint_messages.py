"""
A JointState's and a JointTrajectory's values in the controller's joint order, checked.

`tracking.Tracker` takes them so; the names are also `tracking`'s.
"""

import math

import numpy as np

from . import cdr


class JointNamesError(ValueError):
    """A trajectory that does not name the controller's joints (the action's INVALID_JOINTS)."""


def trajectory_arrays(msg, joints, mimic=()):
    """
    Give the fields of a `cdr.JointTrajectory` in the order of `joints`.

    As joint_trajectory_controller (without allow_partial_joints_goal), a trajectory names each
    of `joints` once and no other joint; a mimic joint of the URDF may be named too, and its
    values are left out (it follows its joint: `mimic_deviation`).

    Parameters
    ----------
    msg : cdr.JointTrajectory
        The trajectory as read.
    joints : sequence of str
        The controller's joints, in the order of q.
    mimic : sequence of tuple, optional
        (joint, the joint it follows, multiplier, offset) of each mimic joint
        (`urdf.UrdfModel.mimic`).

    Returns
    -------
    times : ndarray, shape (m,)
        time_from_start of each point (s).
    positions, velocities, accelerations, effort : ndarray, shape (m, n) or None
        The fields (rad, rad/s, rad/s^2, N m); a field not given: None.

    Raises
    ------
    ValueError
        Unless the names are `joints` (in any order) and mimic joints, each once
        (JointNamesError), and every point has positions and one value per name in each field
        it gives.

    """
    names = list(msg.joint_names)
    followers = [m[0] for m in mimic]
    unknown = [n for n in names if n not in joints and n not in followers]
    if unknown:
        also = f' nor its mimic joints {followers}' if followers else ''
        raise JointNamesError(f'trajectory names {unknown}, not among the arm\'s joints '
                              f'{list(joints)}{also}')
    twice = sorted({n for n in names if names.count(n) > 1})
    missing = [j for j in joints if j not in names]
    if twice or missing:
        raise JointNamesError(f'trajectory joints {names} do not name each of {list(joints)} '
                              f'once' + (f': {twice} twice' if twice else f': {missing} missing'))
    if not msg.times.size:
        raise ValueError('trajectory has no points')
    order = [names.index(j) for j in joints]
    fields = []
    for name in cdr.FIELDS:
        values = getattr(msg, name)
        if values is None:
            if name == 'positions':
                raise ValueError('trajectory points have no positions')
            fields.append(None)
        elif values.shape[1] != len(names):
            raise ValueError(f'every point needs {len(names)} {name}, got {values.shape[1]}')
        else:
            fields.append(values[:, order])
    return (msg.times, *fields)


def mimic_deviation(msg, mimic):
    """
    Tell how far a trajectory's positions of mimic joints are from what they follow.

    A mimic joint is at multiplier q + offset of the joint it follows; a trajectory that names
    it is followed without its values (`trajectory_arrays`), which should agree.

    Parameters
    ----------
    msg : cdr.JointTrajectory
        A trajectory `trajectory_arrays` took.
    mimic : sequence of tuple
        (joint, the joint it follows, multiplier, offset) of each mimic joint.

    Returns
    -------
    list of tuple
        (joint, the joint it follows, the largest deviation over the points) of each mimic
        joint the trajectory names, in `mimic`'s order (rad, or m).

    """
    names, q = list(msg.joint_names), msg.positions
    return [(joint, followed, float(np.max(np.abs(
        q[:, names.index(joint)] - (k * q[:, names.index(followed)] + offset)))))
        for joint, followed, k, offset in mimic if joint in names and followed in names]


def all_finite(a):
    """
    Tell whether every value of an array is a finite number (faster than numpy on a joint vector).

    Parameters
    ----------
    a : ndarray
        The values.

    Returns
    -------
    bool
        True if all are finite.

    """
    return all(map(math.isfinite, a.tolist()))


class JointOrder:
    """
    Put a JointState's values in the order of `joints`.

    Whatever order the message lists them in and whichever other joints it lists too. The index
    is kept for the names last seen: the loop's messages list the same names every time. Called
    as ``order(names, position, velocity) -> (q, dq)``, it raises ValueError naming what is
    wrong (the state is skipped).

    Parameters
    ----------
    joints : sequence of str
        The controller's joints, in the order of q.

    """

    def __init__(self, joints):
        self.joints, self.names, self.index = list(joints), None, None

    def __call__(self, names, position, velocity):
        """Give q (rad) and q' (rad/s) of a state; ValueError names what is wrong."""
        if names != self.names:
            if not set(self.joints) <= set(names) or len(set(names)) != len(names):
                raise ValueError(f'names {list(names)} do not list each of {self.joints} once')
            index = [names.index(j) for j in self.joints]
            self.names = list(names)            # None: the message lists exactly `joints`
            self.index = None if index == list(range(len(names))) else index
        if len(position) != len(names) or len(velocity) != len(names):
            raise ValueError(f'{len(names)} names, {len(position)} positions, '
                             f'{len(velocity)} velocities')
        q, dq = self.take(position), self.take(velocity)
        if not (all_finite(q) and all_finite(dq)):
            raise ValueError(f'non-finite position or velocity {q.tolist()}, {dq.tolist()}')
        return q, dq

    def take(self, values):
        """
        Give values of the names last read in the order of `joints`.

        Parameters
        ----------
        values : sequence of float
            One value per name of the message.

        Returns
        -------
        ndarray, shape (n,)
            The values of `joints`.

        """
        values = np.array(values, float)
        return values if self.index is None else values[self.index]

"""
A JointState's and a JointTrajectory's values in the controller's joint order, checked.

`tracking.Tracker` takes them so; the names are also `tracking`'s.
"""

import math

import numpy as np

from . import cdr


def trajectory_arrays(msg, joints):
    """
    Give the fields of a `cdr.JointTrajectory` in the order of `joints`.

    Parameters
    ----------
    msg : cdr.JointTrajectory
        The trajectory as read.
    joints : sequence of str
        The controller's joints, in the order of q.

    Returns
    -------
    times : ndarray, shape (m,)
        time_from_start of each point (s).
    positions, velocities, accelerations, effort : ndarray, shape (m, n) or None
        The fields (rad, rad/s, rad/s^2, N m); a field not given: None.

    Raises
    ------
    ValueError
        Unless the names are `joints` (in any order) and every point has positions and one
        value per joint in each field it gives.

    """
    names = list(msg.joint_names)
    if sorted(names) != sorted(joints):
        raise ValueError(f'trajectory joints {names} do not name each of {list(joints)} once')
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


def finite(a):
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
        if not (finite(q) and finite(dq)):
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

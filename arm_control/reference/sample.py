"""
A reference at one instant, `Sample`, and the checks every reference applies to what it is given.

`signals` (Step, Sine) and `trajectory` (Trajectory) build on these; `signals` is where all
of them are imported from.
"""

from typing import NamedTuple

import numpy as np

# The most points a trajectory may have: a JointTrajectory beyond it is refused by the controller
# and a reference of more is refused as a parameter. 20,000 points are 200 s of a sine at the
# reference node's 0.01 s; they bound what one message may make a node allocate.
MAX_POINTS = 20_000


class Sample(NamedTuple):
    """
    Reference at one instant, with a feed-forward effort added to the law's torque.

    Parameters
    ----------
    q : ndarray, shape (n,) or (B, n)
        q_d (rad).
    dq : ndarray, shape (n,) or (B, n)
        q_d' (rad/s).
    ddq : ndarray, shape (n,) or (B, n)
        q_d'' (rad/s^2).
    effort : ndarray, shape (n,) or (B, n), optional
        A trajectory's `effort` (N m); None: none.

    """

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    effort: np.ndarray = None


def finite_float(name, value):
    """
    Check a scalar is finite.

    Parameters
    ----------
    name : str
        The parameter's name, for the error message.
    value : float
        The scalar (s, rad, ...).

    Returns
    -------
    float
        value as a float.

    Raises
    ------
    ValueError
        If it is not finite, naming it.

    """
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f'{name} must be finite, got {value}')
    return value


def vector(name, value, n=None):
    """
    Check a scalar or a sequence is a finite 1-D float array.

    Parameters
    ----------
    name : str
        The parameter's name, for the error message.
    value : float or array_like
        The values (one per joint).
    n : int, optional
        The length it must have.

    Returns
    -------
    ndarray, shape (n,)
        value as floats.

    Raises
    ------
    ValueError
        A wrong shape or a non-finite value, naming it.

    """
    x = np.atleast_1d(np.asarray(value, dtype=float))
    if x.ndim != 1 or x.size == 0 or (n is not None and x.size != n):
        expected = f'shape ({n},)' if n is not None else 'a scalar or a non-empty 1-D sequence'
        raise ValueError(f'{name} has shape {x.shape}, expected {expected}')
    if not np.all(np.isfinite(x)):
        raise ValueError(f'{name} contains non-finite values: {x}')
    return x


def rows(name, value):
    """
    Check a value is a finite float array of shape (), (n,) or (B, n).

    Parameters
    ----------
    name : str
        The parameter's name, for the error message.
    value : float or array_like
        The values: shared, per joint, or per scenario and joint.

    Returns
    -------
    ndarray, shape (), (n,) or (B, n)
        value as floats.

    Raises
    ------
    ValueError
        A wrong shape or a non-finite value, naming it.

    """
    x = np.asarray(value, dtype=float)
    if x.ndim > 2 or x.size == 0:
        raise ValueError(f'{name} has shape {x.shape}, expected a scalar, (n,) or (B, n)')
    if not np.all(np.isfinite(x)):
        raise ValueError(f'{name} contains non-finite values: {x}')
    return x

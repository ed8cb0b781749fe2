"""The limit of the commands: a command clipped to it, and what counts as a torque at it."""

import numpy as np


def clip(x, low, high):
    """
    Clip x to [low, high], element by element.

    np.clip without its wrapper's overhead: the simulation and the controller clip at every step.

    Parameters
    ----------
    x : float or ndarray
        The values to clip (a command: N m, or V with voltage commands).
    low : float or ndarray
        The lower bound, broadcast against x (same unit).
    high : float or ndarray
        The upper bound, broadcast against x (same unit).

    Returns
    -------
    ndarray
        x within [low, high], of the broadcast shape of the three.

    Examples
    --------
    >>> clip(np.array([-3.0, 0.5, 7.0]), -2.0, 2.0)
    array([-2. ,  0.5,  2. ])

    """
    return np.minimum(np.maximum(x, low), high)


def share(tau, tau_max):
    """
    Give the share of the rows with each torque at its limit.

    A torque counts as at its limit when |tau| >= tau_max within rounding (1e-9 of tau_max).

    Parameters
    ----------
    tau : ndarray, shape (T, ...)
        Torques, time on the first axis (N m).
    tau_max : float or ndarray
        The torque limit, broadcast against a row of tau (N m).

    Returns
    -------
    ndarray, shape tau.shape[1:]
        For each torque, the fraction of the T rows at which it is at its limit, in [0, 1].

    Examples
    --------
    Joint 1 at its 2 N m limit in two of four steps, joint 2 never:

    >>> tau = np.array([[2.0, 0.1], [-2.0, 0.3], [1.0, -0.2], [0.0, 0.0]])
    >>> share(tau, 2.0)
    array([0.5, 0. ])

    """
    return np.mean(np.abs(tau) >= tau_max * (1 - 1e-9), axis=0)

"""The limit of the commands: a command clipped to it, and what counts as a torque at it."""

import numpy as np


def clip(x, low, high):
    """x within [low, high], element by element: np.clip without its wrapper's overhead (the
    simulation and the controller clip at every step)."""
    return np.minimum(np.maximum(x, low), high)


def share(tau, tau_max):
    """The share of the rows (time on the first axis) with each torque at its limit, within
    rounding (1e-9 of it)."""
    return np.mean(np.abs(tau) >= tau_max * (1 - 1e-9), axis=0)

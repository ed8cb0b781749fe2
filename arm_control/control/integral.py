"""
The integral of the laws with an integrator (PID, eq. 39; CTC, eq. 47), with its anti-windup.

The integral is a plain sum of e dt (rectangle rule, dt from successive t); under saturation
'conditional_integration' freezes a joint whose integrating would drive its torque further out.
"""

import numpy as np

ANTIWINDUP = ('conditional_integration', 'none')


def _limit(tau_max, batch_shape, n):
    """
    Shape tau_max as a bound on torques of shape (n,) or (B, n).

    A 0-d array (numpy compares an array with it faster than with a float, which it converts
    at every call), (n,) (one per joint of a single law), (B, 1) (one per scenario of a batched
    law) or (B, n); ValueError otherwise.
    """
    tau_max = np.array(tau_max, float)
    if tau_max.ndim == 0:
        return tau_max
    if tau_max.ndim == 1 and batch_shape:
        tau_max = tau_max[:, np.newaxis]
    torques = batch_shape + (n,)
    if tau_max.ndim > len(torques) or any(a not in (1, b) for a, b in zip(
            tau_max.shape[::-1], torques[::-1])):
        raise ValueError(f'tau_max of shape {tau_max.shape} does not bound torques of shape '
                         f'{torques} (batch sizes differ, or not one limit per joint)')
    return tau_max


class Integral:
    """
    epsilon = integral of e dt (rectangle rule, dt from successive t) with anti-windup.

    With 'conditional_integration' a joint's integral is frozen for a step in which integrating
    would drive its saturated torque further into saturation (the torque with the step against
    the torque without it); 'none' always integrates.
    `frozen` counts the updates that froze a joint (since the integral was made: `reset` keeps
    it), for the controller's diagnostics.

    An integral of shape (n,) grows to the shape of a batch of errors.

    Parameters
    ----------
    n : int or tuple of int
        The joint count, or the shape (B, n) of a batch.
    tau_max : float or array_like
        The command limit (N m, or V): a scalar, one limit per joint (n,), or for a batch per
        scenario (B,) or per scenario and joint (B, n).
    antiwindup : {'conditional_integration', 'none'}, optional
        The anti-windup.

    """

    def __init__(self, n, tau_max, antiwindup='conditional_integration'):
        if antiwindup not in ANTIWINDUP:
            raise ValueError(f'antiwindup must be one of {ANTIWINDUP}, got {antiwindup!r}')
        self.n, self.tau_max, self.antiwindup = n, tau_max, antiwindup
        shape = np.atleast_1d(np.zeros(n)).shape
        self._limit = _limit(tau_max, shape[:-1], shape[-1])
        self.frozen = 0
        self.reset()

    def reset(self):
        """Zero the integral; the next update integrates nothing."""
        self.value, self._t = np.zeros(self.n), None

    def hold(self, t, value):
        """
        Set the integral at time t: an update at t then integrates nothing.

        Parameters
        ----------
        t : float
            Time (s).
        value : ndarray, shape (n,) or (B, n)
            The integral of e (rad s).

        """
        self.value, self._t = value, t

    def update(self, t, e, torque):
        """
        Integrate e up to t, freezing a joint that would wind up.

        Parameters
        ----------
        t : float
            Time (s).
        e : ndarray, shape (n,) or (B, n)
            The position error q_d - q (rad).
        torque : callable
            torque(epsilon): the law's command (N m, or V) for an integral value (rad s).

        Returns
        -------
        ndarray, shape (n,) or (B, n)
            The command for the integral kept.

        """
        dt = 0.0 if self._t is None else t - self._t
        if dt < 0:
            raise ValueError(f'time went back from {self._t} to {t}: reset the controller')
        self._t = t
        step = e * dt
        candidate = self.value + step
        tau = torque(candidate)
        if self.antiwindup == 'conditional_integration':
            saturated = np.abs(tau) > self._limit
            # winding: the step moves a saturated torque further out. It is judged on the torque
            # itself, since through CTC's D(q) one joint's integral moves the others' torques
            # too, with either sign (for PID this is the sign of e dt)
            winding = saturated & (np.sign(tau) == np.sign(tau - torque(self.value))) \
                if np.count_nonzero(saturated) else None    # most steps: nothing to freeze
            if winding is not None and np.count_nonzero(winding):
                self.frozen += 1
                candidate = np.where(winding, self.value, candidate)
                tau = torque(candidate)
        self.value = candidate
        return tau

"""
The controllers of the source's sections 5-7, each a plain object with no ROS in it.

Every law has `reset()` and `update(t, q, dq, reference) -> tau`, where `reference` is a
`reference.Sample` (q_d, q_d', q_d'', and a feed-forward effort that is added to the law's
torque when the reference has one, as joint_trajectory_controller adds a trajectory's effort)
and tau is the torque before saturation. dt is taken from successive values of t; the first
update after `reset()` integrates nothing. The laws with an integrator (PID, CTC) also have
`match(t, q, dq, reference, tau)`, the bumpless transfer: the integral is set so that the
update at that state gives tau.

The laws hold for n joints (gains of shape (n,), CTC's K of shape (n, 2n)) and take any model of
the model interface (docs/DESIGN.md): the closed form of the source's arm or a URDF's.
`tau_max`, the command limit the anti-windup knows, is a scalar or one limit per joint, shape
(n,).

A law may be a batch of B laws: gains of shape (B, n) (CTC's K of shape (B, n, 2n)) or a batched
model; tau_max is then a scalar, one limit per scenario, shape (B,), per joint for every
scenario, (1, n) (a 1-D tau_max of a batched law is per scenario), or per scenario and joint,
(B, n). It takes states and references of shape (B, n) and returns torques of shape (B, n), each
row the law of its own scenario. Gains of shape (n,) are shared by every state of a batch.
`batch_shape` is () for a single law and (B,) for a batch.
"""

import numpy as np

from . import batch

ANTIWINDUP = ('conditional_integration', 'none')


def _batch_shape(**shapes):
    """The common batch shape of named batch shapes (each () or (B,)); ValueError names them."""
    return batch.common_shape('batch sizes differ (each must be () or one (B,))', 1, **shapes)


def _limit(tau_max, batch_shape, n):
    """
    tau_max as a bound on torques of shape (n,) or (B, n): a float, (n,) (one per joint of a
    single law), (B, 1) (one per scenario of a batched law) or (B, n); ValueError otherwise.
    """
    tau_max = np.asarray(tau_max, float)
    if tau_max.ndim == 0:
        return float(tau_max)
    if tau_max.ndim == 1 and batch_shape:
        tau_max = tau_max[:, np.newaxis]
    torques = batch_shape + (n,)
    if tau_max.ndim > len(torques) or any(a not in (1, b) for a, b in zip(
            tau_max.shape[::-1], torques[::-1])):
        raise ValueError(f'tau_max of shape {tau_max.shape} does not bound torques of shape '
                         f'{torques} (batch sizes differ, or not one limit per joint)')
    return tau_max


class PD:
    """Independent-joint PD, eq. 35: tau = Kd e' + Kp e, e = q_d - q."""

    def __init__(self, Kp, Kd):
        self.Kp, self.Kd = np.asarray(Kp, float), np.asarray(Kd, float)
        self.batch_shape = _batch_shape(Kp=self.Kp.shape[:-1], Kd=self.Kd.shape[:-1])

    def reset(self):
        """PD has no state."""

    def update(self, t, q, dq, reference):
        tau = self.Kd * (reference.dq - dq) + self.Kp * (reference.q - q)
        return tau if reference.effort is None else tau + reference.effort


class PDG(PD):
    """
    PD plus gravity compensation, eq. 40: tau = Kd e' + Kp e + G(q).

    `gain` is the joint torque per unit of command: with voltage commands (`motor`) the
    gravity term is G(q) / gain, the voltage that holds G at rest (the G' of eq. 40).
    """

    def __init__(self, Kp, Kd, model, gain=1.0):
        super().__init__(Kp, Kd)
        self.model, self.gain, self._unit_gain = model, gain, bool(np.all(np.asarray(gain) == 1))
        self.batch_shape = _batch_shape(gains=self.batch_shape,
                                        model=getattr(model, 'batch_shape', ()))

    def update(self, t, q, dq, reference):
        G = self.model.G(q)
        return super().update(t, q, dq, reference) + (G if self._unit_gain else G / self.gain)


class Integral:
    """
    epsilon = integral of e dt (rectangle rule, dt from successive t) with anti-windup.

    With 'conditional_integration' a joint's integral is frozen for a step in which integrating
    would drive its saturated torque further into saturation (the torque with the step against
    the torque without it); 'none' always integrates.
    `frozen` counts the updates that froze a joint (since the integral was made: `reset` keeps
    it), for the controller's diagnostics.

    `n` is the joint count, or the shape (B, n) of a batch; `tau_max` a scalar, one limit per
    joint (n,), or for a batch per scenario (B,) or per scenario and joint (B, n). An integral
    of shape (n,) grows to the shape of a batch of errors.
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
        self.value, self._t = np.zeros(self.n), None

    def hold(self, t, value):
        """Set the integral to `value` at time t: an update at t then integrates nothing."""
        self.value, self._t = value, t

    def update(self, t, e, torque):
        """
        Integrate e up to t, where torque(epsilon) is the law's command for an integral value.

        Returns the command for the integral kept.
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


class PID(PD):
    """PID, eq. 39: tau = Kd e' + Kp e + Ki integral(e), with anti-windup under saturation."""

    def __init__(self, Kp, Kd, Ki, tau_max, antiwindup='conditional_integration'):
        super().__init__(Kp, Kd)
        self.Ki = np.asarray(Ki, float)
        self.batch_shape = _batch_shape(gains=self.batch_shape, Ki=self.Ki.shape[:-1])
        self.integral = Integral(self.batch_shape + self.Ki.shape[-1:], tau_max, antiwindup)

    def reset(self):
        self.integral.reset()

    def update(self, t, q, dq, reference):
        tau_pd = super().update(t, q, dq, reference)
        return self.integral.update(t, reference.q - q, lambda eps: tau_pd + self.Ki * eps)

    def match(self, t, q, dq, reference, tau):
        """Bumpless transfer: epsilon = (tau - tau_PD) / Ki, so that eq. 39 gives tau at this
        state; a joint with Ki = 0 keeps a zero integral."""
        gap = tau - super().update(t, q, dq, reference)
        self.integral.hold(t, np.divide(gap, self.Ki, out=np.zeros_like(gap),
                                        where=self.Ki != 0))


class CTC:
    """
    Computed-torque control, eqs. 42 and 47.

    Inner loop tau = D(q) (q_d'' - u) + V(q, q') (the controller model's inverse dynamics at
    q'' = q_d'' - u) linearizes the arm to e'' = u (eq. 44); the outer
    loop is u = -K x - Ki epsilon with x = (e, e'), epsilon = integral of e. The source writes
    +Ki epsilon in eq. 47; with epsilon' = e and a positive Ki that sign gives the characteristic
    polynomial s^3 + Kd s^2 + Kp s - Ki, unstable, so the integral enters with the sign of the
    state feedback and the source's Ki = 0.6 is stable (`design.ctc_poles` checks it).

    `model` is the controller's model of the arm, which may differ from the plant's. K has
    shape (n, 2n), or (B, n, 2n) for a batch. With voltage commands `model` is the arm with its
    motors (`Motor.arm`) and `gain` their joint torque per volt: the command is tau / gain.
    """

    def __init__(self, model, K, Ki, tau_max, antiwindup='conditional_integration', gain=1.0):
        self.model, self.K, self.Ki = model, np.asarray(K, float), np.asarray(Ki, float)
        self.gain, self._unit_gain = gain, bool(np.all(np.asarray(gain) == 1.0))
        self.batch_shape = _batch_shape(model=getattr(model, 'batch_shape', ()),
                                        K=self.K.shape[:-2], Ki=self.Ki.shape[:-1])
        self.integral = Integral(self.batch_shape + self.K.shape[-2:-1], tau_max, antiwindup)

    def reset(self):
        self.integral.reset()

    def update(self, t, q, dq, reference):
        e = reference.q - q
        x = np.concatenate([e, reference.dq - dq], -1)
        Kx = (self.K @ x[..., np.newaxis])[..., 0]    # K x for each scenario of a batch

        def torque(eps):
            tau = self.model.inverse_dynamics(q, dq, reference.ddq + Kx + self.Ki * eps)
            if not self._unit_gain:     # x / 1.0 is x: skipped when it is (PDG too)
                tau = tau / self.gain
            return tau if reference.effort is None else tau + reference.effort
        return self.integral.update(t, e, torque)

    def match(self, t, q, dq, reference, tau):
        """
        Bumpless transfer: the outer loop's u for which eq. 42 gives tau at this state,
        q_d'' + K x + Ki epsilon = D(q)^-1 (gain (tau - effort) - V(q, q')), solved for
        epsilon; a joint with Ki = 0 keeps a zero integral.
        """
        tau = tau if reference.effort is None else tau - reference.effort
        V = self.model.inverse_dynamics(q, dq, np.zeros_like(q))
        u = np.linalg.solve(self.model.D(q), self.gain * tau - V)
        x = np.concatenate([reference.q - q, reference.dq - dq])
        gap = u - reference.ddq - self.K @ x
        self.integral.hold(t, np.divide(gap, self.Ki, out=np.zeros_like(gap),
                                        where=self.Ki != 0))

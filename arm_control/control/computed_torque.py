"""
Computed-torque control of the source's section 7, a plain object with no ROS in it.

It is a law of `independent_joint` (its module docstring: `reset()`, `update`, `match`, the batch
shapes); its integral, with its anti-windup, is `integral.Integral`.
"""

import numpy as np

from .independent_joint import batch_shape
from .integral import Integral


class CTC:
    """
    Computed-torque control, eqs. 42 and 47.

    Inner loop tau = D(q) (q_d'' - u) + V(q, q') (the controller model's inverse dynamics at
    q'' = q_d'' - u) linearizes the arm to e'' = u (eq. 44); the outer
    loop is u = -K x - Ki epsilon with x = (e, e'), epsilon = integral of e. The source writes
    +Ki epsilon in eq. 47; with epsilon' = e and a positive Ki that sign gives the characteristic
    polynomial s^3 + Kd s^2 + Kp s - Ki, unstable, so the integral enters with the sign of the
    state feedback and the source's Ki = 0.6 is stable (`ctc_design.ctc_poles` checks it).

    Parameters
    ----------
    model : model.ArmModel or urdf.UrdfModel
        The controller's model of the arm, which may differ from the plant's. With voltage
        commands the arm with its motors (`Motor.arm`).
    K : array_like, shape (n, 2n) or (B, n, 2n)
        The outer loop's state feedback (1/s^2 on e, 1/s on e'), `ctc_design.ctc_state_feedback`.
    Ki : array_like, shape (n,) or (B, n)
        The outer loop's integral gains (1/s^3).
    tau_max : float or array_like
        The command limit the anti-windup knows (N m, or V), see `integral.Integral`.
    antiwindup : {'conditional_integration', 'none'}, optional
        The anti-windup.
    gain : float or array_like, optional
        The motors' joint torque per volt (N m/V): the command is tau / gain.

    """

    def __init__(self, model, K, Ki, tau_max, antiwindup='conditional_integration', gain=1.0):
        self.model, self.K, self.Ki = model, np.asarray(K, float), np.asarray(Ki, float)
        self.gain, self._unit_gain = gain, bool(np.all(np.asarray(gain) == 1.0))
        self.batch_shape = batch_shape(model=getattr(model, 'batch_shape', ()),
                                       K=self.K.shape[:-2], Ki=self.Ki.shape[:-1])
        self.integral = Integral(self.batch_shape + self.K.shape[-2:-1], tau_max, antiwindup)

    def reset(self):
        """Zero the integral."""
        self.integral.reset()

    def update(self, t, q, dq, reference):
        """
        Compute eq. 42's torque with eq. 47's outer loop.

        Parameters
        ----------
        t : float
            Time (s); dt is taken from successive values.
        q : ndarray, shape (n,) or (B, n)
            Joint angles (rad).
        dq : ndarray, shape (n,) or (B, n)
            Joint velocities (rad/s).
        reference : reference.Sample
            The reference at t: q_d (rad), q_d' (rad/s), q_d'' (rad/s^2) and a feed-forward
            effort (N m) or None.

        Returns
        -------
        ndarray, shape (n,) or (B, n)
            The torque before saturation (N m; V with voltage commands).

        """
        e = reference.q - q
        x = np.concatenate([e, reference.dq - dq], -1)
        Kx = (self.K @ x[..., np.newaxis])[..., 0]    # K x for each scenario of a batch
        ddq_Kx = reference.ddq + Kx                     # once, for the integral's one or two

        def torque(eps):
            tau = self.model.inverse_dynamics(q, dq, ddq_Kx + self.Ki * eps)
            if not self._unit_gain:     # x / 1.0 is x: skipped when it is (PDG too)
                tau = tau / self.gain
            return tau if reference.effort is None else tau + reference.effort
        return self.integral.update(t, e, torque)

    def match(self, t, q, dq, reference, tau):
        """
        Bumpless transfer: set the integral so that eq. 42 gives tau at this state.

        The outer loop's u is q_d'' + K x + Ki epsilon = D(q)^-1 (gain (tau - effort) -
        V(q, q')), solved for epsilon; a joint with Ki = 0 keeps a zero integral.

        Parameters
        ----------
        t : float
            Time (s); dt is taken from successive values.
        q : ndarray, shape (n,) or (B, n)
            Joint angles (rad).
        dq : ndarray, shape (n,) or (B, n)
            Joint velocities (rad/s).
        reference : reference.Sample
            The reference at t: q_d (rad), q_d' (rad/s), q_d'' (rad/s^2) and a feed-forward
            effort (N m) or None.
        tau : ndarray, shape (n,) or (B, n)
            The command to continue from (N m, or V).

        """
        tau = tau if reference.effort is None else tau - reference.effort
        V = self.model.inverse_dynamics(q, dq, np.zeros_like(q))
        u = np.linalg.solve(self.model.D(q), self.gain * tau - V)
        x = np.concatenate([reference.q - q, reference.dq - dq])
        gap = u - reference.ddq - self.K @ x
        self.integral.hold(t, np.divide(gap, self.Ki, out=np.zeros_like(gap),
                                        where=self.Ki != 0))

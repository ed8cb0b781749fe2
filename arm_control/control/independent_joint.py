"""
The controllers of the source's sections 5 and 6, each a plain object with no ROS in it.

Every law has `reset()` and `update(t, q, dq, reference) -> tau`, where `signals` is a
`signals.Sample` (q_d, q_d', q_d'', and a feed-forward effort that is added to the law's
torque when the reference has one, as joint_trajectory_controller adds a trajectory's effort)
and tau is the torque before saturation. dt is taken from successive values of t; the first
update after `reset()` integrates nothing. The laws with an integrator (PID, CTC) also have
`match(t, q, dq, reference, tau)`, the bumpless transfer: the integral is set so that the
update at that state gives tau; the integral, with its anti-windup, is `integral.Integral`.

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

Section 7's computed-torque control, CTC, is `computed_torque.CTC`, a law of the same kind.
"""

import numpy as np

from ..model import arrays
from .integral import ANTIWINDUP, Integral

# ANTIWINDUP is the integral's; the parameters name the choices as control_laws'
__all__ = ['ANTIWINDUP', 'PD', 'PDG', 'PID', 'Integral']


def batch_shape(**shapes):
    """
    Give the batch shape common to a law's named parts (each () or (B,)).

    Parameters
    ----------
    **shapes : tuple
        Each part's batch shape: its gains', its model's.

    Returns
    -------
    tuple
        () or (B,).

    Raises
    ------
    ValueError
        The parts' batches differ; the message names them.

    """
    return arrays.common_shape('batch sizes differ (each must be () or one (B,))', 1, **shapes)


class PD:
    """
    Independent-joint PD, eq. 35: tau = Kd e' + Kp e, e = q_d - q.

    Parameters
    ----------
    Kp : array_like, shape (n,) or (B, n)
        Proportional gains (N m/rad).
    Kd : array_like, shape (n,) or (B, n)
        Derivative gains (N m s/rad).

    Examples
    --------
    A 0.1 rad error on joint 1 and a 0.2 rad/s velocity error on joint 2:

    >>> from arm_control.reference.sample import Sample
    >>> law = PD(Kp=[10.0, 10.0], Kd=[1.0, 1.0])
    >>> ref = Sample(q=np.array([0.1, 0.0]), dq=np.array([0.0, 0.2]), ddq=np.zeros(2))
    >>> law.update(0.0, np.zeros(2), np.zeros(2), ref)
    array([1. , 0.2])

    """

    def __init__(self, Kp, Kd):
        self.Kp, self.Kd = np.asarray(Kp, float), np.asarray(Kd, float)
        self.batch_shape = batch_shape(Kp=self.Kp.shape[:-1], Kd=self.Kd.shape[:-1])

    def reset(self):
        """Do nothing: PD has no state."""

    def update(self, t, q, dq, reference):
        """
        Compute eq. 35's torque, plus the reference's effort.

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
        tau = self.Kd * (reference.dq - dq) + self.Kp * (reference.q - q)
        return tau if reference.effort is None else tau + reference.effort


class PDG(PD):
    """
    PD plus gravity compensation, eq. 40: tau = Kd e' + Kp e + G(q).

    Parameters
    ----------
    Kp : array_like, shape (n,) or (B, n)
        Proportional gains (N m/rad).
    Kd : array_like, shape (n,) or (B, n)
        Derivative gains (N m s/rad).
    model : model.ArmModel or urdf.UrdfModel
        The controller's model of the arm, whose G(q) is compensated.
    gain : float or array_like, optional
        The joint torque per unit of command (N m/V): with voltage commands (`motor`) the
        gravity term is G(q) / gain, the voltage that holds G at rest (the G' of eq. 40).

    Examples
    --------
    At the reference, with no error, the torque is the model's gravity torque:

    >>> from arm_control.model.closed_form import ArmModel
    >>> from arm_control.reference.sample import Sample
    >>> arm = ArmModel()
    >>> law = PDG(Kp=[10.0, 10.0], Kd=[1.0, 1.0], model=arm)
    >>> q = np.array([0.3, -0.2])
    >>> tau = law.update(0.0, q, np.zeros(2), Sample(q, np.zeros(2), np.zeros(2)))
    >>> bool(np.allclose(tau, arm.G(q)))
    True

    """

    def __init__(self, Kp, Kd, model, gain=1.0):
        super().__init__(Kp, Kd)
        self.model, self.gain, self._unit_gain = model, gain, bool(np.all(np.asarray(gain) == 1))
        self.batch_shape = batch_shape(gains=self.batch_shape,
                                       model=getattr(model, 'batch_shape', ()))

    def update(self, t, q, dq, reference):
        """
        Compute eq. 40's torque, plus the reference's effort.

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
        G = self.model.G(q)
        return super().update(t, q, dq, reference) + (G if self._unit_gain else G / self.gain)


class PID(PD):
    """
    PID, eq. 39: tau = Kd e' + Kp e + Ki integral(e), with anti-windup under saturation.

    Parameters
    ----------
    Kp : array_like, shape (n,) or (B, n)
        Proportional gains (N m/rad).
    Kd : array_like, shape (n,) or (B, n)
        Derivative gains (N m s/rad).
    Ki : array_like, shape (n,) or (B, n)
        Integral gains (N m/(rad s)).
    tau_max : float or array_like
        The command limit the anti-windup knows (N m), see `Integral`.
    antiwindup : {'conditional_integration', 'none'}, optional
        The anti-windup.

    """

    def __init__(self, Kp, Kd, Ki, tau_max, antiwindup='conditional_integration'):
        super().__init__(Kp, Kd)
        self.Ki = np.asarray(Ki, float)
        self.batch_shape = batch_shape(gains=self.batch_shape, Ki=self.Ki.shape[:-1])
        self.integral = Integral(self.batch_shape + self.Ki.shape[-1:], tau_max, antiwindup)

    def reset(self):
        """Zero the integral."""
        self.integral.reset()

    def update(self, t, q, dq, reference):
        """
        Compute eq. 39's torque, integrating e since the last update.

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
        tau_pd = super().update(t, q, dq, reference)
        return self.integral.update(t, reference.q - q, lambda eps: tau_pd + self.Ki * eps)

    def match(self, t, q, dq, reference, tau):
        """
        Bumpless transfer: set epsilon = (tau - tau_PD) / Ki, so that eq. 39 gives tau here.

        A joint with Ki = 0 keeps a zero integral.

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
        gap = tau - super().update(t, q, dq, reference)
        self.integral.hold(t, np.divide(gap, self.Ki, out=np.zeros_like(gap),
                                        where=self.Ki != 0))

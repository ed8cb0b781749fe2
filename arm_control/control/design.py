"""Gain design of the source's sections 5 and 6 and the stability checks every design passes."""

import numpy as np


class UnstableDesign(ValueError):
    """A design whose closed loop has poles with non-negative real part."""


def pd_gains(zeta, wn, Jp, B=0.0, K=1.0):
    """
    Independent-joint PD gains from damping ratio and natural frequency, eq. 38.

        Kp_i = Jp_i wn_i^2 / K,    Kd_i = (2 zeta_i wn_i Jp_i - B) / K

    Parameters
    ----------
    zeta : float or array_like, shape (n,)
        Damping ratio per joint (scalars broadcast), > 0.
    wn : float or array_like, shape (n,)
        Natural frequency per joint (rad/s), > 0.
    Jp : float or array_like, shape (n,)
        The inertia each joint's motor sees (kg m^2), > 0 (`joint_inertias`).
    B : float or array_like, shape (n,), optional
        The joint model's damping of eq. 34 (N m s/rad).
    K : float or array_like, shape (n,), optional
        The joint model's input gain of eq. 34 (N m per unit of command), > 0.

    Returns
    -------
    Kp : ndarray, shape (n,)
        Proportional gains (N m/rad, per unit of command).
    Kd : ndarray, shape (n,)
        Derivative gains (N m s/rad, per unit of command).

    Examples
    --------
    The source's design, zeta = 1 and wn = 12 rad/s on its joint inertias:

    >>> Kp, Kd = pd_gains(zeta=1.0, wn=12.0, Jp=[0.0263, 0.0236])
    >>> Kp.round(4), Kd.round(4)
    (array([3.7872, 3.3984]), array([0.6312, 0.5664]))

    Those gains put both poles of each joint at -wn (critical damping):

    >>> [p.real.round(6) for p in independent_joint_poles(Kp, Kd, Jp=[0.0263, 0.0236])]
    [array([-12., -12.]), array([-12., -12.])]

    """
    zeta, wn, Jp, K = np.broadcast_arrays(*(np.asarray(v, float) for v in (zeta, wn, Jp, K)))
    if np.any(~(wn > 0)) or np.any(~(zeta > 0)) or np.any(~(Jp > 0)) or np.any(~(K > 0)):
        raise ValueError(f'eq. 38 needs zeta, wn, Jp, K > 0; got zeta={zeta.tolist()}, '
                         f'wn={wn.tolist()}, Jp={Jp.tolist()}, K={K.tolist()}')
    return Jp * wn**2 / K, (2 * zeta * wn * Jp - B) / K


def joint_inertias(model, q):
    """
    Give Jp of eq. 38 for each joint of `closed_form` at the position q: the diagonal of D(q).

    Eq. 34 sees each joint alone, an inertia Jp under its own torque, the other joints' motion a
    disturbance. d_ii(q) is that inertia: what joint i moves when the others stand still (for
    the source's arm d22 is its Jp2, 0.0236 kg m^2). It changes with the pose, the reach of
    the links beyond the joint, so eq. 38 takes it where the motion starts, the initial
    position; a user who knows better (a range of poses, a load) gives Jp instead.

    Parameters
    ----------
    model : model.ArmModel or urdf.UrdfModel
        The arm (a single one).
    q : array_like, shape (n,)
        The position (rad).

    Returns
    -------
    ndarray, shape (n,)
        d_ii(q) (kg m^2).

    """
    return np.diagonal(model.D(np.asarray(q, float))).copy()


def independent_joint_poles(Kp, Kd, Jp, B=0.0, K=1.0, Ki=None):
    """
    Closed-loop poles of each joint's linear model (eqs. 34, 36) under PD or PID (eq. 39).

    PD: Jp s^2 + (B + K Kd) s + K Kp;  PID: Jp s^3 + (B + K Kd) s^2 + K Kp s + K Ki.

    Parameters
    ----------
    Kp, Kd : array_like, shape (n,)
        Proportional (N m/rad) and derivative (N m s/rad) gains.
    Jp : float or array_like, shape (n,)
        The inertia each joint's motor sees (kg m^2).
    B : float or array_like, shape (n,), optional
        The joint model's damping (N m s/rad).
    K : float or array_like, shape (n,), optional
        The joint model's input gain.
    Ki : array_like, shape (n,), optional
        Integral gains (N m/(rad s)); None or 0: PD.

    Returns
    -------
    list of ndarray
        The poles of each joint (1/s), two for PD, three for PID.

    """
    Kp, Kd, Jp, B, K = np.broadcast_arrays(*(np.asarray(v, float) for v in (Kp, Kd, Jp, B, K)))
    Ki = np.zeros_like(Kp) if Ki is None else np.broadcast_to(np.asarray(Ki, float), Kp.shape)
    return [np.roots([Jp[i], B[i] + K[i] * Kd[i], K[i] * Kp[i], K[i] * Ki[i]] if Ki[i] else
                     [Jp[i], B[i] + K[i] * Kd[i], K[i] * Kp[i]]) for i in range(len(Kp))]


def check_stable(poles, what):
    """
    Raise UnstableDesign naming the poles of `what` whose real part is not negative.

    Parameters
    ----------
    poles : array_like
        The poles (1/s).
    what : str
        What they are the poles of, for the message.

    Returns
    -------
    ndarray
        The poles, when all are in the left half-plane.

    Raises
    ------
    UnstableDesign
        Otherwise.

    """
    poles = np.asarray(poles)
    bad = poles[~(np.real(poles) < 0)]
    if bad.size:
        listed = ', '.join(f'{p:.4g}' for p in np.real_if_close(bad))
        raise UnstableDesign(f'{what} is not stable: pole(s) {listed} not in the left half-plane')
    return poles

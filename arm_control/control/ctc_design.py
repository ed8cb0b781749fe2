"""Gain design of the source's section 7: computed torque's outer loop and its poles."""

import functools

import numpy as np

from .design import check_stable
from .placement import Placer

_PLACE = Placer()   # control.place, in a process of its own


def double_integrator(n=2):
    """
    Give A, B of the linearized error dynamics e'' = u with x = (e, e'), eq. 46.

    Parameters
    ----------
    n : int, optional
        The joint count.

    Returns
    -------
    A : ndarray, shape (2n, 2n)
        The state matrix.
    B : ndarray, shape (2n, n)
        The input matrix.

    """
    Z, I = np.zeros((n, n)), np.eye(n)     # noqa: E741 (I: the identity matrix)
    return np.block([[Z, I], [Z, Z]]), np.vstack([Z, I])


def ctc_state_feedback(poles):
    """
    Design the state feedback K placing the eigenvalues of A - B K of eq. 46 at `poles`.

    Joint i's e_i'' = u_i under u_i = -Kp_i e_i - Kd_i e_i' has the poles of
    s^2 + Kd_i s + Kp_i: a pair (p1, p2) gives Kp_i = p1 p2 and Kd_i = -(p1 + p2). When the 2n
    poles are one such pair given n times (p1 != p2, both real or complex conjugates), that K,
    one joint's gains on each joint, is the only one: each of p1, p2 then needs an
    n-dimensional eigenspace, all that rank(B) = n allows, which fixes A - B K. It is taken in
    closed form (`per_joint_gains`); `control.place` gives the same to rounding (tested to
    1e-12). The source's poles (-4, -4, -9, -9) give K = [[36, 0, 13, 0], [0, 36, 0, 13]].
    Any other set (distinct poles give a coupled K) is placed by `control.place`, in a process
    of its own (`placement`: python-control never enters this one), its K kept for the next
    design of the same poles: a runtime change designs the law twice (checked, then built).

    Parameters
    ----------
    poles : array_like, shape (2n,)
        The 2n eigenvalues of the double integrator of n joints (1/s), in the left half-plane.

    Returns
    -------
    ndarray, shape (n, 2n)
        K of u = -K x, x = (e, e') (1/s^2 on e, 1/s on e').

    Raises
    ------
    UnstableDesign
        A pole not in the left half-plane.
    ValueError
        An odd count of poles, or a set `control.place` cannot place.

    Examples
    --------
    >>> ctc_state_feedback([-4.0, -4.0, -9.0, -9.0])
    array([[36.,  0., 13.,  0.],
           [ 0., 36.,  0., 13.]])

    """
    poles = np.asarray(poles, complex if np.iscomplexobj(poles) else float)
    check_stable(poles, 'CTC state feedback (ctc.poles)')
    A, B = double_integrator(len(poles) // 2)
    if len(poles) != A.shape[0]:
        raise ValueError(f'need {A.shape[0]} poles for the double integrator, got {len(poles)}')
    gains = per_joint_gains(poles)
    if gains is not None:
        Kp, Kd, I = *gains, np.eye(B.shape[1])     # noqa: E741 (I: the identity matrix)
        return np.hstack([Kp * I, Kd * I])
    return _placed(tuple(poles.tolist())).copy()


@functools.lru_cache(maxsize=16)
def _placed(poles):
    """K of `control.place` on the double integrator of len(poles) / 2 joints (cached)."""
    A, B = double_integrator(len(poles) // 2)
    try:
        return _PLACE(A, B, poles)
    except ValueError as err:   # e.g. a pole repeated more than rank(B) = n times
        raise ValueError(f'cannot place poles {list(poles)} with control.place: {err}; '
                         f'each pole may appear at most {B.shape[1]} times') from None


def per_joint_gains(poles):
    """
    Give (Kp, Kd) of each joint's s^2 + Kd s + Kp when the 2n poles are one pair n times.

    The pair (p1, p2), p1 != p2, real or complex conjugates: Kp = p1 p2, Kd = -(p1 + p2).

    Parameters
    ----------
    poles : array_like, shape (2n,)
        The poles (1/s).

    Returns
    -------
    tuple of float or None
        (Kp, Kd) (1/s^2, 1/s); None for any other set of poles.

    """
    poles = np.asarray(poles).tolist()
    values = list(dict.fromkeys(poles))     # the distinct poles, in order
    if len(values) != 2 or any(poles.count(v) != len(poles) // 2 for v in values):
        return None
    p1, p2 = (complex(v) for v in values)
    if (p1.imag or p2.imag) and p1 != p2.conjugate():
        return None
    return (p1 * p2).real, -(p1 + p2).real


def ctc_state_feedback_per_joint(poles_per_joint):
    """
    Design `ctc_state_feedback` joint by joint with Ackermann's formula (eq. 48, control.acker).

    Parameters
    ----------
    poles_per_joint : sequence of array_like, shape (2,)
        `poles_per_joint[i]` are the two poles of joint i's double integrator e_i'' = u_i
        (1/s).

    Returns
    -------
    ndarray, shape (n, 2n)
        The gains assembled into the K of x = (e1, ..., en, e1', ..., en').

    """
    import control
    n = len(poles_per_joint)
    A, B = double_integrator(1)
    K = np.zeros((n, 2 * n))
    for i, poles in enumerate(poles_per_joint):
        check_stable(poles, f'CTC joint {i + 1}')
        k = np.real(np.asarray(control.acker(A, B, poles))).ravel()
        K[i, i], K[i, n + i] = k
    return K


def ctc_poles(K, Ki):
    """
    Compute the closed-loop poles of the CTC outer loop with its integrator.

    The state is (epsilon, e, e'):

        epsilon' = e,  e'' = u = -K (e, e') - Ki epsilon   (eqs. 44, 47)

    A joint with Ki = 0 has no integrator in the loop (its epsilon drives nothing), so its
    epsilon is left out rather than counted as a pole at 0.

    Parameters
    ----------
    K : array_like, shape (n, 2n)
        The outer loop's state feedback.
    Ki : float or array_like, shape (n,)
        The outer loop's integral gains (1/s^3).

    Returns
    -------
    ndarray
        The poles (1/s), 2n plus one per joint with Ki != 0.

    Examples
    --------
    The source's CTC design (poles -4, -9 per joint, Ki = 0.6) is stable:

    >>> poles = ctc_poles(ctc_state_feedback([-4.0, -4.0, -9.0, -9.0]), 0.6)
    >>> len(poles), bool(np.all(poles.real < 0))
    (6, True)

    """
    K = np.asarray(K, float)
    n = K.shape[0]
    Z, I = np.zeros((n, n)), np.eye(n)     # noqa: E741 (I: the identity matrix)
    A = np.block([[Z, I, Z], [Z, Z, I], [-np.diag(np.broadcast_to(Ki, n)), -K]])
    keep = np.concatenate([np.broadcast_to(Ki, n) != 0, np.ones(2 * n, bool)])
    return np.linalg.eigvals(A[np.ix_(keep, keep)])

"""
Gain design of the source's sections 5-7 and the stability checks every design passes before use.
"""

import numpy as np


class UnstableDesign(ValueError):
    """A design whose closed loop has poles with non-negative real part."""


def pd_gains(zeta, wn, Jp, B=0.0, K=1.0):
    """
    Independent-joint PD gains from damping ratio and natural frequency, eq. 38.

        Kp_i = Jp_i wn_i^2 / K,    Kd_i = (2 zeta_i wn_i Jp_i - B) / K

    Parameters
    ----------
    zeta, wn, Jp : per joint (scalars broadcast): damping ratio, natural frequency (rad/s) and the
        inertia the joint's motor sees (kg m^2)
    B, K : the joint model's damping (N m s/rad) and input gain of eq. 34, scalars or per joint

    Returns
    -------
    Kp, Kd : arrays, one gain per joint

    """
    zeta, wn, Jp, K = np.broadcast_arrays(*(np.asarray(v, float) for v in (zeta, wn, Jp, K)))
    if np.any(~(wn > 0)) or np.any(~(zeta > 0)) or np.any(~(Jp > 0)) or np.any(~(K > 0)):
        raise ValueError(f'eq. 38 needs zeta, wn, Jp, K > 0; got zeta={zeta.tolist()}, '
                         f'wn={wn.tolist()}, Jp={Jp.tolist()}, K={K.tolist()}')
    return Jp * wn**2 / K, (2 * zeta * wn * Jp - B) / K


def joint_inertias(model, q):
    """
    Jp of eq. 38 for each joint of `model` at the position q: the diagonal of D(q).

    Eq. 34 sees each joint alone, an inertia Jp under its own torque, the other joints' motion a
    disturbance. d_ii(q) is that inertia: what joint i moves when the others stand still (for
    the source's arm d22 is its Jp2, 0.0236 kg m^2). It changes with the pose, the reach of
    the links beyond the joint, so eq. 38 takes it where the motion starts, the initial
    position; a user who knows better (a range of poses, a load) gives Jp instead.
    """
    return np.diagonal(model.D(np.asarray(q, float))).copy()


def independent_joint_poles(Kp, Kd, Jp, B=0.0, K=1.0, Ki=None):
    """
    Closed-loop poles of each joint's linear model (eqs. 34, 36) under PD or PID (eq. 39).

    PD: Jp s^2 + (B + K Kd) s + K Kp;  PID: Jp s^3 + (B + K Kd) s^2 + K Kp s + K Ki.
    Returns one array of poles per joint.
    """
    Kp, Kd, Jp, B, K = np.broadcast_arrays(*(np.asarray(v, float) for v in (Kp, Kd, Jp, B, K)))
    Ki = np.zeros_like(Kp) if Ki is None else np.broadcast_to(np.asarray(Ki, float), Kp.shape)
    return [np.roots([Jp[i], B[i] + K[i] * Kd[i], K[i] * Kp[i], K[i] * Ki[i]] if Ki[i] else
                     [Jp[i], B[i] + K[i] * Kd[i], K[i] * Kp[i]]) for i in range(len(Kp))]


def double_integrator(n=2):
    """A, B of the linearized error dynamics e'' = u with x = (e, e'), eq. 46."""
    Z, I = np.zeros((n, n)), np.eye(n)     # noqa: E741 (I: the identity matrix)
    return np.block([[Z, I], [Z, Z]]), np.vstack([Z, I])


def ctc_state_feedback(poles):
    """
    State feedback K placing the eigenvalues of A - B K of eq. 46 at `poles`, the 2n
    eigenvalues of the double integrator of n joints.

    Joint i's e_i'' = u_i under u_i = -Kp_i e_i - Kd_i e_i' has the poles of
    s^2 + Kd_i s + Kp_i: a pair (p1, p2) gives Kp_i = p1 p2 and Kd_i = -(p1 + p2). When the 2n
    poles are one such pair given n times (p1 != p2, both real or complex conjugates), that K,
    one joint's gains on each joint, is the only one: each of p1, p2 then needs an
    n-dimensional eigenspace, all that rank(B) = n allows, which fixes A - B K. It is taken in
    closed form (`per_joint_gains`); `control.place` gives the same to rounding (tested to
    1e-12). The source's poles (-4, -4, -9, -9) give K = [[36, 0, 13, 0], [0, 36, 0, 13]].
    Any other set (distinct poles give a coupled K) is placed by `control.place`, imported then.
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
    import control      # imported here: it takes a second, and only these designs need it
    try:
        return np.real(control.place(A, B, poles))
    except ValueError as err:   # e.g. a pole repeated more than rank(B) = n times
        raise ValueError(f'cannot place poles {poles.tolist()} with control.place: {err}; '
                         f'each pole may appear at most {B.shape[1]} times') from None


def per_joint_gains(poles):
    """
    (Kp, Kd) of each joint's s^2 + Kd s + Kp when the 2n `poles` are one pair (p1, p2) given
    n times, p1 != p2, real or complex conjugates: Kp = p1 p2, Kd = -(p1 + p2). None otherwise.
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
    The same design joint by joint with Ackermann's formula (eq. 48, control.acker).

    `poles_per_joint[i]` are the two poles of joint i's double integrator e_i'' = u_i; the gains
    are assembled into the 2 x 4 K of x = (e1, e2, e1', e2').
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
    Closed-loop poles of the CTC outer loop with its integrator, state (epsilon, e, e').

        epsilon' = e,  e'' = u = -K (e, e') - Ki epsilon   (eqs. 44, 47)

    A joint with Ki = 0 has no integrator in the loop (its epsilon drives nothing), so its
    epsilon is left out rather than counted as a pole at 0.
    """
    K = np.asarray(K, float)
    n = K.shape[0]
    Z, I = np.zeros((n, n)), np.eye(n)     # noqa: E741 (I: the identity matrix)
    A = np.block([[Z, I, Z], [Z, Z, I], [-np.diag(np.broadcast_to(Ki, n)), -K]])
    keep = np.concatenate([np.broadcast_to(Ki, n) != 0, np.ones(2 * n, bool)])
    return np.linalg.eigvals(A[np.ix_(keep, keep)])


def check_stable(poles, what):
    """Raise UnstableDesign naming the poles of `what` whose real part is not negative."""
    poles = np.asarray(poles)
    bad = poles[~(np.real(poles) < 0)]
    if bad.size:
        listed = ', '.join(f'{p:.4g}' for p in np.real_if_close(bad))
        raise UnstableDesign(f'{what} is not stable: pole(s) {listed} not in the left half-plane')
    return poles

"""
The dynamics of B variants of a URDF arm at once: RNEA and CRBA compiled, over a batch axis.

    D(q) q'' + C(q, q') q' + F(q') + G(q) = tau

Pinocchio (`urdf.UrdfModel`) answers one state per call, and a Monte-Carlo sweep wants B states,
each of its own arm (masses scaled, a payload, its friction), to advance together. `TreeBatch`
takes the tree Pinocchio built from the URDF (parents, joint placements, joint axes, body
inertias; fixed joints already merged into the body they hang from, as Pinocchio merges them)
and computes on arrays of shape (B, n): one call for the B arms, not one call each.

Every spatial quantity is expressed in the world frame at its origin, [linear; angular]: a
joint's motion axis S_k is then a plain vector (no transform between frames), a body's velocity
is its parent's plus S_k q_k', and the passes of RNEA (Featherstone's, in a fixed frame:
f_k = I_k a_k + v_k x* I_k v_k, tau_k = S_k . sum of f over k's subtree) and of CRBA
(D_ij = S_i . Ic_j S_j, Ic_j the composite inertia of j's subtree, for i an ancestor of j) run
body by body, arm by arm. The loops are compiled by numba (`njit`, machine code over the batch
axis): in numpy the same passes took some 250 calls per forward dynamics, whose per-call cost,
not the arithmetic, was the time; Pinocchio in a loop pays B calls per RK4 stage, each with its
Python around it. The compiled code is cached (numba's `cache=True`: in NUMBA_CACHE_DIR when
set, else in the __pycache__ beside this file, else in the user's cache), so only a first run
compiles; where none is writable, every process compiles (`_cached`). numba is imported with
this module: `studies.batches` imports it where a batch is built, not on the single run's path.

A body's inertia is kept as (m, h = m c, I_O): mass, first moment and rotational inertia about
the origin, which add linearly, so a payload or a subtree is a sum. The forward dynamics solves
D q'' = tau - V by Cholesky (ABA does not vectorise as simply): equal to Pinocchio's ABA to
rounding, the tests check 1e-9 over whole runs. An arm whose state is not finite gets NaN, the
others of its batch go on.

What it takes: revolute, continuous and prismatic joints, in a chain or a tree; not mimic joints
(refused, naming them). Friction is the package's b q' + fc sign(q'), per arm of the batch.
"""

import math

import numpy as np
from numba import njit

from .arrays import common_shape

_AXES = {'X': (1.0, 0.0, 0.0), 'Y': (0.0, 1.0, 0.0), 'Z': (0.0, 0.0, 1.0)}
# NaN and inf for a division by zero as in numpy, not an exception; the passes that the
# kernel calls once are inlined into it (their arrays passed without reference counting)
_JIT = {'error_model': 'numpy', 'nogil': True}
_INLINE = dict(_JIT, inline='always')


def _joint_axis(joint):
    """Give (axis, prismatic) of a Pinocchio joint model, ValueError for one it cannot take."""
    name = joint.shortname().replace('JointModel', '')
    kind = name.rstrip('XYZ')
    if kind in ('R', 'RUB', 'P'):
        return np.array(_AXES[name[-1]]), kind == 'P'
    if name in ('RevoluteUnaligned', 'RevoluteUnboundedUnaligned', 'PrismaticUnaligned'):
        return np.array(joint.extract().axis, float), name.startswith('Prismatic')
    raise ValueError(f'a {name} joint: the batched model takes revolute, continuous and '
                     f'prismatic joints')


def _cached(function):
    """
    Compile a kernel with its machine code cached (see the module).

    Where numba finds no writable place for a cache (beside the file, the user's cache, a
    NUMBA_CACHE_DIR) it refuses the decoration; the kernel then compiles in every process.
    """
    try:
        return njit(cache=True, **_JIT)(function)
    except RuntimeError:        # numba's "cannot cache function ...: no locator available"
        return njit(**_JIT)(function)


def _kernel_array(x):
    """
    Copy x as the kernels take it: C-contiguous and writable.

    One type of array for every call, so one compiled version of each kernel (numba compiles
    a read-only or a strided array apart).
    """
    return np.array(x, order='C')


def _skew(a):
    """Give the matrices [a]x of the vectors a, shape (k, 3) -> (k, 3, 3)."""
    z = np.zeros(a.shape[:-1])
    return np.stack([np.stack([z, -a[..., 2], a[..., 1]], -1),
                     np.stack([a[..., 2], z, -a[..., 0]], -1),
                     np.stack([-a[..., 1], a[..., 0], z], -1)], -2)


def _point_inertia(m, c):
    """Give m (|c|^2 1 - c c^T): masses m (...) at points c (..., 3), about the origin."""
    cc = c[..., :, None] * c[..., None, :]
    return m[..., None, None] * (np.trace(cc, axis1=-2, axis2=-1)[..., None, None] * np.eye(3)
                                 - cc)


@njit(**_INLINE)
def _matrix(A, k):
    """Give A[k] (3, 3) as 9 floats, row by row."""
    return (A[k, 0, 0], A[k, 0, 1], A[k, 0, 2], A[k, 1, 0], A[k, 1, 1], A[k, 1, 2],
            A[k, 2, 0], A[k, 2, 1], A[k, 2, 2])


@njit(**_INLINE)
def _triple(A, k):
    """Give A[k] (3,) as 3 floats."""
    return A[k, 0], A[k, 1], A[k, 2]


@njit(**_INLINE)
def _six(A, k):
    """Give A[k] (6,) as 6 floats."""
    return A[k, 0], A[k, 1], A[k, 2], A[k, 3], A[k, 4], A[k, 5]


@njit(**_INLINE)
def _product(A, B):
    """Give A B of two 3 x 3 matrices given as 9 floats each."""
    return (A[0] * B[0] + A[1] * B[3] + A[2] * B[6], A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
            A[0] * B[2] + A[1] * B[5] + A[2] * B[8], A[3] * B[0] + A[4] * B[3] + A[5] * B[6],
            A[3] * B[1] + A[4] * B[4] + A[5] * B[7], A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
            A[6] * B[0] + A[7] * B[3] + A[8] * B[6], A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
            A[6] * B[2] + A[7] * B[5] + A[8] * B[8])


@njit(**_INLINE)
def _apply(A, v):
    """Give A v, A a 3 x 3 matrix given as 9 floats, v 3 floats."""
    return (A[0] * v[0] + A[1] * v[1] + A[2] * v[2], A[3] * v[0] + A[4] * v[1] + A[5] * v[2],
            A[6] * v[0] + A[7] * v[1] + A[8] * v[2])


@njit(**_INLINE)
def _cross(a, b):
    """Give a x b of two vectors given as 3 floats each."""
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


@njit(**_INLINE)
def _momentum(Ib, k, v):
    """
    Give I_k v, [linear; angular] (6 floats), of body k's inertia and a motion v (6 floats).

    Ib[k] is (m, h, I_O) in 10 floats: m, h = m c (3), then I_O's xx, yy, zz, xy, xz, yz.
    """
    m, h = Ib[k, 0], (Ib[k, 1], Ib[k, 2], Ib[k, 3])
    linear, angular = _cross((v[3], v[4], v[5]), h), _cross(h, (v[0], v[1], v[2]))
    I00, I11, I22, I01, I02, I12 = Ib[k, 4], Ib[k, 5], Ib[k, 6], Ib[k, 7], Ib[k, 8], Ib[k, 9]
    return (m * v[0] + linear[0], m * v[1] + linear[1], m * v[2] + linear[2],
            angular[0] + I00 * v[3] + I01 * v[4] + I02 * v[5],
            angular[1] + I01 * v[3] + I11 * v[4] + I12 * v[5],
            angular[2] + I02 * v[3] + I12 * v[4] + I22 * v[5])


@njit(**_INLINE)
def _kinematics(tree, arm, j, q, i, R, p, S, Ib):
    """
    Fill the placements R (n, 3, 3), p (n, 3), axes S (n, 6), inertias Ib (n, 10) at q[i].

    Arm j's bodies, each a row of Ib as `_momentum` reads it. A body's values are worked out
    as floats (tuples: registers) and stored once: stored in arrays as they were computed,
    every store could alias what the next line reads, which the compiler then read again.
    """
    parents, axis, prismatic, Rp, RpK, RpK2, pp, Rpa = tree[:8]
    m0, c0, Ic0 = arm[0], arm[1], arm[2]
    for k in range(q.shape[1]):
        # the joint's placement times its motion, Rp (1 + sin q K + (1 - cos q) K^2) (Rodrigues)
        qk, A = q[i, k], _matrix(Rp, k)
        if prismatic[k]:
            local = A
            offset = (pp[k, 0] + Rpa[k, 0] * qk, pp[k, 1] + Rpa[k, 1] * qk,
                      pp[k, 2] + Rpa[k, 2] * qk)
        else:
            s, c = math.sin(qk), 1.0 - math.cos(qk)
            K, K2 = _matrix(RpK, k), _matrix(RpK2, k)
            local = (A[0] + s * K[0] + c * K2[0], A[1] + s * K[1] + c * K2[1],
                     A[2] + s * K[2] + c * K2[2], A[3] + s * K[3] + c * K2[3],
                     A[4] + s * K[4] + c * K2[4], A[5] + s * K[5] + c * K2[5],
                     A[6] + s * K[6] + c * K2[6], A[7] + s * K[7] + c * K2[7],
                     A[8] + s * K[8] + c * K2[8])
            offset = _triple(pp, k)
        parent = parents[k]
        if parent < 0:
            Rk, pk = local, offset
        else:
            P = _matrix(R, parent)
            Rk, x = _product(P, local), _apply(P, offset)
            pk = (p[parent, 0] + x[0], p[parent, 1] + x[1], p[parent, 2] + x[2])
        for a in range(3):
            p[k, a] = pk[a]
            for b in range(3):
                R[k, a, b] = Rk[3 * a + b]
        w = _apply(Rk, _triple(axis, k))
        linear = w if prismatic[k] else _cross(pk, w)
        angular = (0.0, 0.0, 0.0) if prismatic[k] else w
        for a in range(3):
            S[k, a], S[k, 3 + a] = linear[a], angular[a]
        # the body's (m, h, I_O) about the world's origin: I_O = R Ic R^T + m (|com|^2 - com com^T)
        x = _apply(Rk, (c0[j, k, 0], c0[j, k, 1], c0[j, k, 2]))
        com = (pk[0] + x[0], pk[1] + x[1], pk[2] + x[2])
        RI = _product(Rk, (Ic0[j, k, 0, 0], Ic0[j, k, 0, 1], Ic0[j, k, 0, 2], Ic0[j, k, 1, 0],
                           Ic0[j, k, 1, 1], Ic0[j, k, 1, 2], Ic0[j, k, 2, 0], Ic0[j, k, 2, 1],
                           Ic0[j, k, 2, 2]))
        m = m0[j, k]
        r2 = com[0] * com[0] + com[1] * com[1] + com[2] * com[2]
        Ib[k, 0], Ib[k, 1], Ib[k, 2], Ib[k, 3] = m, m * com[0], m * com[1], m * com[2]
        Ib[k, 4] = RI[0] * Rk[0] + RI[1] * Rk[1] + RI[2] * Rk[2] + m * (r2 - com[0] * com[0])
        Ib[k, 5] = RI[3] * Rk[3] + RI[4] * Rk[4] + RI[5] * Rk[5] + m * (r2 - com[1] * com[1])
        Ib[k, 6] = RI[6] * Rk[6] + RI[7] * Rk[7] + RI[8] * Rk[8] + m * (r2 - com[2] * com[2])
        Ib[k, 7] = RI[0] * Rk[3] + RI[1] * Rk[4] + RI[2] * Rk[5] - m * com[0] * com[1]
        Ib[k, 8] = RI[0] * Rk[6] + RI[1] * Rk[7] + RI[2] * Rk[8] - m * com[0] * com[2]
        Ib[k, 9] = RI[3] * Rk[6] + RI[4] * Rk[7] + RI[5] * Rk[8] - m * com[1] * com[2]


@njit(**_INLINE)
def _rnea(tree, S, Ib, v, a, f, dq, ddq, i, accelerate, gravity, tau):
    """Fill tau[i] with RNEA's torques at the kinematics' state, q'' = ddq[i] or 0."""
    parents, g = tree[0], tree[8]
    n = dq.shape[1]
    for k in range(n):
        parent, s = parents[k], _six(S, k)
        d, dd = dq[i, k], ddq[i, k] if accelerate else 0.0
        u = (s[0] * d, s[1] * d, s[2] * d, s[3] * d, s[4] * d, s[5] * d)
        if parent < 0:
            vk = u
            ap = (g[0], g[1], g[2], 0.0, 0.0, 0.0) if gravity else (0.0,) * 6
        else:
            vp, ap = _six(v, parent), _six(a, parent)
            vk = (vp[0] + u[0], vp[1] + u[1], vp[2] + u[2], vp[3] + u[3], vp[4] + u[4],
                  vp[5] + u[5])
        # a_k = a_parent + S_k q_k'' + v_k x S_k q_k' (v_k's own joint term crosses to 0)
        linear, angular = (vk[0], vk[1], vk[2]), (vk[3], vk[4], vk[5])
        x, y = _cross(angular, (u[0], u[1], u[2])), _cross(linear, (u[3], u[4], u[5]))
        z = _cross(angular, (u[3], u[4], u[5]))
        ak = (ap[0] + s[0] * dd + x[0] + y[0], ap[1] + s[1] * dd + x[1] + y[1],
              ap[2] + s[2] * dd + x[2] + y[2], ap[3] + s[3] * dd + z[0],
              ap[4] + s[4] * dd + z[1], ap[5] + s[5] * dd + z[2])
        # f_k = I_k a_k + v_k x* I_k v_k
        Ia, Iv = _momentum(Ib, k, ak), _momentum(Ib, k, vk)
        x, y = _cross(angular, (Iv[0], Iv[1], Iv[2])), _cross(angular, (Iv[3], Iv[4], Iv[5]))
        z = _cross(linear, (Iv[0], Iv[1], Iv[2]))
        fk = (Ia[0] + x[0], Ia[1] + x[1], Ia[2] + x[2], Ia[3] + y[0] + z[0],
              Ia[4] + y[1] + z[1], Ia[5] + y[2] + z[2])
        for c in range(6):
            v[k, c], a[k, c], f[k, c] = vk[c], ak[c], fk[c]
    for k in range(n - 1, -1, -1):      # tau_k = S_k . the force of k's subtree
        fk, s = _six(f, k), _six(S, k)
        tau[i, k] = (s[0] * fk[0] + s[1] * fk[1] + s[2] * fk[2] + s[3] * fk[3] + s[4] * fk[4]
                     + s[5] * fk[5])
        if parents[k] >= 0:
            for c in range(6):
                f[parents[k], c] += fk[c]


@njit(**_INLINE)
def _crba(tree, S, Ib, D, d):
    """Fill D[d] (n, n) by CRBA at the kinematics' state (spoils Ib: composites)."""
    parents = tree[0]
    n = S.shape[0]
    for k in range(n - 1, -1, -1):      # the composite inertia of each subtree
        if parents[k] >= 0:
            for c in range(10):
                Ib[parents[k], c] += Ib[k, c]
        for c in range(n):
            D[d, k, c] = 0.0
    for j in range(n):
        F, s = _momentum(Ib, j, _six(S, j)), j
        while s >= 0:
            x = (S[s, 0] * F[0] + S[s, 1] * F[1] + S[s, 2] * F[2] + S[s, 3] * F[3]
                 + S[s, 4] * F[4] + S[s, 5] * F[5])
            D[d, s, j], D[d, j, s] = x, x
            s = parents[s]


@njit(**_INLINE)
def _friction(arm, j, dq, i, tau):
    """Add F = b q' + fc sign(q') of arm j at dq[i] to tau[i]."""
    b, fc = arm[3], arm[4]
    for k in range(dq.shape[1]):
        x = dq[i, k]
        tau[i, k] += b[j, k] * x + fc[j, k] * ((x > 0) - (x < 0))


@njit(**_INLINE)
def _cholesky_solve(D, y, i):
    """Solve D[0] x = y[i] in place of y[i], D[0] (n, n) positive definite (spoilt: L)."""
    n = y.shape[1]
    for j in range(n):
        d = D[0, j, j]
        for k in range(j):
            d -= D[0, j, k] * D[0, j, k]
        D[0, j, j] = math.sqrt(d)
        for r in range(j + 1, n):
            x = D[0, r, j]
            for k in range(j):
                x -= D[0, r, k] * D[0, j, k]
            D[0, r, j] = x / D[0, j, j]
    for r in range(n):
        for k in range(r):
            y[i, r] -= D[0, r, k] * y[i, k]
        y[i, r] /= D[0, r, r]
    for r in range(n - 1, -1, -1):
        for k in range(r + 1, n):
            y[i, r] -= D[0, k, r] * y[i, k]
        y[i, r] /= D[0, r, r]


# what `_dynamics` gives, and its D when it gives no D
RNEA, CRBA, ABA = 0, 1, 2
_NO_D = np.empty((0, 0, 0))


@_cached
def _dynamics(tree, arm, q, dq, x, gravity, friction, what, D):
    """
    Give, for the B states (B, n) and arms (B or 1 of them), one of three.

    RNEA: the torques of accelerations x, with gravity and friction or without; CRBA: D(q)
    into D (B, n, n); ABA (its result, by Cholesky): the accelerations under torques x.
    The passes index the arrays by arm, not take views of them (a view counts references).
    """
    B, n = q.shape
    out, shared = np.empty((B, n)), arm[0].shape[0] == 1
    if what == ABA:
        D = np.empty((1, n, n))
    R, p, S, Ib = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 6)), np.empty((n, 10))
    v, a, f = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, 6))
    for i in range(B):
        j = 0 if shared else i
        _kinematics(tree, arm, j, q, i, R, p, S, Ib)
        if what != CRBA:
            _rnea(tree, S, Ib, v, a, f, dq, x, i, what == RNEA, gravity, out)
            if friction:
                _friction(arm, j, dq, i, out)
        if what != RNEA:
            d = 0 if what == ABA else i
            _crba(tree, S, Ib, D, d)
        if what == ABA:
            for k in range(n):
                out[i, k] = x[i, k] - out[i, k]
            _cholesky_solve(D, out, i)
    return out


class TreeBatch:
    """
    B variants of a URDF arm, their dynamics on a batch axis (see the module).

    Each figure may be one for every arm or one per arm of the batch; the states are (n,) or
    (B, n), and a single figure is shared by every state (the controller's nominal model run
    on B states).

    Parameters
    ----------
    arm : urdf.UrdfModel
        The arm, its tree as Pinocchio built it; its gravity and torque limits are kept.
    mass_scale : float or array_like, shape (B,), optional
        Each link's mass and rotational inertia times it, > 0 (`UrdfModel.with_mass_scale`).
    payload : float or array_like, shape (B,), optional
        A point mass (kg) at the origin of the last link Pinocchio lists, >= 0
        (`UrdfModel.with_payload` with its defaults), after the scale.
    b, fc : array_like, shape (n,) or (B, n), optional
        Viscous (N m s/rad) and Coulomb (N m) friction per joint; None keeps the arm's.

    Attributes
    ----------
    n : int
        Joint count.
    batch_shape : tuple
        () when every figure is single, (B,) otherwise.
    joint_names, joint_types, tau_max, position_limits, velocity_limits, g, name
        The arm's (`urdf.UrdfModel`).
    b, fc : ndarray, shape (n,) or (B, n)
        Friction per joint.

    Raises
    ------
    ValueError
        A mimic or other joint it cannot take, or figures out of range or of shapes that do not
        make one batch, naming them.

    """

    def __init__(self, arm, mass_scale=1.0, payload=0.0, b=None, fc=None):
        if arm.mimic:
            raise ValueError(f'{arm.name}: the batched model does not take mimic joints '
                             f'({", ".join(m[0] for m in arm.mimic)})')
        model = arm.pinocchio
        scale, payload = np.asarray(mass_scale, float), np.asarray(payload, float)
        b = arm.b if b is None else np.asarray(b, float)
        fc = arm.fc if fc is None else np.asarray(fc, float)
        n = arm.n
        self.batch_shape = common_shape(
            f'{arm.name}: the batch\'s figures need shapes () or (B,) per arm, (n,) or (B, n) '
            f'per joint, n = {n}', 1, mass_scale=scale.shape, payload=payload.shape,
            b=b.shape[:-1], fc=fc.shape[:-1])
        if b.shape[-1:] != (n,) or fc.shape[-1:] != (n,):
            raise ValueError(f'{arm.name}: b and fc need {n} values per arm, got shapes '
                             f'{b.shape} and {fc.shape}')
        for name, x, ok in (('mass_scale', scale, scale > 0), ('payload', payload, payload >= 0),
                            ('b', b, b >= 0), ('fc', fc, fc >= 0)):
            if not np.all(ok & np.isfinite(x)):
                raise ValueError(f'{arm.name}: {name} must be finite and '
                                 f'{"> 0" if name == "mass_scale" else ">= 0"}, got {x.tolist()}')
        self.arm, self.n, self.b, self.fc = arm, n, b, fc
        for attribute in ('joint_names', 'joint_types', 'tau_max', 'position_limits',
                          'velocity_limits', 'g', 'name', 'mimic'):
            setattr(self, attribute, getattr(arm, attribute))
        self.torque_limit = arm.tau_max
        joints = range(1, model.njoints)
        if [model.joints[j].idx_v for j in joints] != list(range(n)):
            raise ValueError(f'{arm.name}: a joint of several velocities')
        parents = np.array([model.parents[j] - 1 for j in joints])      # -1: the world
        axes = [_joint_axis(model.joints[j]) for j in joints]
        axis, prismatic = np.array([a for a, _ in axes]), np.array([p for _, p in axes])
        K = _skew(axis) * ~prismatic[:, None, None]
        Rp = np.array([model.jointPlacements[j].rotation for j in joints])
        pp = np.array([model.jointPlacements[j].translation for j in joints])
        self._tree = tuple(_kernel_array(x) for x in (
            parents, axis, prismatic, Rp, Rp @ K, Rp @ K @ K, pp, (Rp @ axis[..., None])[..., 0],
            -np.array(model.gravity.linear)))
        # each body's (m, h, I_O) in its joint's frame, the batch first (B or 1)
        m0 = np.array([model.inertias[j].mass for j in joints])
        c0 = np.array([model.inertias[j].lever for j in joints])
        I0 = np.array([model.inertias[j].inertia for j in joints]) + _point_inertia(m0, c0)
        # every figure as many times as the batch has arms (or once): the kernel reads arm i's
        scale, payload = (np.broadcast_to(x, self.batch_shape or (1,)) for x in (scale, payload))
        m = scale[:, None] * m0
        h, Io = m[..., None] * c0, scale[:, None, None, None] * I0
        bodies = [f for f in model.frames if f.type.name == 'BODY']
        body = bodies[-1].parentJoint - 1
        at = np.array(bodies[-1].placement.translation)
        m[:, body] += payload
        h[:, body] += payload[:, None] * at
        Io[:, body] += _point_inertia(payload, at)
        # kept as mass, centre of mass and inertia about it, each in its joint's frame
        c = h / np.where(m > 0, m, 1.0)[..., None]
        self._arm = tuple(_kernel_array(x) for x in (
            m, c, Io - _point_inertia(m, c), *(np.broadcast_to(x, m.shape) for x in (b, fc))))

    def _states(self, *x):
        """Give the arrays as (B, n) for the kernels, and whether they were one state."""
        x = [np.asarray(v, float) for v in x]
        shape = np.broadcast_shapes(self.batch_shape + (self.n,), *(v.shape for v in x))
        width = (shape[:-1] or (1,)) + (self.n,)
        return [v if v.shape == width and v.flags.c_contiguous and v.flags.writeable else
                _kernel_array(np.broadcast_to(v, width)) for v in x], len(shape) == 1

    def D(self, q):
        """
        Inertia matrices by CRBA.

        Parameters
        ----------
        q : array_like, shape (n,) or (B, n)
            Joint positions (rad, or m for a prismatic joint).

        Returns
        -------
        ndarray, shape (n, n) or (B, n, n)
            D(q) (kg m^2, kg for a prismatic joint).

        """
        (q,), single = self._states(q)
        D = np.empty(q.shape + (self.n,))
        _dynamics(self._tree, self._arm, q, q, q, False, False, CRBA, D)
        return D[0] if single else D

    def _rnea(self, q, dq, ddq, gravity, friction):
        """Give RNEA's torques at the states, with or without gravity and friction."""
        (q, dq, ddq), single = self._states(q, dq, ddq)
        tau = _dynamics(self._tree, self._arm, q, dq, ddq, gravity, friction, RNEA, _NO_D)
        return tau[0] if single else tau

    def G(self, q):
        """
        Gravity torques.

        Parameters
        ----------
        q : array_like, shape (n,) or (B, n)
            Joint positions (rad, or m for a prismatic joint).

        Returns
        -------
        ndarray, shape of q (or (B, n))
            G(q) (N m, or N).

        """
        return self._rnea(q, 0.0, 0.0, True, False)

    def Cdq(self, q, dq):
        """
        Coriolis and centripetal torques.

        Parameters
        ----------
        q, dq : array_like, shape (n,) or (B, n)
            Joint positions (rad, or m) and velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,) or (B, n)
            C(q, q') q' (N m, or N).

        """
        return self._rnea(q, dq, 0.0, False, False)

    def F(self, dq):
        """
        Friction torques b q' + fc sign(q').

        Parameters
        ----------
        dq : array_like, shape (n,) or (B, n)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,) or (B, n)
            F(q') (N m, or N).

        """
        (dq,), single = self._states(dq)
        b, fc = self._arm[3:]
        F = b * dq + fc * np.sign(dq)
        return F[0] if single else F

    def V(self, q, dq):
        """
        Velocity and gravity torques C(q, q') q' + F(q') + G(q), eq. 41.

        Parameters
        ----------
        q, dq : array_like, shape (n,) or (B, n)
            Joint positions (rad, or m) and velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,) or (B, n)
            V(q, q') (N m, or N).

        """
        return self._rnea(q, dq, 0.0, True, True)

    def inverse_dynamics(self, q, dq, ddq):
        """
        Torques D(q) q'' + V(q, q') by RNEA, plus F(q').

        Parameters
        ----------
        q, dq, ddq : array_like, shape (n,) or (B, n)
            Joint positions (rad, or m), velocities (rad/s, or m/s), accelerations.

        Returns
        -------
        ndarray, shape (n,) or (B, n)
            tau (N m, or N).

        """
        return self._rnea(q, dq, ddq, True, True)

    def forward_dynamics(self, q, dq, tau):
        """
        Accelerations: D(q) q'' = tau - V(q, q') solved.

        Parameters
        ----------
        q, dq, tau : array_like, shape (n,) or (B, n)
            Joint positions (rad, or m), velocities (rad/s, or m/s), torques (N m, or N).

        Returns
        -------
        ndarray, shape (n,) or (B, n)
            q''; NaN for an arm whose state is not finite (the others go on).

        """
        (q, dq, tau), single = self._states(q, dq, tau)
        ddq = _dynamics(self._tree, self._arm, q, dq, tau, True, True, ABA, _NO_D)
        return ddq[0] if single else ddq

    checked_forward_dynamics = forward_dynamics   # the plant's steps call it: its checks stay

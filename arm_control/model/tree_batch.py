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


@njit(**_JIT)
def _cross(a0, a1, a2, b0, b1, b2):
    """Give a x b of two vectors given by their components."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(**_JIT)
def _momentum(m, h, Io, i, v, k):
    """Give I_i v_k, [linear; angular] (6 floats), of inertias (m, h, I_O) and motions v."""
    l0, l1, l2 = _cross(v[k, 3], v[k, 4], v[k, 5], h[i, 0], h[i, 1], h[i, 2])
    a0, a1, a2 = _cross(h[i, 0], h[i, 1], h[i, 2], v[k, 0], v[k, 1], v[k, 2])
    return (m[i] * v[k, 0] + l0, m[i] * v[k, 1] + l1, m[i] * v[k, 2] + l2,
            a0 + Io[i, 0, 0] * v[k, 3] + Io[i, 0, 1] * v[k, 4] + Io[i, 0, 2] * v[k, 5],
            a1 + Io[i, 1, 0] * v[k, 3] + Io[i, 1, 1] * v[k, 4] + Io[i, 1, 2] * v[k, 5],
            a2 + Io[i, 2, 0] * v[k, 3] + Io[i, 2, 1] * v[k, 4] + Io[i, 2, 2] * v[k, 5])


@njit(**_INLINE)
def _kinematics(tree, arm, j, q, work):
    """Fill work's placements R, p, axes S (n, 6) and world inertias of arm j at q (n,)."""
    parents, axis, prismatic, Rp, RpK, RpK2, pp, Rpa = tree[:8]
    m0, c0, Ic0 = arm[0][j], arm[1][j], arm[2][j]
    R, p, S, m, h, Io, _, _, _, Rl, pl, com = work
    for k in range(q.shape[0]):
        # the joint's placement times its motion, Rp (1 + sin q K + (1 - cos q) K^2) (Rodrigues)
        if prismatic[k]:
            for a in range(3):
                pl[a] = pp[k, a] + Rpa[k, a] * q[k]
                for b in range(3):
                    Rl[a, b] = Rp[k, a, b]
        else:
            s, c = math.sin(q[k]), 1.0 - math.cos(q[k])
            for a in range(3):
                pl[a] = pp[k, a]
                for b in range(3):
                    Rl[a, b] = Rp[k, a, b] + s * RpK[k, a, b] + c * RpK2[k, a, b]
        parent = parents[k]
        for a in range(3):
            if parent < 0:
                p[k, a] = pl[a]
                for b in range(3):
                    R[k, a, b] = Rl[a, b]
            else:
                x = p[parent, a]
                for b in range(3):
                    x += R[parent, a, b] * pl[b]
                    R[k, a, b] = (R[parent, a, 0] * Rl[0, b] + R[parent, a, 1] * Rl[1, b]
                                  + R[parent, a, 2] * Rl[2, b])
                p[k, a] = x
        w0, w1, w2 = (R[k, 0, 0] * axis[k, 0] + R[k, 0, 1] * axis[k, 1] + R[k, 0, 2] * axis[k, 2],
                      R[k, 1, 0] * axis[k, 0] + R[k, 1, 1] * axis[k, 1] + R[k, 1, 2] * axis[k, 2],
                      R[k, 2, 0] * axis[k, 0] + R[k, 2, 1] * axis[k, 1] + R[k, 2, 2] * axis[k, 2])
        if prismatic[k]:
            S[k, 0], S[k, 1], S[k, 2], S[k, 3], S[k, 4], S[k, 5] = w0, w1, w2, 0.0, 0.0, 0.0
        else:
            S[k, 0], S[k, 1], S[k, 2] = _cross(p[k, 0], p[k, 1], p[k, 2], w0, w1, w2)
            S[k, 3], S[k, 4], S[k, 5] = w0, w1, w2
        # the body's inertia about the world's origin: R Ic R^T + m (|com|^2 1 - com com^T)
        for a in range(3):
            com[a] = p[k, a] + R[k, a, 0] * c0[k, 0] + R[k, a, 1] * c0[k, 1] + R[k, a, 2] * c0[
                k, 2]
            for b in range(3):      # Rl is free now: R Ic
                Rl[a, b] = R[k, a, 0] * Ic0[k, 0, b] + R[k, a, 1] * Ic0[k, 1, b] + R[
                    k, a, 2] * Ic0[k, 2, b]
        m[k] = m0[k]
        r2 = com[0] * com[0] + com[1] * com[1] + com[2] * com[2]
        for a in range(3):
            h[k, a] = m0[k] * com[a]
            for b in range(a, 3):
                x = Rl[a, 0] * R[k, b, 0] + Rl[a, 1] * R[k, b, 1] + Rl[a, 2] * R[k, b, 2]
                Io[k, a, b] = Io[k, b, a] = x + m0[k] * ((r2 if a == b else 0.0) - com[a] * com[b])


@njit(**_INLINE)
def _rnea(tree, work, dq, ddq, gravity, tau):
    """Fill tau (n,) with RNEA's torques at the kinematics' state, without friction."""
    parents, g = tree[0], tree[8]
    S, m, h, Io, v, a, f = work[2:9]
    n = dq.shape[0]
    for k in range(n):
        parent = parents[k]
        for x in range(6):
            u = S[k, x] * dq[k]
            if parent < 0:
                v[k, x] = u
                a[k, x] = S[k, x] * ddq[k] + (g[x] if gravity and x < 3 else 0.0)
            else:
                v[k, x] = v[parent, x] + u
                a[k, x] = a[parent, x] + S[k, x] * ddq[k]
        # a_k += v_k x S_k q_k' (the body's velocity holds its own joint's, whose product is 0)
        ul0, ul1, ul2 = S[k, 0] * dq[k], S[k, 1] * dq[k], S[k, 2] * dq[k]
        ua0, ua1, ua2 = S[k, 3] * dq[k], S[k, 4] * dq[k], S[k, 5] * dq[k]
        x0, x1, x2 = _cross(v[k, 3], v[k, 4], v[k, 5], ul0, ul1, ul2)
        y0, y1, y2 = _cross(v[k, 0], v[k, 1], v[k, 2], ua0, ua1, ua2)
        z0, z1, z2 = _cross(v[k, 3], v[k, 4], v[k, 5], ua0, ua1, ua2)
        a[k, 0], a[k, 1], a[k, 2] = a[k, 0] + x0 + y0, a[k, 1] + x1 + y1, a[k, 2] + x2 + y2
        a[k, 3], a[k, 4], a[k, 5] = a[k, 3] + z0, a[k, 4] + z1, a[k, 5] + z2
        # f_k = I_k a_k + v_k x* I_k v_k
        Ia, Iv = _momentum(m, h, Io, k, a, k), _momentum(m, h, Io, k, v, k)
        x0, x1, x2 = _cross(v[k, 3], v[k, 4], v[k, 5], Iv[0], Iv[1], Iv[2])
        y0, y1, y2 = _cross(v[k, 3], v[k, 4], v[k, 5], Iv[3], Iv[4], Iv[5])
        z0, z1, z2 = _cross(v[k, 0], v[k, 1], v[k, 2], Iv[0], Iv[1], Iv[2])
        f[k, 0], f[k, 1], f[k, 2] = Ia[0] + x0, Ia[1] + x1, Ia[2] + x2
        f[k, 3], f[k, 4], f[k, 5] = Ia[3] + y0 + z0, Ia[4] + y1 + z1, Ia[5] + y2 + z2
    for k in range(n - 1, -1, -1):
        tau[k] = 0.0
        for x in range(6):
            tau[k] += S[k, x] * f[k, x]
        if parents[k] >= 0:
            for x in range(6):
                f[parents[k], x] += f[k, x]


@njit(**_INLINE)
def _crba(tree, work, D):
    """Fill D (n, n) by CRBA at the kinematics' state (spoils work's inertias: composites)."""
    parents = tree[0]
    S, m, h, Io = work[2:6]
    n = m.shape[0]
    for k in range(n - 1, -1, -1):      # the composite inertia of each subtree
        parent = parents[k]
        if parent >= 0:
            m[parent] += m[k]
            for a in range(3):
                h[parent, a] += h[k, a]
                for b in range(3):
                    Io[parent, a, b] += Io[k, a, b]
        for i in range(n):
            D[k, i] = 0.0
    for j in range(n):
        F = _momentum(m, h, Io, j, S, j)
        i = j
        while i >= 0:
            x = 0.0
            for y in range(6):
                x += S[i, y] * F[y]
            D[i, j], D[j, i] = x, x
            i = parents[i]


@njit(**_INLINE)
def _friction(arm, j, dq, tau):
    """Add F = b q' + fc sign(q') of arm j to tau (n,)."""
    b, fc = arm[3][j], arm[4][j]
    for k in range(dq.shape[0]):
        tau[k] += b[k] * dq[k] + fc[k] * ((dq[k] > 0) - (dq[k] < 0))


@njit(**_INLINE)
def _cholesky_solve(D, y):
    """Solve D x = y in place of y, D (n, n) symmetric positive definite (spoilt: L)."""
    n = y.shape[0]
    for j in range(n):
        d = D[j, j]
        for k in range(j):
            d -= D[j, k] * D[j, k]
        D[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            x = D[i, j]
            for k in range(j):
                x -= D[i, k] * D[j, k]
            D[i, j] = x / D[j, j]
    for i in range(n):
        for k in range(i):
            y[i] -= D[i, k] * y[k]
        y[i] /= D[i, i]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            y[i] -= D[k, i] * y[k]
        y[i] /= D[i, i]


# what `_dynamics` gives, and its D when it gives no D
RNEA, CRBA, ABA = 0, 1, 2
_NO_D = np.empty((0, 0, 0))


@_cached
def _dynamics(tree, arm, q, dq, x, gravity, friction, what, D):
    """
    Give, for the B states (B, n) and arms (B or 1 of them), one of three.

    RNEA: the torques of accelerations x, with gravity and friction or without; CRBA: D(q)
    into D (B, n, n); ABA (its result, by Cholesky): the accelerations under torques x.
    """
    B, n = q.shape
    out, shared = np.empty((B, n)), arm[0].shape[0] == 1
    if what == ABA:
        D = np.empty((1, n, n))
    work = (np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 6)), np.empty(n),
            np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 6)), np.empty((n, 6)),
            np.empty((n, 6)), np.empty((3, 3)), np.empty(3), np.empty(3))
    zero = np.zeros(n)
    for i in range(B):
        j = 0 if shared else i
        _kinematics(tree, arm, j, q[i], work)
        if what != CRBA:
            _rnea(tree, work, dq[i], zero if what == ABA else x[i], gravity, out[i])
            if friction:
                _friction(arm, j, dq[i], out[i])
        if what == CRBA:
            _crba(tree, work, D[i])
        elif what == ABA:
            _crba(tree, work, D[0])
            for k in range(n):
                out[i, k] = x[i, k] - out[i, k]
            _cholesky_solve(D[0], out[i])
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

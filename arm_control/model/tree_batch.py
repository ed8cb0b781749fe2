"""
The dynamics of B variants of a URDF arm at once: RNEA and CRBA in numpy, over a batch axis.

    D(q) q'' + C(q, q') q' + F(q') + G(q) = tau

Pinocchio (`urdf.UrdfModel`) answers one state per call, and a Monte-Carlo sweep wants B states,
each of its own arm (masses scaled, a payload, its friction), to advance together. `TreeBatch`
takes the tree Pinocchio built from the URDF (parents, joint placements, joint axes, body
inertias; fixed joints already merged into the body they hang from, as Pinocchio merges them)
and computes on arrays of shape (B, n): one numpy operation for the B arms, not one call each.

Every spatial quantity is expressed in the world frame at its origin, [linear; angular]: a
joint's motion axis S_k is then a plain vector (no transform between frames), a body's velocity
is the sum of the S_j q_j' of its ancestors, and the passes of RNEA (Featherstone's, in a fixed
frame: f_k = I_k a_k + v_k x* I_k v_k, tau_k = S_k . sum of f over k's subtree) and of CRBA
(D_ij = S_i . Ic_j S_j, Ic_j the composite inertia of j's subtree, for i an ancestor of j) are
sums over an ancestor mask, one einsum for every body at once. Only the placements are chained
body by body. Why this and not Pinocchio in a loop: the loop is B calls per RK4 stage, each
with its Python around it, which is the cost the batch removes; numpy needs no compiler.

A body's inertia is kept as (m, h = m c, I_O): mass, first moment and rotational inertia about
the origin, which add linearly, so a payload or a subtree is a sum. The forward dynamics solves
D q'' = tau - V (ABA does not vectorise as simply): equal to Pinocchio's ABA to rounding, the
tests check 1e-9 over whole runs.

What it takes: revolute, continuous and prismatic joints, in a chain or a tree; not mimic joints
(refused, naming them). Friction is the package's b q' + fc sign(q'), per arm of the batch.
"""

import numpy as np

from .arrays import common_shape

_AXES = {'X': (1.0, 0.0, 0.0), 'Y': (0.0, 1.0, 0.0), 'Z': (0.0, 0.0, 1.0)}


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


_NEXT, _AFTER = np.array([1, 2, 0]), np.array([2, 0, 1])


def _cross(a, b):
    """Give a x b of vectors on axis -2 (of length 3), the batch on the last axis."""
    return a[..., _NEXT, :] * b[..., _AFTER, :] - a[..., _AFTER, :] * b[..., _NEXT, :]


def _skew(a):
    """Give the matrices [a]x of the vectors a, shape (k, 3) -> (k, 3, 3)."""
    z = np.zeros(a.shape[:-1])
    return np.stack([np.stack([z, -a[..., 2], a[..., 1]], -1),
                     np.stack([a[..., 2], z, -a[..., 0]], -1),
                     np.stack([-a[..., 1], a[..., 0], z], -1)], -2)


def _point_inertia(m, c):
    """Give m (|c|^2 1 - c c^T): masses m (..., B) at points c (..., 3, B), about the origin."""
    cc = c[..., :, None, :] * c[..., None, :, :]
    return m[..., None, None, :] * ((cc[..., 0, 0, :] + cc[..., 1, 1, :] + cc[..., 2, 2, :])[
        ..., None, None, :] * np.eye(3)[..., None] - cc)


def _momentum(m, h, Io, lin, ang):
    """Give I v, (linear, angular), of inertias (m, h, I_O) and motions v = (linear, angular)."""
    return (m[:, None] * lin + _cross(ang, h),
            _cross(h, lin) + np.einsum('kijb,kjb->kib', Io, ang))


def _cholesky_solve(D, y):
    """Solve D x = y for symmetric positive definite D (n, n, B), y (n, B), per batch column."""
    n = len(y)
    L = [[None] * n for _ in range(n)]
    with np.errstate(invalid='ignore', divide='ignore'):   # a non-finite arm gives NaN
        for j in range(n):
            d = D[j, j]
            for k in range(j):
                d = d - L[j][k] * L[j][k]
            L[j][j] = np.sqrt(d)
            for i in range(j + 1, n):
                x = D[i, j]
                for k in range(j):
                    x = x - L[i][k] * L[j][k]
                L[i][j] = x / L[j][j]
        z = [None] * n
        for i in range(n):
            x = y[i]
            for k in range(i):
                x = x - L[i][k] * z[k]
            z[i] = x / L[i][i]
        for i in reversed(range(n)):
            x = z[i]
            for k in range(i + 1, n):
                x = x - L[k][i] * z[k]
            z[i] = x / L[i][i]
    return np.stack(z)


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
        self._coulomb = bool(np.any(fc))
        self._b, self._fc = np.atleast_2d(b).T, np.atleast_2d(fc).T     # (n, B or 1)
        joints = range(1, model.njoints)
        if [model.joints[j].idx_v for j in joints] != list(range(n)):
            raise ValueError(f'{arm.name}: a joint of several velocities')
        self._parents = [model.parents[j] - 1 for j in joints]      # -1: the world
        axes = [_joint_axis(model.joints[j]) for j in joints]
        self._axis = np.array([a for a, _ in axes])
        self._prismatic = np.array([p for _, p in axes])
        K = _skew(self._axis) * ~self._prismatic[:, None, None]
        Rp = np.array([model.jointPlacements[j].rotation for j in joints])
        # a joint's placement times its motion, Rp (1 + sin q K + (1 - cos q) K^2) (Rodrigues)
        self._Rp, self._RpK, self._RpK2 = Rp[..., None], (Rp @ K)[..., None], (Rp @ K @ K)[
            ..., None]
        self._pp = np.array([model.jointPlacements[j].translation for j in joints])[..., None]
        self._Rpa = (Rp @ self._axis[..., None])[..., 0][..., None] if self._prismatic.any() \
            else None
        self._chain = self._parents == list(range(-1, n - 1))
        # the ancestor mask: A[i, j] when body i is body j or one of its ancestors
        self._A = np.eye(n, dtype=bool)
        for j in range(n):
            i = self._parents[j]
            while i >= 0:
                self._A[i, j], i = True, self._parents[i]
        self._Af = self._A.astype(float)
        # each body's (m, h, I_O) in its joint's frame, the batch on the last axis (B or 1)
        m0 = np.array([model.inertias[j].mass for j in joints])[:, None]
        c0 = np.array([model.inertias[j].lever for j in joints])[..., None]
        I0 = np.array([model.inertias[j].inertia for j in joints])[..., None] + _point_inertia(
            m0, c0)
        scale, payload = np.atleast_1d(scale), np.atleast_1d(payload)
        m, h, Io = scale * m0, scale * (m0[:, None] * c0), scale * I0
        bodies = [f for f in model.frames if f.type.name == 'BODY']
        body = bodies[-1].parentJoint - 1
        at = np.array(bodies[-1].placement.translation)[:, None]
        m[body] = m[body] + payload
        h[body] = h[body] + payload * at
        Io[body] = Io[body] + _point_inertia(payload, at)
        # kept as mass, centre of mass and inertia about it, each in its joint's frame
        c = h / np.where(m > 0, m, 1.0)[:, None]
        self._m, self._c, self._Ic = m, c, Io - _point_inertia(m, c)
        self._g = -np.array(model.gravity.linear)[:, None]

    def _states(self, *x):
        """Give the arrays as (n, B), the batch last, and whether they were one state."""
        x = np.broadcast_arrays(*(np.asarray(v, float) for v in x))
        single = x[0].ndim == 1 and not self.batch_shape
        width = x[0].shape[:-1] or self.batch_shape or (1,)
        return [np.ascontiguousarray(np.broadcast_to(v, width + (self.n,)).T) for v in x], single

    def _down(self, x):
        """Sum x over each body's ancestors and itself (a body's velocity from its joints')."""
        if not self._chain:
            return np.einsum('jk,j...->k...', self._Af, x)
        x = x.copy()
        for k in range(1, self.n):      # faster than cumsum over the first axis
            x[k] += x[k - 1]
        return x

    def _up(self, x):
        """Sum x over each body's subtree (the force a joint transmits, a composite inertia)."""
        if not self._chain:
            return np.einsum('kj,j...->k...', self._Af, x)
        x = x.copy()
        for k in range(self.n - 2, -1, -1):
            x[k] += x[k + 1]
        return x

    def _kinematics(self, q):
        """Give the joints' axes S (linear, angular), each (n, 3, B), and the world inertias."""
        B = q.shape[-1]
        c, s = np.cos(q)[:, None, None], np.sin(q)[:, None, None]
        R_local = self._Rp + s * self._RpK + (1 - c) * self._RpK2
        p_local = self._pp if self._Rpa is None else (
            self._pp + self._Rpa * (q * self._prismatic[:, None])[:, None])
        R, p = [None] * self.n, [None] * self.n
        for k, parent in enumerate(self._parents):
            p_k = np.broadcast_to(p_local[k], (3, B))
            if parent < 0:
                R[k], p[k] = R_local[k], p_k
            else:
                R[k] = np.einsum('ijb,jlb->ilb', R[parent], R_local[k])
                p[k] = p[parent] + np.einsum('ijb,jb->ib', R[parent], p_k)
        R, p = np.stack(R), np.stack(p)
        w = np.einsum('kijb,kj->kib', R, self._axis)
        if self._Rpa is None:
            S = _cross(p, w), w
        else:
            revolute = ~self._prismatic[:, None, None]
            S = np.where(revolute, _cross(p, w), w), w * revolute
        m = np.broadcast_to(self._m, (self.n, B))
        com = p + np.einsum('kijb,kjb->kib', R, np.broadcast_to(self._c, (self.n, 3, B)))
        RI = np.einsum('kijb,kjlb->kilb', R, np.broadcast_to(self._Ic, (self.n, 3, 3, B)))
        Io = np.einsum('kilb,kmlb->kimb', RI, R) + _point_inertia(m, com)
        return S, (m, m[:, None] * com, Io)

    def _rnea(self, S, inertia, dq, ddq, gravity=True):
        """Give RNEA's torques (n, B) at the kinematics' state, without friction."""
        (Sl, Sa), dq, ddq = S, dq[:, None], ddq[:, None]
        ul, ua = Sl * dq, Sa * dq
        vl, va = self._down(ul), self._down(ua)
        al = self._down(Sl * ddq + _cross(va, ul) + _cross(vl, ua))
        aa = self._down(Sa * ddq + _cross(va, ua))
        if gravity:
            al = al + self._g
        ml, ma = _momentum(*inertia, vl, va)
        fl, fa = _momentum(*inertia, al, aa)
        fl, fa = fl + _cross(va, ml), fa + _cross(va, ma) + _cross(vl, ml)
        return (Sl * self._up(fl)).sum(1) + (Sa * self._up(fa)).sum(1)

    def _crba(self, S, inertia):
        """Give D (n, n, B) by CRBA at the kinematics' state."""
        (Sl, Sa), (m, h, Io) = S, inertia
        Fl, Fa = _momentum(self._up(m), self._up(h), self._up(Io), Sl, Sa)
        U = (np.einsum('ixb,jxb->ijb', Sl, Fl) + np.einsum('ixb,jxb->ijb', Sa, Fa)) \
            * self._Af[..., None]
        return U + np.swapaxes(U, 0, 1) - U * np.eye(self.n)[..., None]

    def _friction(self, dq):
        """Give F of (n, B) velocities."""
        b = self._b
        return b * dq + self._fc * np.sign(dq) if self._coulomb else b * dq

    @staticmethod
    def _out(x, single):
        """Give (n, B) results as the caller's shape: (B, n), or (n,) for one state."""
        x = np.moveaxis(x, -1, 0)
        return x[0] if single else x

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
        return self._out(self._crba(*self._kinematics(q)), single)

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
        (q,), single = self._states(q)
        zero = np.zeros_like(q)
        return self._out(self._rnea(*self._kinematics(q), zero, zero), single)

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
        (q, dq), single = self._states(q, dq)
        S, inertia = self._kinematics(q)
        return self._out(self._rnea(S, inertia, dq, np.zeros_like(q), gravity=False), single)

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
        return self._out(self._friction(dq), single)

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
        return self.inverse_dynamics(q, dq, np.zeros_like(np.asarray(q, float)))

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
        (q, dq, ddq), single = self._states(q, dq, ddq)
        tau = self._rnea(*self._kinematics(q), dq, ddq) + self._friction(dq)
        return self._out(tau, single)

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
        S, inertia = self._kinematics(q)
        rhs = tau - self._rnea(S, inertia, dq, np.zeros_like(q)) - self._friction(dq)
        return self._out(_cholesky_solve(self._crba(S, inertia), rhs), single)

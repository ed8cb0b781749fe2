"""
Dynamics of the planar two-link arm of the source document (DESIGN.md section 1).

    D(q) q'' + C(q, q') q' + F(q') + G(q) = tau

Assumptions, as in the source's section 7.1: two revolute joints in a vertical plane, rigid links,
the arm driven directly in torque (motor dynamics neglected, gear ratio r = 1), viscous friction
plus optional Coulomb friction, gravity g along -y. q1 is link 1's angle from the horizontal, q2
link 2's angle relative to link 1 (the URDF convention), so q = (0, 0) is the arm stretched out
horizontally.

Every function takes q and dq with the joint index on the last axis, so one call serves a single
state of shape (2,) or a batch of shape (..., 2); the parameters may be arrays of matching
leading shape too.
"""

import math
from dataclasses import dataclass, field, replace

import numpy as np


def _sign(x):
    return float((x > 0) - (x < 0))


def _pack(x1, x2):
    """The two joint components back into one array, (2,) or (..., 2)."""
    return np.stack([x1, x2], -1) if np.ndim(x1) else np.array([x1, x2])


@dataclass(frozen=True)
class ArmModel:
    """
    Parameters of the two-link arm (SI units), defaults from the source's section 7.1.

    Parameters
    ----------
    L : link lengths L1, L2 (m)
    m : link masses m1, m2 (kg)
    I : link inertias about their centres of mass, normal to the plane (kg m^2)
    b : viscous friction coefficients b1, b2 (N m s/rad)
    lc : distance of each centre of mass from its joint (m); default L / 2
    fc : Coulomb friction torques (N m); default 0
    g : gravitational acceleration (m/s^2)
    tau_max : actuator torque limit, |tau_i| <= tau_max (N m)
    """

    L: tuple = (0.095, 0.1)
    m: tuple = (0.095, 0.37)
    I: tuple = (2.27e-2, 2.27e-2)
    b: tuple = (0.24, 0.16)
    lc: tuple = None
    fc: tuple = (0.0, 0.0)
    g: float = 9.81
    tau_max: float = 1.18
    _p: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        lc = tuple(float(v) for v in (self.lc if self.lc is not None else np.asarray(self.L) / 2))
        object.__setattr__(self, 'lc', lc)
        for name in ('L', 'm', 'I', 'lc'):
            if np.any(~(np.asarray(getattr(self, name), float) > 0)):
                raise ValueError(f'arm.{name} must be positive, got {getattr(self, name)}')
        for name in ('b', 'fc'):
            if np.any(~(np.asarray(getattr(self, name), float) >= 0)):
                raise ValueError(f'arm.{name} must be non-negative, got {getattr(self, name)}')
        if not (self.g >= 0 and self.tau_max > 0):
            raise ValueError(f'need g >= 0 and tau_max > 0, got g={self.g}, tau_max={self.tau_max}')
        L1, _ = np.asarray(self.L, float)
        m1, m2 = np.asarray(self.m, float)
        lc1, lc2 = np.asarray(lc, float)
        I1, I2 = np.asarray(self.I, float)
        object.__setattr__(self, '_p', {
            # the constant groups of D, C and G, computed once
            'a11': m1 * lc1**2 + m2 * (L1**2 + lc2**2) + I1 + I2,
            'a12': m2 * lc2**2 + I2,
            'a2': m2 * L1 * lc2,
            'g1': (m1 * lc1 + m2 * L1) * self.g,
            'g2': m2 * lc2 * self.g,
            'b1': np.asarray(self.b, float)[0], 'b2': np.asarray(self.b, float)[1],
            'fc1': np.asarray(self.fc, float)[0], 'fc2': np.asarray(self.fc, float)[1],
        })

    def with_payload(self, mass):
        """
        The arm carrying a point mass `mass` (kg) at the tip of link 2: link 2's mass, centre
        of mass and inertia about it (parallel-axis theorem) change; mass 0 is the arm itself.
        """
        if not mass >= 0:
            raise ValueError(f'payload mass must be non-negative, got {mass}')
        if mass == 0:
            return self
        (m1, m2), (lc1, lc2), (I1, I2), L2 = self.m, self.lc, self.I, self.L[1]
        m2p = m2 + mass
        lc2p = (m2 * lc2 + mass * L2) / m2p
        I2p = I2 + m2 * (lc2 - lc2p) ** 2 + mass * (L2 - lc2p) ** 2
        return replace(self, m=(m1, m2p), lc=(lc1, lc2p), I=(I1, I2p))

    def D(self, q):
        """Inertia matrix D(q), shape (..., 2, 2)."""
        p, c2 = self._p, np.cos(q[..., 1])
        d11 = p['a11'] + 2 * p['a2'] * c2
        d12 = p['a12'] + p['a2'] * c2
        d22 = p['a12'] + 0 * c2
        return np.stack([np.stack([d11, d12], -1), np.stack([d12, d22], -1)], -2)

    def C(self, q, dq):
        """Coriolis and centripetal matrix from the Christoffel symbols, shape (..., 2, 2)."""
        h = -self._p['a2'] * np.sin(q[..., 1])
        dq1, dq2 = dq[..., 0], dq[..., 1]
        return np.stack([np.stack([h * dq2, h * (dq1 + dq2)], -1),
                         np.stack([-h * dq1, 0 * h], -1)], -2)

    def Cdq(self, q, dq):
        """C(q, q') q' = (h (2 q1' q2' + q2'^2), -h q1'^2) with h = -m2 L1 lc2 sin q2."""
        h = -self._p['a2'] * np.sin(q[..., 1])
        dq1, dq2 = dq[..., 0], dq[..., 1]
        return np.stack([h * (2 * dq1 * dq2 + dq2**2), -h * dq1**2], -1)

    def G(self, q):
        """Gravity torques G(q) = dP/dq."""
        c1, c12 = np.cos(q[..., 0]), np.cos(q[..., 0] + q[..., 1])
        return np.stack([self._p['g1'] * c1 + self._p['g2'] * c12, self._p['g2'] * c12], -1)

    def F(self, dq):
        """Friction torques: viscous b q' plus Coulomb fc sign(q')."""
        return np.asarray(self.b) * dq + np.asarray(self.fc) * np.sign(dq)

    def V(self, q, dq):
        """V(q, q') = C(q, q') q' + F(q') + G(q), the source's eq. 41."""
        return self.Cdq(q, dq) + self.F(dq) + self.G(q)

    def _terms(self, q, dq):
        """
        d11, d12, d22 of D(q) and the components of V(q, q') = C q' + F + G, written out.

        A single state is unpacked to Python floats (several times faster than numpy scalars);
        a batch stays in arrays.
        """
        p, single = self._p, q.ndim == 1
        cos, sin, sign = (math.cos, math.sin, _sign) if single else (np.cos, np.sin, np.sign)
        (q1, q2), (dq1, dq2) = (q.tolist(), dq.tolist()) if single else (
            (q[..., 0], q[..., 1]), (dq[..., 0], dq[..., 1]))
        c2, h = cos(q2), -p['a2'] * sin(q2)
        g12 = p['g2'] * cos(q1 + q2)
        v1 = (h * (2 * dq1 * dq2 + dq2 * dq2) + p['b1'] * dq1 + p['fc1'] * sign(dq1)
              + p['g1'] * cos(q1) + g12)
        v2 = -h * dq1 * dq1 + p['b2'] * dq2 + p['fc2'] * sign(dq2) + g12
        return p['a11'] + 2 * p['a2'] * c2, p['a12'] + p['a2'] * c2, p['a12'], v1, v2

    def forward_dynamics(self, q, dq, tau):
        """
        q'' = D(q)^-1 (tau - V(q, q')), the 2x2 system solved in closed form.

        This and `inverse_dynamics` are the inner loops of the integrator and of CTC, so their
        terms are written out once in `_terms` rather than built from D, C, F, G (tests check
        that they agree).
        """
        d11, d12, d22, v1, v2 = self._terms(q, dq)
        r1, r2 = tau[..., 0] - v1, tau[..., 1] - v2
        det = d11 * d22 - d12 * d12
        return _pack((d22 * r1 - d12 * r2) / det, (d11 * r2 - d12 * r1) / det)

    def inverse_dynamics(self, q, dq, ddq):
        """tau = D(q) q'' + V(q, q'), eq. 41."""
        d11, d12, d22, v1, v2 = self._terms(q, dq)
        a1, a2 = ddq[..., 0], ddq[..., 1]
        return _pack(d11 * a1 + d12 * a2 + v1, d12 * a1 + d22 * a2 + v2)

    def kinetic_energy(self, q, dq):
        """T = q'^T D(q) q' / 2."""
        return 0.5 * np.einsum('...i,...ij,...j->...', dq, self.D(q), dq)

    def potential_energy(self, q):
        """P, zero with both links horizontal; G is its gradient."""
        return self._p['g1'] * np.sin(q[..., 0]) + self._p['g2'] * np.sin(q[..., 0] + q[..., 1])

    def urdf(self, joints=('joint1', 'joint2'), name='arm_control_2dof'):
        """
        The arm as URDF text, for ROS tools and other rigid-body libraries.

        The model's plane (x, y) with gravity along -y is the URDF's x-z plane with gravity along
        -z; both joints turn about -y, so a positive angle raises the link as in the model.
        """
        links, joint_tags = ['  <link name="base_link"/>'], []
        parent, origin = 'base_link', 0.0
        for i in range(2):
            m, lc, inertia = float(self.m[i]), float(self.lc[i]), float(self.I[i])
            links.append(
                f'  <link name="link{i + 1}">\n'
                f'    <inertial>\n'
                f'      <origin xyz="{lc!r} 0 0" rpy="0 0 0"/>\n'
                f'      <mass value="{m!r}"/>\n'
                f'      <inertia ixx="{inertia!r}" ixy="0" ixz="0" iyy="{inertia!r}" iyz="0"'
                f' izz="{inertia!r}"/>\n'
                f'    </inertial>\n'
                f'  </link>')
            joint_tags.append(
                f'  <joint name="{joints[i]}" type="continuous">\n'
                f'    <parent link="{parent}"/>\n'
                f'    <child link="link{i + 1}"/>\n'
                f'    <origin xyz="{origin!r} 0 0" rpy="0 0 0"/>\n'
                f'    <axis xyz="0 -1 0"/>\n'
                f'    <limit effort="{float(self.tau_max)!r}" velocity="100.0"/>\n'
                f'    <dynamics damping="{float(self.b[i])!r}" friction="{float(self.fc[i])!r}"/>\n'
                f'  </joint>')
            parent, origin = f'link{i + 1}', float(self.L[i])
        body = '\n'.join(links + joint_tags)
        return f'<?xml version="1.0"?>\n<robot name="{name}">\n{body}\n</robot>\n'

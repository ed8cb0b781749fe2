"""
The terms of eq. 41 of the two-link arm one by one: D, C, C q', G, F, V and the energies.

`model_dynamics.ClosedFormDynamics`, built on this base, writes the forward and inverse
dynamics out on their own for speed (tests check that they agree with these terms); both read
the constant groups `model.ArmModel` computes (`model_params.parameters`).
"""

import math

import numpy as np

from .batch import join_joints, split_joints


class ClosedFormTerms:
    """
    The closed-form D, C, G, F, V and energies of the two-link arm (eq. 41), base of the dynamics.

    Reads the arm's constant groups from `_p` and its `b`, `fc`, `coulomb` and `coulomb_band`.
    """

    def D(self, q):
        """
        Inertia matrix of eq. 41 at q.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).

        Returns
        -------
        ndarray, shape (2, 2) or (..., 2, 2)
            D(q) (kg m^2), symmetric positive definite.

        """
        p, c2 = self._p, np.cos(q[..., 1])
        d11 = p['d11'] + 2 * p['a2'] * c2
        d12 = p['a12'] + p['a2'] * c2
        d22 = p['d22'] + 0 * c2
        return np.stack([np.stack([d11, d12], -1), np.stack([d12, d22], -1)], -2)

    def C(self, q, dq):
        """
        Coriolis and centripetal matrix from the Christoffel symbols.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray, shape (2, 2) or (..., 2, 2)
            C(q, q') (kg m^2/s); D' - 2 C is skew-symmetric.

        """
        h = -self._p['a2'] * np.sin(q[..., 1])
        dq1, dq2 = dq[..., 0], dq[..., 1]
        return np.stack([np.stack([h * dq2, h * (dq1 + dq2)], -1),
                         np.stack([-h * dq1, 0 * h], -1)], -2)

    def Cdq(self, q, dq):
        """
        Coriolis and centripetal torques C(q, q') q'.

        C(q, q') q' = (h (2 q1' q2' + q2'^2), -h q1'^2) with h = -m2 L1 lc2 sin q2.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            The torques (N m).

        """
        h = -self._p['a2'] * np.sin(q[..., 1])
        dq1, dq2 = dq[..., 0], dq[..., 1]
        return np.stack([h * (2 * dq1 * dq2 + dq2**2), -h * dq1**2], -1)

    def G(self, q):
        """
        Gravity torques, dP/dq.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            G(q) (N m).

        """
        (q1, q2), p = split_joints(q), self._p
        cos = math.cos if type(q1) is float else np.cos
        try:
            c1, c12 = cos(q1), cos(q1 + q2)
        except ValueError:      # math's answer to an infinite angle; numpy's is NaN
            c1 = c12 = math.nan
        g12 = p['g2'] * c12
        return join_joints(p['g1'] * c1 + g12, g12)

    def F(self, dq):
        """
        Friction torques: viscous b q' plus Coulomb fc sign(q').

        fc tanh(q' / coulomb_band) if 'smooth'; 'stiction' holds a slow joint in
        `forward_dynamics`, this is its sliding friction.

        Parameters
        ----------
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            F(q') (N m).

        """
        shape = np.tanh(dq / self._band()) if self.coulomb == 'smooth' else np.sign(dq)
        return np.asarray(self.b) * dq + np.asarray(self.fc) * shape

    def _band(self):
        """coulomb_band shaped to divide velocities of shape (2,) or (B, 2)."""
        return np.asarray(self.coulomb_band)[..., np.newaxis]

    def V(self, q, dq):
        """
        Velocity and gravity torques C(q, q') q' + F(q') + G(q), eq. 41.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            V(q, q') (N m).

        """
        return self.Cdq(q, dq) + self.F(dq) + self.G(q)

    def kinetic_energy(self, q, dq):
        """
        Kinetic energy T = q'^T D(q) q' / 2.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).

        Returns
        -------
        float or ndarray, shape (...,)
            T (J).

        """
        return 0.5 * np.einsum('...i,...ij,...j->...', dq, self.D(q), dq)

    def potential_energy(self, q):
        """
        Potential energy P, zero with both links horizontal; G is its gradient.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).

        Returns
        -------
        float or ndarray, shape (...,)
            P (J).

        """
        return self._p['g1'] * np.sin(q[..., 0]) + self._p['g2'] * np.sin(q[..., 0] + q[..., 1])

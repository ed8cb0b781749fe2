"""
The dynamics of a URDF's arm by Pinocchio, base of `urdf_model.UrdfModel`.

D by CRBA (symmetrised), C q' + G by nonLinearEffects, G by computeGeneralizedGravity, the
forward dynamics by ABA and the inverse by RNEA, plus the package's friction F(q') =
b q' + fc sign(q'). States are single, shape (n,).
"""

import numpy as np
import pinocchio as pin

_FLOAT = np.dtype(float)


class PinocchioDynamics:
    """
    The model interface of docs/DESIGN.md answered by Pinocchio (eq. 41), base of `UrdfModel`.

    Reads the Pinocchio model and data (`_model`, `_data`), the joint count `n`, the friction
    `b`, `fc`, `tau_max` and the mimic joints `UrdfModel` builds.
    """

    @property
    def torque_limit(self):
        """Bound on torques of shape (n,): tau_max, one per joint (N m, or N)."""
        return self.tau_max

    def _vector(self, x, name):
        """Give x as a float array of shape (n,): one state, one value per joint."""
        if type(x) is np.ndarray and x.dtype is _FLOAT and x.shape == self._shape:
            return x        # the inner loops' case, checked cheaply
        x = np.asarray(x, float)
        if x.shape != self._shape:
            raise ValueError(f'{name} must have shape ({self.n},) for the {self.n} joints of '
                             f'{self.name} (one state; batches run on the closed form), got '
                             f'shape {x.shape}')
        return x

    def _configuration(self, q):
        """
        Give Pinocchio's configuration of the joint angles q (n,).

        (cos, sin) of continuous joints, q itself when there are none.
        """
        if self._angles is None:
            return q
        q_index, joint, cos_index, continuous, nq = self._angles
        x = np.empty(nq)
        x[q_index] = q[joint]
        x[cos_index], x[cos_index + 1] = np.cos(q[continuous]), np.sin(q[continuous])
        return x

    def _friction(self, dq):
        """Give F of a checked dq."""
        return self.b * dq + self.fc * np.sign(dq) if self._coulomb else self.b * dq

    def D(self, q):
        """
        Inertia matrix by CRBA, symmetrised.

        CRBA computes the upper triangle (pin 4.1's Python binding copies it to the lower one
        already).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).

        Returns
        -------
        ndarray, shape (n, n)
            D(q) (kg m^2, kg for a prismatic joint).

        """
        M = pin.crba(self._model, self._data, self._configuration(self._vector(q, 'q')))
        M[self._lower] = M.T[self._lower]
        return M

    def C(self, q, dq):
        """
        Coriolis matrix (Pinocchio's, D' - 2 C skew-symmetric).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n, n)
            C(q, q') (kg m^2/s).

        """
        return pin.computeCoriolisMatrix(self._model, self._data,
                                         self._configuration(self._vector(q, 'q')),
                                         self._vector(dq, 'dq')).copy()

    def Cdq(self, q, dq):
        """
        Coriolis and centripetal torques, nonLinearEffects - G.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,)
            C(q, q') q' (N m, or N for a prismatic joint).

        """
        x = self._configuration(self._vector(q, 'q'))
        return (pin.nonLinearEffects(self._model, self._data, x, self._vector(dq, 'dq'))
                - pin.computeGeneralizedGravity(self._model, self._data, x))

    def G(self, q):
        """
        Gravity torques, dP/dq.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).

        Returns
        -------
        ndarray, shape (n,)
            G(q) (N m, or N for a prismatic joint).

        """
        return pin.computeGeneralizedGravity(self._model, self._data,
                                             self._configuration(self._vector(q, 'q')))

    def F(self, dq):
        """
        Friction torques b q' + fc sign(q').

        Parameters
        ----------
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,)
            F(q') (N m, or N for a prismatic joint).

        """
        return self._friction(self._vector(dq, 'dq'))

    def V(self, q, dq):
        """
        Velocity and gravity torques C(q, q') q' + F(q') + G(q), eq. 41.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        ndarray, shape (n,)
            V(q, q') (N m, or N for a prismatic joint).

        """
        dq = self._vector(dq, 'dq')
        return (pin.nonLinearEffects(self._model, self._data,
                                     self._configuration(self._vector(q, 'q')), dq)
                + self._friction(dq))

    def forward_dynamics(self, q, dq, tau):
        """
        Accelerations D(q)^-1 (tau - V(q, q')): ABA on tau - F(q').

        A model with mimic joints solves D q'' = tau - V instead (ABA does not take them).

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).
        tau : array_like, shape (n,)
            Joint torques (N m, or N).

        Returns
        -------
        ndarray, shape (n,)
            q'' (rad/s^2, or m/s^2); NaN for a non-finite state.

        """
        q, dq, tau = self._vector(q, 'q'), self._vector(dq, 'dq'), self._vector(tau, 'tau')
        if self.mimic:
            try:
                return np.linalg.solve(self.D(q), tau - self.V(q, dq))
            except np.linalg.LinAlgError:     # D of a non-finite q: NaN, as ABA answers
                return np.full(self.n, np.nan)
        return pin.aba(self._model, self._data, self._configuration(q), dq,
                       tau - self._friction(dq))

    def accelerations(self, *components):
        """
        Compute `forward_dynamics` on joint components, as the two-joint integrator steps them.

        Parameters
        ----------
        *components : float
            q_1..q_n (rad), q_1'..q_n' (rad/s), tau_1..tau_n (N m): 3 n floats.

        Returns
        -------
        tuple of float
            (q_1'', ..., q_n'') (rad/s^2).

        """
        n = self.n
        q, dq, tau = (np.array(components[k * n:(k + 1) * n], float) for k in range(3))
        return tuple(self.forward_dynamics(q, dq, tau).tolist())

    def inverse_dynamics(self, q, dq, ddq):
        """
        Torques D(q) q'' + V(q, q') by RNEA, plus F(q'), eq. 41.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).
        ddq : array_like, shape (n,)
            Joint accelerations (rad/s^2, or m/s^2).

        Returns
        -------
        ndarray, shape (n,)
            tau (N m, or N for a prismatic joint).

        """
        dq = self._vector(dq, 'dq')
        return (pin.rnea(self._model, self._data, self._configuration(self._vector(q, 'q')), dq,
                         self._vector(ddq, 'ddq')) + self._friction(dq))

    def kinetic_energy(self, q, dq):
        """
        Kinetic energy q'^T D(q) q' / 2.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).
        dq : array_like, shape (n,)
            Joint velocities (rad/s, or m/s).

        Returns
        -------
        float
            T (J).

        """
        dq = self._vector(dq, 'dq')
        return 0.5 * dq @ self.D(q) @ dq

    def potential_energy(self, q):
        """
        Potential energy -M g . c, c the centre of mass of the whole arm.

        Parameters
        ----------
        q : array_like, shape (n,)
            Joint positions (rad, or m for a prismatic joint).

        Returns
        -------
        float
            P (J); G is its gradient.

        """
        com = pin.centerOfMass(self._model, self._data, self._configuration(self._vector(q, 'q')))
        return -self._data.mass[0] * float(self._model.gravity.linear @ com)

"""
The closed-form dynamics of the two-link arm, on the constant groups `model.ArmModel` computes.

    D(q) q'' + C(q, q') q' + F(q') + G(q) = tau

`ArmModel` holds the parameters and their variants; this base answers the model interface of
docs/DESIGN.md from them: the forward and inverse dynamics here, written out once for the inner
loops, and D, C, Cdq, G, F, V and the energies of its own base, `model_terms.ClosedFormTerms`;
for a single state of shape (2,) or a batch of shape (..., 2), of one arm or of a batch of arms.
"""

import math

import numpy as np

from .batch import join_joints, split_joints
from .model_terms import ClosedFormTerms
from .stiction import stick_slip


def _sign(x):
    return float((x > 0) - (x < 0))


_FLOAT_FUNCTIONS = (math.cos, math.sin, _sign)     # cos, sin, sign of one state's components
_ARRAY_FUNCTIONS = (np.cos, np.sin, np.sign)      # and of a batch's


class ClosedFormDynamics(ClosedFormTerms):
    """
    The closed-form D, C, G, F and dynamics of the two-link arm (eq. 41), base of `ArmModel`.

    Reads the arm's constant groups from `_p` (computed once by `ArmModel`); D, C, G, F and V
    are its base's.
    """

    def _terms(self, q1, q2, dq1, dq2, coulomb=True):
        """
        Write out d11, d12, d22 of D(q) and the components of V(q, q') = C q' + F + G.

        Coulomb friction is left out of V with coulomb=False.

        The joint components are Python floats for a single state (see `split_joints`), arrays
        of shape (...,) or (..., B) for a batch of states or of arms.
        """
        p = self._p
        minus_a2, two_a2, a2, a12, d11, d22, b1, b2, g1, g2 = p['terms']
        cos, sin, sign = _FLOAT_FUNCTIONS if type(q1) is float else _ARRAY_FUNCTIONS
        try:
            c1, c2, s2, c12 = cos(q1), cos(q2), sin(q2), cos(q1 + q2)
        except ValueError:      # math's answer to an infinite angle; numpy's is NaN
            c1 = c2 = s2 = c12 = math.nan
        h, g12 = minus_a2 * s2, g2 * c12
        v1 = h * (2 * dq1 * dq2 + dq2 * dq2) + b1 * dq1
        v2 = -h * dq1 * dq1 + b2 * dq2
        if coulomb and p['coulomb']:    # optional: no work for it when fc is zero
            s1, s2 = ((np.tanh(dq1 / p['band']), np.tanh(dq2 / p['band']))
                      if p['coulomb'] == 'smooth' else (sign(dq1), sign(dq2)))
            v1, v2 = v1 + p['fc1'] * s1, v2 + p['fc2'] * s2
        v1, v2 = v1 + g1 * c1 + g12, v2 + g12
        return d11 + two_a2 * c2, a12 + a2 * c2, d22, v1, v2

    def forward_dynamics(self, q, dq, tau):
        """
        Accelerations q'' = D(q)^-1 (tau - V(q, q')), the 2x2 system solved in closed form.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).
        tau : ndarray, shape (2,) or (..., 2)
            Joint torques (N m).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            q'' (rad/s^2).

        Notes
        -----
        This and `inverse_dynamics` are the inner loops of the integrator and of CTC, so their
        terms are written out once in `_terms` rather than built from D, C, F, G (tests check
        that they agree).

        """
        return join_joints(*self.accelerations(*split_joints(q), *split_joints(dq),
                                               *split_joints(tau)))

    def accelerations(self, q1, q2, dq1, dq2, tau1, tau2):
        """
        Compute `forward_dynamics` on joint components (floats, or arrays of a batch).

        Parameters
        ----------
        q1, q2 : float or ndarray, shape (...,)
            Joint angles (rad).
        dq1, dq2 : float or ndarray, shape (...,)
            Joint velocities (rad/s).
        tau1, tau2 : float or ndarray, shape (...,)
            Joint torques (N m).

        Returns
        -------
        ddq1, ddq2 : float or ndarray, shape (...,)
            Joint accelerations (rad/s^2).

        Notes
        -----
        The integrator steps the components, so a single state stays in Python floats and a
        batch in arrays of shape (B,), with no packing into (..., 2) arrays between stages.

        """
        stiction = self._p['stiction']
        d11, d12, d22, v1, v2 = self._terms(q1, q2, dq1, dq2, not stiction)
        r1, r2 = tau1 - v1, tau2 - v2
        if stiction:
            return stick_slip(self._p, d11, d12, d22, r1, r2, dq1, dq2)
        det = d11 * d22 - d12 * d12
        return (d22 * r1 - d12 * r2) / det, (d11 * r2 - d12 * r1) / det

    def inverse_dynamics(self, q, dq, ddq):
        """
        Torques tau = D(q) q'' + V(q, q') that give the accelerations q'', eq. 41.

        Parameters
        ----------
        q : ndarray, shape (2,) or (..., 2)
            Joint angles (rad).
        dq : ndarray, shape (2,) or (..., 2)
            Joint velocities (rad/s).
        ddq : ndarray, shape (2,) or (..., 2)
            Joint accelerations (rad/s^2).

        Returns
        -------
        ndarray, shape (2,) or (..., 2)
            tau (N m).

        """
        d11, d12, d22, v1, v2 = self._terms(*split_joints(q), *split_joints(dq))
        a1, a2 = split_joints(ddq)
        return join_joints(d11 * a1 + d12 * a2 + v1, d12 * a1 + d22 * a2 + v2)

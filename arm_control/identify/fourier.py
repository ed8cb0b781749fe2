"""
A finite Fourier series per joint that starts and ends at rest.

    q_j(t) = q0_j + sum_l (a_jl / (l w) sin(l w t) - b_jl / (l w) (cos(l w t) - 1))

with l = 1..H and w = 2 pi / period. At t = 0 and at every whole period q = q0 and q' = 0 when
sum_l a_jl = 0, and q'' = 0 when sum_l l b_jl = 0: the first harmonic's coefficients are set
from the others' (`Fourier.from_free`), so any free coefficients give a run that starts and
ends at rest at q0.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Fourier:
    """
    The series of every joint.

    Parameters
    ----------
    q0 : ndarray, shape (n,)
        The pose it starts and ends at (rad).
    a, b : ndarray, shape (H, n)
        The coefficients of cos and sin in q' (rad/s).
    period : float
        The fundamental's period (s).

    """

    q0: np.ndarray
    a: np.ndarray
    b: np.ndarray
    period: float

    @classmethod
    def from_free(cls, q0, free, harmonics, period):
        """
        Build the series from the coefficients of harmonics 2..H, the first set to rest.

        Parameters
        ----------
        q0 : array_like, shape (n,)
            The pose at rest (rad).
        free : array_like, shape (2 (H - 1) n,)
            a then b of harmonics 2..H, joint by joint within each (rad/s).
        harmonics : int
            H, at least 2.
        period : float
            The fundamental's period (s).

        Returns
        -------
        Fourier
            The series.

        """
        q0 = np.asarray(q0, float)
        n, free = q0.size, np.asarray(free, float).reshape(2, harmonics - 1, q0.size)
        a, b = np.zeros((harmonics, n)), np.zeros((harmonics, n))
        a[1:], b[1:] = free
        orders = np.arange(2, harmonics + 1)[:, None]
        a[0], b[0] = -free[0].sum(axis=0), -(orders * free[1]).sum(axis=0)
        return cls(q0, a, b, float(period))

    @property
    def top_frequency(self):
        """Give the highest harmonic's frequency (Hz)."""
        return len(self.a) / self.period

    def sample(self, t):
        """
        Give q, q' and q'' at times t.

        Parameters
        ----------
        t : array_like, shape (N,)
            Times (s).

        Returns
        -------
        q, dq, ddq : ndarray, shape (N, n)
            Positions (rad), velocities (rad/s), accelerations (rad/s^2).

        """
        w = 2 * np.pi / self.period
        lw = w * np.arange(1, len(self.a) + 1)[:, None]
        angle = np.asarray(t, float)[:, None, None] * lw
        s, c = np.sin(angle), np.cos(angle)
        q = self.q0 + (self.a / lw * s - self.b / lw * (c - 1)).sum(axis=1)
        dq = (self.a * c + self.b * s).sum(axis=1)
        ddq = (lw * (self.b * c - self.a * s)).sum(axis=1)
        return q, dq, ddq

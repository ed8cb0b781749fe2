"""
The base parameters: the combinations of theta that the torques determine.

W theta stays the same when theta moves along the null space of W (a link's mass about an axis
it turns about, the first link's moments about the vertical, ...). Which combinations remain
is found numerically, for any arm, by QR with column pivoting of W stacked over random states:
the first r pivoted columns are independent (r the rank), the others dependent, W_d = W_i K.
Then W theta = W_i beta with beta = theta_i + K theta_d: beta, the base parameters, is what
the data identify, and W_i their regressor.
"""

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from . import regressor as regressors

TOLERANCE = 1e-8    # a pivot below this share of the largest (columns scaled to norm 1): rank


@dataclass(frozen=True)
class BaseParameters:
    """
    The base parameters of an arm: which columns of W are independent, and the others' mix.

    Parameters
    ----------
    independent : ndarray of int, shape (r,)
        The columns of W (indices into theta) that carry the base parameters.
    dependent : ndarray of int
        The other columns.
    K : ndarray, shape (r, p - r)
        W[:, dependent] = W[:, independent] K.
    names : list of str
        The standard parameters' names (`regressor.parameter_names`).

    """

    independent: np.ndarray
    dependent: np.ndarray
    K: np.ndarray
    names: list

    @property
    def count(self):
        """Give the number r of base parameters."""
        return len(self.independent)

    def of(self, theta):
        """
        Give the base parameters of a standard parameter vector.

        Parameters
        ----------
        theta : array_like, shape (p,)
            Standard parameters (`regressor.standard_parameters`).

        Returns
        -------
        ndarray, shape (r,)
            beta = theta_i + K theta_d.

        """
        theta = np.asarray(theta, float)
        return theta[self.independent] + self.K @ theta[self.dependent]

    def columns(self, W):
        """
        Give the base regressor of a full one.

        Parameters
        ----------
        W : ndarray, shape (rows, p)
            The regressor of all standard parameters.

        Returns
        -------
        ndarray, shape (rows, r)
            W_i, with W theta = W_i beta.

        """
        return W[:, self.independent]

    def labels(self, digits=4):
        """
        Write each base parameter as its combination of standard ones.

        Parameters
        ----------
        digits : int, optional
            Significant digits of the coefficients.

        Returns
        -------
        list of str
            E.g. 'link2.Izz + 0.0095 link2.m'; coefficients below 1e-9 are left out.

        """
        out = []
        for row, i in enumerate(self.independent):
            terms = [self.names[i]] + [
                f'{"-" if c < 0 else "+"} {abs(c):.{digits}g} {self.names[j]}'
                for c, j in zip(self.K[row], self.dependent) if abs(c) > 1e-9]
            out.append(' '.join(terms))
        return out


def random_states(model, count, seed=0):
    """
    Draw states for the stack: q within the joints' limits, q' and q'' standard normal.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    count : int
        How many states.
    seed : int, optional
        The generator's seed: the same seed gives the same states.

    Returns
    -------
    q, dq, ddq : ndarray, shape (count, n)
        The states (rad, rad/s, rad/s^2).

    """
    rng = np.random.default_rng(seed)
    lower, upper = model.position_limits
    lower, upper = np.where(np.isfinite(lower), lower, -np.pi), \
        np.where(np.isfinite(upper), upper, np.pi)
    q = rng.uniform(lower, upper, (count, model.n))
    return q, rng.standard_normal((count, model.n)), rng.standard_normal((count, model.n))


def independent_columns(W, tolerance=TOLERANCE):
    """
    Find the independent columns of W by QR with column pivoting, columns scaled to norm 1.

    A column below `tolerance` of the largest in norm holds rounding errors only: zero.

    Parameters
    ----------
    W : ndarray, shape (rows, p)
        A regressor.
    tolerance : float, optional
        A pivot below this share of the first counts as zero.

    Returns
    -------
    independent : ndarray of int
        The first r pivots, sorted.
    dependent : ndarray of int
        The others, sorted.

    """
    norms = np.linalg.norm(W, axis=0)
    zero = norms <= tolerance * norms.max(initial=0.0)      # rounding errors only
    scaled = np.where(zero, 0.0, W / np.where(zero, 1.0, norms))
    _, R, pivots = linalg.qr(scaled, mode='economic', pivoting=True)
    diagonal = np.abs(np.diag(R))
    rank = int(np.sum(diagonal > tolerance * diagonal[0])) if diagonal.size and diagonal[0] \
        else 0
    return np.sort(pivots[:rank]), np.sort(pivots[rank:])


def base_parameters(model, count=None, seed=0):
    """
    Find the arm's base parameters from W stacked over random states.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    count : int, optional
        The number of random states; default 4 p / n + 20 (p the standard parameters).
    seed : int, optional
        The states' seed (`random_states`).

    Returns
    -------
    BaseParameters
        The base parameters.

    """
    names = regressors.parameter_names(model)
    count = count or 4 * len(names) // model.n + 20
    W = regressors.regressor(model, *random_states(model, count, seed))
    independent, dependent = independent_columns(W)
    K = linalg.lstsq(W[:, independent], W[:, dependent])[0] if dependent.size else \
        np.zeros((independent.size, 0))
    return BaseParameters(independent, dependent, K, names)

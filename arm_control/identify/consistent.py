"""
A physically consistent set of standard parameters closest to the estimated base parameters.

Each link's ten parameters are written in log-Cholesky form (Rucker and Wensing, 2022,
Pinocchio's `LogCholeskyParameters`): the link's pseudo-inertia J = U U^T, U upper triangular
with exp(alpha) exp(d_i) on its diagonal, is positive definite for any values, and a positive
definite pseudo-inertia is a positive mass, an inertia about the centre of mass positive
definite and its principal moments within the triangle inequality. Each friction parameter
is the square of its own: >= 0 without bounds, along which least_squares's reflective steps
crawled (every solve stopped at its evaluation limit, its result set by rounding).
scipy.optimize.least_squares then minimises, over those parameters,

    | R (beta(theta) - beta_hat) |^2 + w^2 | (theta - theta_0) / scale |^2

R^T R the data's information matrix (`estimate.Estimate.information`: the first term is the
mean over the joints of the squared torque between the two sets' predictions, each relative to
that joint's torque, so a light wrist weighs as much as the shoulder, and a prismatic joint's
N as a revolute joint's N m), and theta_0 the URDF's own parameters, which
fix what the data leave free (the combinations outside the base parameters). It starts from
the linear least squares of the same terms, each link's pseudo-inertia moved into the set,
once with w = 1e-5 and once with w = 0.1 lowered tenfold at each step down to 1e-5
(CONTINUATION): the problem is not convex, and the better of the two is kept (the second is
not tried when the first predicts the estimate's torque within CLOSE of its RMS).
"""

import numpy as np
import pinocchio as pin
from scipy import optimize

CONTINUATION = (1e-1, 1e-2, 1e-3, 1e-4, 1e-5)   # the prior's weights, the last kept
CLOSE = 1e-6        # the direct start's torque within this share of the estimate's: kept


def log_cholesky(theta):
    """
    Give the log-Cholesky parameters of a link's ten standard parameters.

    Parameters
    ----------
    theta : array_like, shape (10,)
        m, m c, the inertia about the joint's frame (Pinocchio's order), physically consistent.

    Returns
    -------
    ndarray, shape (10,)
        alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3.

    """
    J = pin.PseudoInertia.FromDynamicParameters(np.asarray(theta, float)).toMatrix()
    flip = np.eye(4)[::-1]
    U = flip @ np.linalg.cholesky(flip @ J @ flip) @ flip     # J = U U^T, U upper triangular
    V = U / U[3, 3]
    return np.array([np.log(U[3, 3]), *np.log(np.diag(V)[:3]), V[0, 1], V[1, 2], V[0, 2],
                     *V[:3, 3]])


def _nearest(theta):
    """Give a link's parameters, its pseudo-inertia's eigenvalues raised to 1e-9 of the top."""
    J = pin.PseudoInertia.FromDynamicParameters(np.asarray(theta, float)).toMatrix()
    values, vectors = np.linalg.eigh(J)
    values = np.maximum(values, 1e-9 * values.max())
    return pin.PseudoInertia.FromMatrix(vectors @ np.diag(values) @ vectors.T) \
        .toDynamicParameters()


# Relative to a link's largest principal moment, what the conditions allow for rounding: a
# moment the data leave at the URDF's 0 (a planar arm's link about its own axis) comes back
# from the log-Cholesky parameters as -5e-19 kg m^2, which no body can tell from 0.
ROUND_OFF = 1e-12


def conditions(theta, links):
    """
    Check each link's physical conditions.

    Parameters
    ----------
    theta : array_like, shape (10 links + 2 n,)
        Standard parameters (`regressor.standard_parameters`' order).
    links : sequence of str
        The links' names.

    Returns
    -------
    list of str
        One line per condition a link breaks (mass > 0, inertia about the centre of mass
        positive definite, its principal moments within the triangle inequality, each to
        ROUND_OFF of the largest moment); empty if none.

    """
    broken = []
    for i, link in enumerate(links):
        inertia = pin.Inertia.FromDynamicParameters(np.asarray(theta[10 * i:10 * i + 10]))
        moments = np.linalg.eigvalsh(inertia.inertia) if inertia.mass > 0 else np.zeros(3)
        if not inertia.mass > 0:
            broken.append(f'{link}: mass {inertia.mass:g} kg')
        elif not np.all(moments > -ROUND_OFF * np.abs(moments).max()):
            broken.append(f'{link}: principal moments {moments.tolist()} (kg m^2)')
        elif 2 * moments.max() > moments.sum() * (1 + 1e-9):
            broken.append(f'{link}: principal moments {moments.tolist()} break the triangle '
                          f'inequality')
    return broken


def consistent(estimate, nominal, n):
    """
    Find the consistent standard parameters whose base parameters are closest to the estimate.

    Parameters
    ----------
    estimate : estimate.Estimate
        The base parameters and the data's information matrix.
    nominal : array_like, shape (10 links + 2 n,)
        The URDF's standard parameters (consistent), the start and the prior.
    n : int
        The joints (each with two friction parameters; the rest of theta is the links').

    Returns
    -------
    ndarray, shape (10 links + 2 n,)
        theta, consistent.

    """
    nominal = np.asarray(nominal, float)
    bodies = (nominal.size - 2 * n) // 10
    links = nominal[:10 * bodies].reshape(bodies, 10)
    floor = np.r_[1e-3 * np.abs(links).max(axis=1).repeat(10), np.full(2 * n, 1e-3)]
    scale = np.maximum(np.abs(nominal), floor)
    R = np.linalg.cholesky(estimate.information).T
    R = R / np.linalg.norm(R @ estimate.beta)       # over the estimate's own (about 1): relative
    base = estimate.base

    B = np.zeros((base.count, nominal.size))        # beta = B theta
    B[:, base.independent] = np.eye(base.count)
    B[:, base.dependent] = base.K

    def theta_of(x):
        inertial = [pin.LogCholeskyParameters(x[10 * i:10 * i + 10]).toDynamicParameters()
                    for i in range(bodies)]
        return np.concatenate(inertial + [x[10 * bodies:] ** 2])

    def jacobian_of(x):
        dtheta = np.eye(x.size)
        for i in range(bodies):
            dtheta[10 * i:10 * i + 10, 10 * i:10 * i + 10] = pin.LogCholeskyParameters(
                x[10 * i:10 * i + 10]).calculateJacobian()
        dtheta[10 * bodies:, 10 * bodies:] = np.diag(2 * x[10 * bodies:])
        return dtheta

    def terms(weight):
        return (np.vstack([R @ B, weight * np.diag(1 / scale)]),
                np.concatenate([R @ estimate.beta, weight * nominal / scale]))

    def solve(weight, x):
        M, target = terms(weight)
        if x is None:       # the linear least squares of the same terms, moved into the set
            start = np.linalg.lstsq(M, target, rcond=None)[0]
            x = np.concatenate([log_cholesky(_nearest(link))
                                for link in start[:10 * bodies].reshape(bodies, 10)]
                               + [np.sqrt(np.maximum(start[10 * bodies:], 1e-9))])
        with np.errstate(over='ignore', invalid='ignore'):     # a trial step too far: refused
            found = optimize.least_squares(
                lambda x: M @ theta_of(x) - target, x, jac=lambda x: M @ jacobian_of(x),
                x_scale='jac', xtol=1e-14, ftol=1e-14, gtol=1e-14,
                max_nfev=100 * x.size)
        return found.x, found.cost

    direct = solve(CONTINUATION[-1], None)
    if np.linalg.norm(R @ (B @ theta_of(direct[0]) - estimate.beta)) <= CLOSE:
        return theta_of(direct[0])      # the estimate's torque to CLOSE: no other start needed
    x = None
    for weight in CONTINUATION:     # the prior's weight lowered step by step
        x, cost = solve(weight, x)
    return theta_of(min(direct, (x, cost), key=lambda found: found[1])[0])

"""
An excitation: the Fourier series whose base regressor is best conditioned within the limits.

The free coefficients of `fourier.Fourier` are chosen by scipy.optimize (L-BFGS-B, bounded,
from a seeded start: the same seed gives the same series) to lower the condition number of
the base regressor W_i over SAMPLES states of a period, with a penalty on any excess over the
limits: positions within the joints' limits less their margin (`robots.inner_limits`; RANGE
about the start where a joint has none), speeds within the URDF's <limit velocity> (SPEED
where it gives none), and the torque of the series' inverse dynamics within TORQUE_SHARE of
<limit effort> (the rest is the tracking controller's). The result is scaled down about q0 until
no limit is exceeded.
"""

import numpy as np
from scipy import optimize

from .fourier import Fourier
from .regressor import regressor, standard_parameters

SAMPLES = 25            # states of a period the condition number is taken over
RANGE = 1.5             # rad about the start of a joint without position limits
SPEED = 3.0             # rad/s (or m/s) for a joint whose URDF gives no velocity limit
TORQUE_SHARE = 0.8      # of the effort limit: the series' own torque
PENALTY = 1e3


def limits(model, lower, upper, q0):
    """
    Give the bounds the series keeps within.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    lower, upper : ndarray, shape (n,)
        Position limits (rad, or m), -inf and inf where there are none.
    q0 : ndarray, shape (n,)
        The start (rad, or m).

    Returns
    -------
    lower, upper, speed, torque : ndarray, shape (n,)
        Positions, speeds and torques (rad, rad/s, N m) the series keeps within.

    """
    lower = np.where(np.isfinite(lower), lower, q0 - RANGE)
    upper = np.where(np.isfinite(upper), upper, q0 + RANGE)
    speed = np.where(np.isfinite(model.velocity_limits), model.velocity_limits, SPEED)
    return lower, upper, speed, TORQUE_SHARE * model.tau_max


def measure(model, base, fourier, times, bounds):
    """
    Give the condition number of the base regressor over states of the series, and its excess.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    base : base.BaseParameters
        The arm's base parameters.
    fourier : fourier.Fourier
        The series.
    times : ndarray, shape (N,)
        The states' times (s).
    bounds : tuple of ndarray
        `limits`' result.

    Returns
    -------
    cond : float
        cond(W_i).
    excess : float
        0 within every bound; else the largest excess over one, as a share of the bound
        (positions: of the room from q0 to the limit).

    """
    lower, upper, speed, torque = bounds
    q, dq, ddq = fourier.sample(times)
    W = regressor(model, q, dq, ddq)
    tau = (W @ standard_parameters(model)).reshape(q.shape)
    room = np.maximum(upper - fourier.q0, fourier.q0 - lower)
    over = [np.max((q - upper) / room), np.max((lower - q) / room),
            np.max(np.abs(dq) / speed - 1), np.max(np.abs(tau) / torque - 1)]
    return float(np.linalg.cond(base.columns(W))), max(0.0, *over)


def design(model, base, q0, lower, upper, period=10.0, harmonics=5, seed=0, iterations=10):
    """
    Choose the series' coefficients for a well-conditioned regressor within the limits.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    base : base.BaseParameters
        Its base parameters.
    q0 : array_like, shape (n,)
        Where the series starts and ends, at rest (rad).
    lower, upper : ndarray, shape (n,)
        Position limits (rad), -inf and inf where none.
    period : float, optional
        The fundamental's period (s).
    harmonics : int, optional
        H, at least 2.
    seed : int, optional
        The start's seed.
    iterations : int, optional
        L-BFGS-B's iterations at most.

    Returns
    -------
    Fourier
        The series, within every limit.
    float
        The condition number of its base regressor.

    """
    q0 = np.asarray(q0, float)
    bounds = limits(model, lower, upper, q0)
    times = (np.arange(SAMPLES) + 0.5) * period / SAMPLES
    size = np.tile(bounds[2] / harmonics, 2 * (harmonics - 1))

    def series(x):
        return Fourier.from_free(q0, x * size, harmonics, period)

    def cost(x):
        cond, over = measure(model, base, series(x), times, bounds)
        return np.log(cond) + PENALTY * over ** 2

    x0 = np.random.default_rng(seed).uniform(-0.5, 0.5, size.size)
    found = optimize.minimize(cost, x0, method='L-BFGS-B', bounds=[(-1.0, 1.0)] * size.size,
                              options=dict(maxiter=iterations)).x
    check = np.linspace(0.0, period, 20 * SAMPLES)
    for _ in range(50):
        over = measure(model, base, series(found), check, bounds)[1]
        if over == 0:
            break
        found = found / max(1.05, 1.0 + 1.05 * over)   # positions and speeds scale with it
    else:
        raise ValueError(f'no excitation within the limits: at rest at {q0.tolist()} the arm '
                         f'already needs more than {TORQUE_SHARE:.0%} of its effort limits')
    return series(found), measure(model, base, series(found), times, bounds)[0]

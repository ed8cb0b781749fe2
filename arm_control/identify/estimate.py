"""
The base parameters estimated by least squares from recorded runs, and checked on another.

Each run is joint_states as the plant publishes them: times, positions and the effort, the
torque applied over the step before each state. q' and q'' come from the positions
(`derivatives`), never from the recorded velocities. The regressor W of each state and the
torque, centred on the samples, are then filtered alike (parallel filtering: the filter is
linear, so W theta = tau holds filtered too, Coulomb friction's jumps and the held torque's
steps included), and the ends, where the filter starts, are left out, and each joint's
torque where that joint is near a stop (its Coulomb friction switches or sticks between
samples: its row alone holds that friction, so the other joints' rows of the sample stay).
W_i beta = tau is solved by least squares, then again with each joint's rows weighted by the
inverse of its residual's RMS; the covariance sigma^2 (W_i^T S W_i)^-1, sigma^2 the weighted
residual's variance, gives each base parameter's relative standard deviation.
"""

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from . import derivatives
from .base import BaseParameters, independent_columns
from .regressor import regressor

SLOW = 0.05
WINDOW = 2.0            # the W and torque filter's half-span (periods of the cut-off)
PREFILTER = 0.2         # q' and q'' from q low-passed at this share of the sampling rate
DATA_TOLERANCE = 1e-6   # a pivot of the data's base regressor below this share: not identified
MIN_SAMPLES = 50        # samples per base parameter a run needs at least


class IdentifyError(ValueError):
    """Data that cannot identify the arm; the message is one line naming what is missing."""


@dataclass
class Samples:
    """
    The samples of a run ready for least squares: W theta = tau, both filtered alike.

    Parameters
    ----------
    t : ndarray, shape (N,)
        The samples' times (s).
    W : ndarray, shape (N n, p)
        The regressor of every standard parameter, filtered (`regressor.regressor`).
    tau : ndarray, shape (N, n)
        The torque at each sample, filtered as W (N m).
    rows : ndarray of bool, shape (N, n)
        Which joints' torques the fit takes at each sample: not those of a joint near a stop
        (within WINDOW periods of the cut-off of its speed below SLOW of its top speed),
        where Coulomb friction switches or sticks between samples.
    cutoff : float
        The filter's cut-off (Hz).
    bandwidth : float
        The positions' bandwidth (Hz, `derivatives.bandwidth`).

    """

    t: np.ndarray
    W: np.ndarray
    tau: np.ndarray
    rows: np.ndarray
    cutoff: float
    bandwidth: float

    def rms(self, x):
        """
        Give the root mean square per joint of x over the rows kept.

        Parameters
        ----------
        x : ndarray, shape (N, n)
            A torque at each sample, e.g. a prediction's error (N m).

        Returns
        -------
        ndarray, shape (n,)
            Its RMS over each joint's kept rows (N m; NaN for a joint with none).

        """
        with np.errstate(invalid='ignore'):
            return np.sqrt((np.where(self.rows, x, 0.0) ** 2).sum(0) / self.rows.sum(0))


def samples(model, t, q, effort, cutoff=None, name='run'):
    """
    Prepare a run: check it, differentiate, build W and filter it and the torque alike.

    q' and q'' come from q low-passed at PREFILTER of the sampling rate (`derivatives`); W of
    every state and the centred torque are then low-passed at the cut-off, the same filter on
    both sides of W theta = tau (what lies above it, the sensor's noise and the steps of the
    held torque, is taken out of both: `derivatives.window`, spanning WINDOW periods of the
    cut-off each way), and the samples within its span of the ends are left out, and the
    rows of a joint within its span of a stretch near a stop (`Samples.rows`).

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    t : array_like, shape (N,)
        Times of the states (s), evenly spaced.
    q : array_like, shape (N, n)
        Recorded joint positions (rad).
    effort : array_like, shape (N, n)
        Recorded efforts, each the torque over the step before its state (N m).
    cutoff : float, optional
        The filter's cut-off (Hz); default CUTOFF_FACTOR times the positions' bandwidth.
    name : str, optional
        How errors name the run.

    Returns
    -------
    Samples
        The samples kept.

    Raises
    ------
    IdentifyError
        No effort (or not finite), times not evenly spaced, a cut-off at or above the
        Nyquist frequency, or too few samples.

    """
    t, q, effort = (np.asarray(x, float) for x in (t, q, effort))
    if effort.shape != q.shape or not np.isfinite(effort).all():
        raise IdentifyError(f'{name}: its joint_states carry no effort (the applied torque) '
                            f'for every joint and state')
    if len(t) < 4 * MIN_SAMPLES:
        raise IdentifyError(f'{name}: {len(t)} states, too short (at least {4 * MIN_SAMPLES})')
    h = np.diff(t)
    if not np.allclose(h, h[0], rtol=1e-3, atol=0):
        raise IdentifyError(f'{name}: the states are not evenly spaced in time (steps from '
                            f'{h.min():.3g} to {h.max():.3g} s): record the plant in lockstep')
    band, given = derivatives.bandwidth(t, q), cutoff is not None
    cutoff = float(cutoff) if given else derivatives.CUTOFF_FACTOR * band
    nyquist = 0.5 / h[0]
    if not 0 < cutoff < nyquist:
        why = (f' (bandwidth {band:.3g} Hz)' if given else
               f': {derivatives.CUTOFF_FACTOR:g} times the positions\' bandwidth, '
               f'{band:.3g} Hz, as in a step or a jump; give --cutoff, or record an '
               f'excitation (`arm-control excite`)')
        raise IdentifyError(f'{name}: cut-off {cutoff:.3g} Hz is not between 0 and the '
                            f'Nyquist frequency {nyquist:.3g} Hz{why}')
    states = derivatives.differentiate(t, q, PREFILTER * 2 * nyquist)
    count, n = q.shape
    W = regressor(model, *states).reshape(count, -1)
    live = np.flatnonzero(W.any(axis=0))    # a column 0 throughout stays so: not filtered
    W[:, live] = derivatives.window(t, W[:, live], cutoff, WINDOW)
    W = W.reshape(count, n, -1)
    tau = derivatives.window(t, derivatives.centred(effort), cutoff, WINDOW)
    edge = derivatives.span(cutoff, h[0], WINDOW)
    if count <= 2 * edge + MIN_SAMPLES:
        raise IdentifyError(f'{name}: {len(t)} states, too short for a cut-off of '
                            f'{cutoff:.3g} Hz (the filter settles over {edge} at each end)')
    # a joint near a stop: its own torque is left out, the others' (its friction is in its
    # row alone, its motion right in the others' as in its own) kept
    near = np.ones(2 * edge + 1)          # the filter's span about a row
    speed = np.abs(derivatives.differentiate(t, q, cutoff)[1])
    slow = speed < SLOW * speed.max(axis=0)
    rows = np.stack([np.convolve(slow[:, i], near, 'same') == 0 for i in range(n)], axis=1)
    rows[:edge], rows[-edge:] = False, False
    keep = rows.any(axis=1)
    return Samples(t[keep], W[keep].reshape(-1, W.shape[-1]), tau[keep], rows[keep], cutoff,
                   band)


@dataclass
class Estimate:
    """
    The base parameters estimated from runs.

    Parameters
    ----------
    base : base.BaseParameters
        Which combinations they are.
    beta : ndarray, shape (r,)
        Their estimate.
    std : ndarray, shape (r,)
        Their standard deviations.
    rms : ndarray, shape (n,)
        The fit's residual torque, root mean square per joint (N m).
    count : int
        The torque samples used (rows: one joint at one state).
    cutoff : float
        The filter's cut-off (Hz), the largest over the runs.
    bandwidth : float
        The positions' bandwidth (Hz), the largest over the runs.
    information : ndarray, shape (r, r)
        The mean over the joints of W_ij^T W_ij / tau_j^T tau_j, over each joint j's rows
        used: a difference of beta as each joint's torque error relative to its own torque,
        so that a light wrist counts as much as the shoulder.

    """

    base: BaseParameters
    beta: np.ndarray
    std: np.ndarray
    rms: np.ndarray
    count: int
    cutoff: float
    bandwidth: float
    information: np.ndarray

    @property
    def relative_std(self):
        """Give each base parameter's standard deviation over its magnitude (inf for 0)."""
        with np.errstate(divide='ignore'):
            return self.std / np.abs(self.beta)

    def predict(self, s):
        """
        Predict the torque of prepared samples.

        Parameters
        ----------
        s : Samples
            The samples (`samples`).

        Returns
        -------
        ndarray, shape (N, n)
            W_i beta (N m).

        """
        return (self.base.columns(s.W) @ self.beta).reshape(s.tau.shape)


def identify(model, runs, base):
    """
    Estimate the base parameters from prepared runs by least squares.

    Parameters
    ----------
    model : urdf.UrdfModel
        The arm.
    runs : sequence of Samples
        The runs (`samples`).
    base : base.BaseParameters
        The arm's base parameters (`base.base_parameters`).

    Returns
    -------
    Estimate
        The estimate.

    Raises
    ------
    IdentifyError
        Too few samples, or runs that do not excite every base parameter (naming those).

    """
    n = model.n
    count = int(sum(s.rows.sum() for s in runs))
    if count < MIN_SAMPLES * base.count:
        raise IdentifyError(f'{count} torque samples (away from the ends and from stops): too '
                            f'short for {base.count} base parameters')
    # per joint: its rows' W_i and torque, and their products (the weights are per joint, so
    # both solutions come from these n small matrices, not from the tall W_i twice)
    columns = [base.columns(s.W).reshape(len(s.t), n, -1) for s in runs]
    W = [np.vstack([c[s.rows[:, j], j] for c, s in zip(columns, runs)]) for j in range(n)]
    tau = [np.concatenate([s.tau[s.rows[:, j], j] for s in runs]) for j in range(n)]
    # einsum, not BLAS: OpenBLAS's threads on a tall, narrow product took 300 times longer
    # on two busy cores than one thread
    gram = np.array([np.einsum('ki,kj->ij', w, w) for w in W])
    moment = np.array([np.einsum('ki,k->i', w, x) for w, x in zip(W, tau)])
    values, vectors = linalg.eigh(gram.sum(axis=0))     # W_i^T W_i = R^T R: R's pivots W_i's
    independent, _ = independent_columns(np.sqrt(np.maximum(values, 0.0))[:, None] * vectors.T,
                                         DATA_TOLERANCE)
    if independent.size < base.count:
        missing = sorted(set(range(base.count)) - set(independent.tolist()))
        labels = base.labels()
        raise IdentifyError('the runs do not excite the arm enough (rank-deficient regressor): '
                            'cannot identify ' + '; '.join(labels[i] for i in missing))

    def solve(weight):
        """Solve the normal equations with each joint's rows weighted, columns scaled."""
        normal = np.tensordot(weight ** 2, gram, 1)
        scale = 1.0 / np.sqrt(np.diag(normal))
        beta = scale * linalg.solve(scale[:, None] * normal * scale,
                                    scale * (weight ** 2 @ moment), assume_a='pos')
        residual = [x - w @ beta for w, x in zip(W, tau)]
        return beta, residual, normal

    beta, residual, _ = solve(np.ones(n))
    # weighted by each joint's residual: a light wrist's torque is not drowned by the shoulder's
    sigma = np.array([np.sqrt(np.mean(r ** 2)) for r in residual])
    weight = 1.0 / np.maximum(sigma, 1e-12 * sigma.max(initial=0.0) + 1e-300)
    beta, residual, normal = solve(weight)
    rms = np.array([np.sqrt(np.mean(r ** 2)) for r in residual])
    sigma2 = np.sum(weight ** 2 * rms ** 2 * [len(x) for x in tau]) / max(1, count - base.count)
    std = np.sqrt(sigma2 * np.diag(linalg.inv(normal)))
    # each joint's products over its torque's sum of squares: relative to its own torque
    energy = np.array([x @ x for x in tau])
    information = np.tensordot(1.0 / np.maximum(energy, 1e-300), gram, 1) / n
    return Estimate(base, beta, std, rms, count, max(s.cutoff for s in runs),
                    max(s.bandwidth for s in runs), information)

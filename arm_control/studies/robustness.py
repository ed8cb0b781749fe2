"""
A Monte-Carlo robustness study: N plants drawn around the arm, one controller, scored.

Each scenario's plant is the nominal one with the draws of `uncertainty.Study` set; the
controller and its model are the nominal ones (what it does not know is the mismatch). The N
scenarios run in chunks, each chunk one batch (`batches`), and each is scored as
joint_trajectory_controller scores a FollowJointTrajectory goal with the controller's
`constraints.*` (`score`), plus max |e| and the saturation share. What the study gives
(`summary`): the pass rate with its Wilson interval, the metrics' distributions, the worst
scenarios each with the `arm-control simulate` line that reproduces it, and the sensitivity of
the failures to each uncertain component: the Kolmogorov-Smirnov distance between its values
among the failed and among the passed scenarios (0: the failures do not depend on it; 1: it
separates them).

A diverging plant (a state that is not finite) is a failed scenario, with its parameters.
"""

import math
import shlex
import sys
import time

import numpy as np

from . import batches
from ..control import saturation
from ..sim import simulate

Z95 = 1.959963984540054     # the normal quantile of a two-sided 95 % interval
WORST = 5                   # scenarios the report lists
QUANTILES = (0.05, 0.5, 0.95)
CHUNK_MAX, CHUNK_BYTES = 256, 256 * 2 ** 20     # a batch's scenarios, and its run's memory


def wilson(passed, count, z=Z95):
    """
    Give the Wilson score interval of a pass rate.

    Parameters
    ----------
    passed : int
        Scenarios passed.
    count : int
        Scenarios run, > 0.
    z : float, optional
        The normal quantile (1.96: 95 %).

    Returns
    -------
    tuple of float
        (low, high), within [0, 1].

    Examples
    --------
    >>> [round(x, 4) for x in wilson(95, 100)]
    [0.8882, 0.9785]

    """
    p, z2 = passed / count, z * z
    centre = (p + z2 / (2 * count)) / (1 + z2 / count)
    half = z * math.sqrt(p * (1 - p) / count + z2 / (4 * count * count)) / (1 + z2 / count)
    return max(0.0, centre - half), min(1.0, centre + half)


def ks_distance(x, failed):
    """
    Give the Kolmogorov-Smirnov distance between x among the failed and among the others.

    Parameters
    ----------
    x : ndarray, shape (N,)
        A component's values.
    failed : ndarray of bool, shape (N,)
        Which scenarios failed.

    Returns
    -------
    float or None
        sup |F_failed - F_passed| in [0, 1]; None when all passed or all failed.

    Examples
    --------
    >>> ks_distance(np.array([1.0, 2.0, 3.0, 4.0]), np.array([False, False, True, True]))
    1.0

    """
    if failed.all() or not failed.any():
        return None
    grid = np.sort(x)
    a, b = np.sort(x[failed]), np.sort(x[~failed])
    cdf = [np.searchsorted(s, grid, side='right') / len(s) for s in (a, b)]
    return float(np.max(np.abs(cdf[0] - cdf[1])))


def score(run, end, constraints, limit):
    """
    Score each scenario of a batched run as a FollowJointTrajectory goal is judged.

    Path: before the reference's end, each joint's |e| within constraints.trajectory (0: none).
    Goal: from the end on, the first state with every |e| within constraints.goal and every
    |e'| within constraints.stopped_velocity_tolerance (0: none) must come within
    constraints.goal_time of the end (0: by the run's end). A state that is not finite fails.

    Parameters
    ----------
    run : simulate.Run
        A batched run, arrays (N, B, n).
    end : float
        The reference's last point (s): a trajectory's, 0 for a step, the run's last state for
        a sine (which has none).
    constraints : schema.Params
        The controller's parameters (`constraints.*`).
    limit : float or ndarray
        The torque limit, broadcast against a state's torques (the plant's `limit`).

    Returns
    -------
    dict
        Arrays of shape (B,): 'passed', 'failure' ('' or 'diverged', 'path', 'goal'),
        'max_abs_error' (rad, NaN if diverged), 'saturation' (the largest share of the run a
        joint's torque is at its limit), 'goal_after' (s after the end the goal was met, NaN if
        not).

    """
    c = constraints.constraints
    e, de = np.abs(run.e), np.abs(run.dq_d - run.dq)
    finite = np.isfinite(run.q).all((0, 2)) & np.isfinite(run.dq).all((0, 2))
    end = min(end, run.t[-1])
    path = np.asarray(c.trajectory, float)
    before = run.t < end
    path_bad = ((e[before] > path) & (path > 0)).any((0, 2))
    goal, stopped = np.asarray(c.goal, float), c.stopped_velocity_tolerance
    after = run.t >= end
    ok = (((e[after] <= goal) | (goal == 0)).all(-1)
          & ((de[after] <= stopped) | (stopped == 0)).all(-1))
    met = ok.any(0)
    t_goal = np.where(met, run.t[after][np.argmax(ok, 0)] - end, np.nan)
    in_time = met & ((c.goal_time == 0) | (t_goal <= c.goal_time + 1e-12))
    failure = np.where(~finite, 'diverged', np.where(path_bad, 'path', np.where(
        in_time, '', 'goal')))
    with np.errstate(invalid='ignore'):
        max_e = np.where(finite, e.max((0, 2)), np.nan)
        share = saturation.share(np.where(finite[:, None], run.tau, 0.0), limit).max(-1)
    return {'passed': failure == '', 'failure': failure, 'max_abs_error': max_e,
            'saturation': share, 'goal_after': t_goal}


def reference_end(reference, duration):
    """
    Give the time of the reference's last point: a trajectory's, 0 for a step, else the run's.

    Parameters
    ----------
    reference : builders.Built
        The reference's parameters and what they build.
    duration : float
        The run's length (s).

    Returns
    -------
    float
        The end (s).

    """
    kind = reference.p.kind
    if kind == 'step':
        return 0.0
    if kind in ('trajectory', 'waypoints'):
        return float(reference.points[0][-1])
    return float(duration)


def default_chunk(steps, n):
    """
    Give the scenarios of a batch: CHUNK_MAX, or fewer when their run exceeds CHUNK_BYTES.

    Numpy's per-call cost is shared by the batch, so larger is faster up to a few hundred
    scenarios; a run holds six series of (steps, B, n) floats.

    Parameters
    ----------
    steps : int
        Control steps per run.
    n : int
        Joint count.

    Returns
    -------
    int
        The chunk, >= 1.

    Examples
    --------
    >>> default_chunk(5000, 6), default_chunk(100000, 6)
    (186, 9)

    """
    return max(1, min(CHUNK_MAX, CHUNK_BYTES // (6 * 8 * steps * n)))


def run_chunk(plants, controller, reference, duration):
    """
    Run one chunk of scenarios as one batch and score it.

    A plain function of picklable arguments (`builders.Built` pickles as its parameters), so
    that a worker of a cluster runs it as this process does (`cluster`): what it gives
    depends on its arguments only, each scenario's noise on its own `sensor.seed`.

    Parameters
    ----------
    plants : list of schema.Params
        The chunk's scenarios' plant parameters.
    controller : builders.Built
        The controller (validated).
    reference : builders.Built
        The reference (validated).
    duration : float
        Each run's length (s).

    Returns
    -------
    dict
        `score`'s arrays over the chunk's scenarios.

    """
    plant = batches.batch_plant(plants)
    with np.errstate(all='ignore'):      # a diverging plant is scored, not reported
        run = simulate.simulate(plant, batches.batch_law(controller),
                                batches.batch_reference(plants, controller.p, reference),
                                duration, plants[0].rate_hz)
    return score(run, reference_end(reference, duration), controller.p, plant.limit)


def joined(parts):
    """
    Give the scores of the chunks, in order, as the scores of every scenario.

    Parameters
    ----------
    parts : list of dict
        `run_chunk`'s results, in the scenarios' order.

    Returns
    -------
    dict
        Each array concatenated.

    """
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def run_chunks(plants, controller, reference, duration, chunk=64, progress=None):
    """
    Run the scenarios in chunks of one batch each (`run_chunk`), in this process.

    Parameters
    ----------
    plants : list of schema.Params
        Each scenario's plant parameters.
    controller : builders.Built
        The controller (validated).
    reference : builders.Built
        The reference (validated).
    duration : float
        Each run's length (s).
    chunk : int, optional
        Scenarios per batch.
    progress : callable, optional
        progress(done, total) after each chunk.

    Returns
    -------
    dict
        `score`'s arrays over every scenario, in order.

    """
    parts = []
    for start in range(0, len(plants), chunk):
        parts.append(run_chunk(plants[start:start + chunk], controller, reference, duration))
        if progress:
            progress(min(start + chunk, len(plants)), len(plants))
    return joined(parts)


def stderr_progress():
    """
    Give a progress callback that prints 'robustness: done/total scenarios (s)' on stderr.

    Returns
    -------
    callable
        progress(done, total).

    """
    started = time.monotonic()

    def progress(done, total):
        print(f'robustness: {done}/{total} scenarios ({time.monotonic() - started:.0f} s)',
              file=sys.stderr, flush=True)
    return progress


def _value(x):
    """Give a parameter value as the command line writes it: YAML flow, every digit kept."""
    if isinstance(x, list):
        return '[' + ','.join(_value(v) for v in x) + ']'
    return repr(x)


def simulate_line(options, changes):
    """
    Give the `arm-control simulate` line that runs one scenario.

    Parameters
    ----------
    options : list of str
        The options the study was run with that simulate takes (--robot, --controller, ...).
    changes : dict
        The scenario's plant parameters ({dotted name: value}).

    Returns
    -------
    str
        The line, quoted for a POSIX shell.

    """
    sets = [f'--set={k}={_value(v)}' for k, v in changes.items()]
    return shlex.join(['arm-control', 'simulate', *options, *sets, '--json'])


def _stats(x):
    """Give the quantiles, mean and max of the finite values of x."""
    x = x[np.isfinite(x)]
    if not len(x):
        return None
    return {**{f'p{round(q * 100)}': float(np.quantile(x, q)) for q in QUANTILES},
            'mean': float(np.mean(x)), 'max': float(np.max(x))}


def summary(scores, draws, options, header):
    """
    Give the study's result: pass rate, metrics, worst scenarios, sensitivity.

    Parameters
    ----------
    scores : dict
        `run_chunks`' arrays.
    draws : uncertainty.Draws
        The scenarios drawn.
    options : list of str
        The simulate options of the study (`simulate_line`).
    header : dict
        What the study was (robot, controller, reference, samples, seed, ...), kept first.

    Returns
    -------
    dict
        JSON-ready: header, 'passed', 'pass_rate', 'pass_rate_ci95', 'failures' by kind,
        'metrics' (`_stats` of each), 'worst' (each: index, failure, metrics, parameters,
        'command'), 'sensitivity' (component, KS distance, and whether failures lean to
        'high' or 'low' values), sorted by distance.

    """
    count, passed = len(scores['passed']), int(scores['passed'].sum())
    failed = ~scores['passed']
    badness = np.where(np.isnan(scores['max_abs_error']), np.inf, scores['max_abs_error'])
    order = np.lexsort((np.arange(count), -badness, scores['passed']))[:WORST]
    worst = []
    for i in order.tolist():
        changes = draws.of(i)
        worst.append({'index': i, 'failure': str(scores['failure'][i]) or None,
                      **{k: _finite(scores[k][i]) for k in ('max_abs_error', 'saturation',
                                                            'goal_after')},
                      'parameters': changes, 'command': simulate_line(options, changes)})
    sensitivity = []
    for name, x in draws.columns.items():
        d = ks_distance(x, failed)
        lean = None if d is None else (
            'high' if np.median(x[failed]) > np.median(x[~failed]) else 'low')
        sensitivity.append({'component': name, 'ks_distance': d, 'failures_lean': lean})
    sensitivity.sort(key=lambda s: -1.0 if s['ks_distance'] is None else -s['ks_distance'])
    kinds = ('diverged', 'path', 'goal')
    return {**header, 'passed': passed, 'pass_rate': passed / count,
            'pass_rate_ci95': list(wilson(passed, count)),
            'failures': {k: int(np.sum(scores['failure'] == k)) for k in kinds},
            'metrics': {k: _stats(scores[k]) for k in ('max_abs_error', 'saturation',
                                                       'goal_after')},
            'worst': worst, 'sensitivity': sensitivity}


def _finite(x):
    """Give a float for JSON: None for NaN."""
    return None if np.isnan(x) else float(x)

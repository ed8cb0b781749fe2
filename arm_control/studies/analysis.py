"""Measure a run as the source's section 7 does (`simulate.Run`, offline or a bag)."""

import numpy as np

from ..control import saturation

METRICS = {   # key: (heading, unit)
    'max_abs_error': ('max |e|', 'rad'),
    'rms_error': ('RMS e', 'rad'),
    'steady_state_error': ('steady-state |e|', 'rad'),
    'settling_time': ('2% settling', 's'),
    'overshoot': ('overshoot', '%'),
    'saturation_fraction': ('saturated', 'fraction'),
    'max_abs_torque': ('max |tau|', 'N m'),
}


def settling_time(t, y, final, size, band=0.02):
    """
    Find the time from t[0] after which |y - final| stays within band |size|.

    y has time on its first axis; final and size broadcast against y[0], so one call serves a
    joint, or every joint of every scenario of a batch.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times (s).
    y : ndarray, shape (N, ...)
        The signal, e.g. a joint position (rad).
    final : float or ndarray, shape of y[0]
        The value y settles on (rad).
    size : float or ndarray, shape of y[0]
        The step's size (rad), the band's scale.
    band : float, optional
        Half-width of the band, a share of |size| (0.02: the 2 % band).

    Returns
    -------
    ndarray, shape of y[0]
        Settling time (s): 0 if y never leaves the band, NaN if the run ends outside it.

    """
    outside = np.abs(y - final) > band * np.abs(size)
    last = len(t) - 1 - np.argmax(outside[::-1], axis=0)       # the last sample outside
    settle = np.where(outside.any(axis=0), t[np.minimum(last + 1, len(t) - 1)] - t[0], 0.0)
    return np.where(outside[-1], np.nan, settle)


BAND = 0.02                     # the settling band, a share of the step
COUNT = 2 * np.pi / 2**16       # one count of a 16-bit encoder on a turn of the joint (rad)


def min_step(q, last=0.1):
    """
    Give the smallest step (rad) whose overshoot and settling a run can measure, per joint.

    A step is measured through its 2 % band, so the band must be wider than what the error can
    resolve: one encoder count, taken as a 16-bit encoder on a turn (2 pi / 2^16 = 9.6e-5 rad,
    so a step of at least 4.8e-3 rad, 1/1300 of a turn), and four times the noise of the
    measured q (the largest of thousands of Gaussian samples is about 4 sigma), so at least
    200 sigma. sigma is taken from successive differences over the `last` share of q (time on
    the first axis), where the arm has come to rest: std(q[k+1] - q[k]) / sqrt(2).

    Parameters
    ----------
    q : ndarray, shape (N, n)
        Joint positions (rad), time on the first axis.
    last : float, optional
        The share of q, at its end, the noise is taken from.

    Returns
    -------
    ndarray, shape (n,)
        The smallest measurable step per joint (rad).

    """
    tail = last_share(q, last)
    noise = np.std(np.diff(tail, axis=0), axis=0) / np.sqrt(2) if len(tail) > 1 else \
        np.zeros(q.shape[1])     # too short to tell: no noise
    return np.maximum(COUNT, 4 * noise) / BAND


def metrics(run, start=0.0, smallest=None):
    """
    Compute the per-joint metrics of `spin` over t >= start.

    max_abs_error, rms_error: of e = q_d - q. steady_state_error: mean |e| over the last 10 % of
    the window. saturation_fraction: share of steps with the applied torque at the limit.
    settling_time (2 % band, from the window's start) and overshoot (% of the step) apply when the
    reference is constant over the window, a step, of at least min_step (rad, `smallest` if
    given, else `min_step(q)`; it is in the result); they are None otherwise, and settling_time
    is None when the run ends outside the band.

    Parameters
    ----------
    run : simulate.Run
        A single run (`Run.scenario` takes one out of a batch).
    start : float, optional
        Start of the window measured (s).
    smallest : float, optional
        The smallest step (rad) settling and overshoot are measured on, > 0; None: `min_step`
        of the window's q.

    Returns
    -------
    dict of str to list
        Each of `METRICS`' keys and 'min_step' to a list with one value per joint (in the
        units `METRICS` gives; None where a metric does not apply).

    Raises
    ------
    ValueError
        If no sample is at or after `start`, or `smallest` is not > 0.

    Examples
    --------
    A first-order approach to a step of 1 rad on joint 1, q1 = 1 - exp(-10 t), joint 2 held
    at 0: q1 enters the 2 % band when exp(-10 t) = 0.02, at t = 0.39 s (the next sample is
    0.4 s); joint 2 has no step, so no settling time or overshoot.

    >>> from arm_control.sim.simulate import Run
    >>> t = np.arange(0.0, 1.0, 0.01)
    >>> q = np.stack([1 - np.exp(-10 * t), np.zeros_like(t)], axis=1)
    >>> q_d, zero = np.stack([np.ones_like(t), np.zeros_like(t)], axis=1), np.zeros_like(q)
    >>> run = Run(t=t, q=q, dq=zero, q_d=q_d, dq_d=zero, tau_command=zero, tau=zero,
    ...           tau_max=1.0)
    >>> m = metrics(run)
    >>> m['max_abs_error'], m['settling_time'], m['overshoot']
    ([1.0, 0.0], [0.4, None], [0.0, None])

    """
    w = run.t >= start
    if not w.any():
        raise ValueError(f'no samples at or after t = {start} s (the run ends at {run.t[-1]} s)')
    t, q, q_d, e, tau = run.t[w], run.q[w], run.q_d[w], run.e[w], run.tau[w]
    if smallest is not None and not smallest > 0:
        raise ValueError(f'the smallest step must be > 0 rad, got {smallest}')
    floor = min_step(q) if smallest is None else np.full(q.shape[1], float(smallest))
    out = {
        'max_abs_error': np.max(np.abs(e), axis=0).tolist(),
        'rms_error': np.sqrt(np.mean(e**2, axis=0)).tolist(),
        'steady_state_error': residual(e)[0].tolist(),
        'settling_time': [], 'overshoot': [],
        'saturation_fraction': saturation.share(tau, run.tau_max).tolist(),
        'max_abs_torque': np.max(np.abs(tau), axis=0).tolist(),
        'min_step': floor.tolist(),
    }
    for j in range(q.shape[1]):
        size = q_d[-1, j] - q[0, j]
        if np.ptp(q_d[:, j]) > 0 or not abs(size) >= floor[j]:
            out['settling_time'].append(None)
            out['overshoot'].append(None)
            continue
        settle = float(settling_time(t, q[:, j], q_d[-1, j], size, BAND))
        out['settling_time'].append(None if np.isnan(settle) else settle)
        out['overshoot'].append(float(max(0.0, np.max((q[:, j] - q_d[-1, j]) / size)) * 100))
    return out


def last_share(x, last=0.1):
    """
    Keep the rows of x in its `last` share, where a run has settled.

    Parameters
    ----------
    x : ndarray, shape (N, ...)
        A series, time on the first axis.
    last : float, optional
        The share of the rows kept, at the end.

    Returns
    -------
    ndarray
        The last rows of x.

    """
    return x[int((1 - last) * len(x)):]


def residual(e, last=0.1):
    """
    Measure the steady-state |e| and the oscillation per joint over the `last` share of e.

    The mean |e| and half the peak-to-peak of e, so that a residual error and a limit cycle
    read apart. The window must hold a whole cycle for the amplitude to be one.

    Parameters
    ----------
    e : ndarray, shape (N, ...)
        Tracking errors (rad), time on the first axis.
    last : float, optional
        The share of e, at its end, measured.

    Returns
    -------
    steady : ndarray, shape of e[0]
        Mean |e| over the window (rad).
    oscillation : ndarray, shape of e[0]
        Half the peak-to-peak of e over the window (rad).

    """
    tail = last_share(e, last)
    return np.mean(np.abs(tail), axis=0), 0.5 * np.ptp(tail, axis=0)


def table(results):
    """
    Format metrics as a plain-text table: one column per (run, joint).

    Parameters
    ----------
    results : dict of str to dict
        A run's name to its `metrics` dict.

    Returns
    -------
    str
        The table, one line per metric of `METRICS`.

    """
    heads = [f'{name} q{j + 1}' for name, m in results.items()
             for j in range(len(m['max_abs_error']))]
    cells = [[fmt(v) for m in results.values() for v in m[key]] for key in METRICS]
    rows = [f'{h} ({u})' for h, u in METRICS.values()]
    w0 = max(map(len, rows))
    wc = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(heads)]
    lines = [' | '.join([' ' * w0] + [h.rjust(w) for h, w in zip(heads, wc)])]
    lines.append('-+-'.join(['-' * w0] + ['-' * w for w in wc]))
    lines += [' | '.join([r.ljust(w0)] + [c.rjust(w) for c, w in zip(cs, wc)])
              for r, cs in zip(rows, cells)]
    return '\n'.join(lines)


def fmt(v):
    """
    Format a metric as the tables show it: 4 significant digits, - for None.

    Parameters
    ----------
    v : float or None
        The metric.

    Returns
    -------
    str
        Its text.

    """
    return '-' if v is None else f'{v:.4g}'

"""Plot runs as the source's Figures 6-11 do, on figures written as PNG files."""

import contextlib

import numpy as np

# Runs of samples a curve is thinned to (`envelope`): a few per pixel of the widest axis.
ENVELOPE_BINS = 1000


def plot(runs, path, title=None):
    """
    Write a figure of one or more runs (the source's Figures 6-11).

    It shows positions against the reference, tracking errors, and torques with the saturation
    limits. Up to three joints are columns (the rows: position, error, torque); an arm of more
    has a row per joint (the columns: position, error, torque), so that each plot stays wide
    enough to read, and its torque limits are drawn where a torque comes within half of them
    (else they are only named: a 6-DOF arm's wrists use a hundredth of theirs).

    Parameters
    ----------
    runs : dict of str to simulate.Run
        The runs by name (single runs of the same arm).
    path : str or path-like
        The PNG file written.
    title : str, optional
        The figure's title.

    """
    n = next(iter(runs.values())).q.shape[1]
    by_column = n <= 3
    with figure(path, *((3, n) if by_column else (n, 3)),
                (5.5 * n, 8) if by_column else (13, 2.1 * n + 1), title) as axes:
        _plot_runs(runs, axes, n, by_column)


def _plot_runs(runs, axes, n, by_column):
    """Draw `plot`'s curves, limits and labels on its axes."""
    def ax(kind, j):    # kind 0: position, 1: error, 2: torque
        return axes[kind, j] if by_column else axes[j, kind]

    for name, run in runs.items():
        label = f'{name} ' if len(runs) > 1 else ''
        for j in range(n):
            line, = ax(0, j).plot(*envelope(run.t, run.q[:, j]), label=f'{label}q{j + 1}')
            ax(0, j).plot(*envelope(run.t, run.q_d[:, j]), '--', color=line.get_color(),
                          alpha=0.6, label=f'{label}q_d{j + 1}')
            ax(1, j).plot(*envelope(run.t, run.e[:, j]), color=line.get_color(),
                          label=f'{label}e{j + 1}')
            ax(2, j).plot(*envelope(run.t, run.tau[:, j]), color=line.get_color(),
                          label=f'{label}tau{j + 1}')
    tau_max = np.max([np.broadcast_to(run.tau_max, (n,)) for run in runs.values()], axis=0)
    units = ('position (rad)', 'error q_d - q (rad)', 'torque (N m)')
    peak = np.max([np.max(np.abs(run.tau), axis=0) for run in runs.values()], axis=0)
    for j in range(n):
        if by_column or peak[j] >= tau_max[j] / 2:
            for limit in (-tau_max[j], tau_max[j]):
                ax(2, j).axhline(limit, color='k', ls=':', lw=1)
        if by_column:
            ax(0, j).set_title(f'joint {j + 1}')
            ax(2, j).set_xlabel('t (s)')
        else:
            for kind, unit in enumerate(units):
                ax(kind, j).set_ylabel(f'joint {j + 1}\n{unit}', fontsize=8)
            ax(2, j).set_ylabel(f'joint {j + 1}\ntorque (N m)\nlimit +-{tau_max[j]:g}',
                                fontsize=8)
    for kind, unit in enumerate(units):
        if by_column:
            ax(kind, 0).set_ylabel(unit)
        else:
            ax(kind, n - 1).set_xlabel('t (s)')
    for a in axes.ravel():
        a.legend(fontsize=7, loc='best')


def envelope(t, y, bins=ENVELOPE_BINS):
    """
    Thin a curve to what a plot of it shows: the first minimum and maximum of each bin.

    A run of 600 s at 1 kHz has 600,000 samples for an axis a few hundred pixels wide; its
    drawing, and the legend's search for the emptiest corner, take seconds per figure. The
    curve is cut into `bins` runs of consecutive samples and each keeps its extremes in time
    order, so every peak and the curve's outline stay where they were drawn.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Times (s).
    y : ndarray, shape (N,)
        The values.
    bins : int, optional
        The number of runs the curve is cut into; a curve of at most 2 bins samples is kept
        whole.

    Returns
    -------
    tuple of ndarray
        The samples kept: their times and values.

    """
    t, y = np.asarray(t), np.asarray(y)
    if len(y) <= 2 * bins:
        return t, y
    m = -(-len(y) // bins)                      # samples per run; the last one padded
    runs = np.pad(y, (0, bins * m - len(y)), mode='edge').reshape(bins, m)
    start = np.arange(bins) * m
    keep = np.unique(np.concatenate([start + np.argmin(runs, axis=1),
                                     start + np.argmax(runs, axis=1), [0, len(y) - 1]]))
    keep = keep[keep < len(y)]
    return t[keep], y[keep]


@contextlib.contextmanager
def figure(path, rows, columns, size, title=None, sharex=True, sharey=False):
    """
    Give the axes of a figure, written to `path` (PNG, 100 dpi) at the end of the block.

    The rows x columns axes share their x axes (or as `sharex`, `sharey` say) and are
    gridded. matplotlib is imported here, where a plot is made: it takes a second. The figure
    is laid out once (`tight_layout`) and drawn once: left with the layout engine that
    `tight_layout` leaves behind, `savefig` draws it twice (a dry run for the engine first), a
    fifth of a plot's time.

    Parameters
    ----------
    path : str or path-like
        The PNG file written.
    rows : int
        Rows of axes.
    columns : int
        Columns of axes.
    size : tuple of float
        The figure's (width, height) (inches).
    title : str, optional
        The figure's title.
    sharex, sharey : bool, optional
        Whether the axes share their x axes (the default) and their y axes.

    Yields
    ------
    ndarray of matplotlib.axes.Axes, shape (rows, columns)
        The axes to draw on.

    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot as plt
    fig, axes = plt.subplots(rows, columns, figsize=size, sharex=sharex, sharey=sharey,
                             squeeze=False)
    try:
        yield axes
        for a in axes.ravel():
            a.grid(True, alpha=0.3)
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        fig.set_layout_engine(None)
        fig.savefig(path, dpi=100)
    finally:
        plt.close(fig)


def plot_torques(t, measured, predicted, joints, path, title=None):
    """
    Write a figure of measured against predicted torque, a row per joint.

    The curves break where samples were left out (a gap in t).

    Parameters
    ----------
    t : ndarray, shape (N,)
        Times (s).
    measured, predicted : ndarray, shape (N, n)
        The torques (N m).
    joints : sequence of str
        The joints' names.
    path : str or path-like
        The PNG file written.
    title : str, optional
        The figure's title.

    """
    n = measured.shape[1]
    gaps = np.flatnonzero(np.diff(t) > 1.5 * np.min(np.diff(t))) + 1
    t, measured, predicted = (np.insert(np.asarray(x, float), gaps, np.nan, axis=0)
                              for x in (t, measured, predicted))
    with figure(path, n, 1, (10, 1.8 * n + 1), title) as axes:
        for j in range(n):
            a = axes[j, 0]
            a.plot(t, measured[:, j], label='measured', lw=1.2)
            a.plot(t, predicted[:, j], '--', label='predicted', lw=1.0)
            a.plot(t, measured[:, j] - predicted[:, j], label='difference', lw=0.8)
            a.set_ylabel(f'{joints[j]} (N m)')
        axes[0, 0].legend(loc='upper right', fontsize='small')
        axes[-1, 0].set_xlabel('t (s)')


def plot_parameters(labels, estimate, std, nominal, path, title=None):
    """
    Write a figure of the base parameters: each estimate against the URDF's, and how well known.

    Left, each estimate with +-3 standard deviations and the URDF's value, on a symmetric log
    axis (linear within about 1e-6 of the largest magnitude: the numerical zeros of a moment the
    URDF sets to 0 sit at 0). Right, the estimate's magnitude and its standard deviation on a
    log axis: where the deviation reaches the magnitude, the data do not tell the parameter
    from zero; a small relative deviation of a large one is a parameter the run identified.
    The units are each combination's own (kg, kg m, kg m^2, N m s/rad, N m).

    Parameters
    ----------
    labels : sequence of str
        The base parameters' combinations (`identify.base.BaseParameters.labels`).
    estimate, std : ndarray, shape (r,)
        Their estimate and its standard deviation.
    nominal : ndarray, shape (r,)
        Their values in the URDF the arm was identified with.
    path : str or path-like
        The PNG file written.
    title : str, optional
        The figure's title.

    """
    estimate, std, nominal = (np.asarray(x, float) for x in (estimate, std, nominal))
    y = np.arange(len(labels))[::-1]                    # the first at the top
    scale = max(np.abs(estimate).max(), np.abs(nominal).max(), np.finfo(float).tiny)
    with figure(path, 1, 2, (12, 0.26 * len(labels) + 1.6), title, sharex=False,
                sharey=True) as axes:
        values, known = axes[0]
        values.errorbar(estimate, y, xerr=3 * std, fmt='o', ms=4, capsize=2,
                        label='estimate +- 3 std')
        values.plot(nominal, y, 'x', color='C3', label='URDF')
        values.set_xscale('symlog', linthresh=10.0 ** np.floor(np.log10(1e-6 * scale)),
                          linscale=2.0)
        values.set_yticks(y, labels, fontsize=7)
        values.set_xlabel('value')
        values.legend(fontsize=7, loc='best')
        floor = 1e-16 * scale                           # a zero on the log axis
        known.plot(np.maximum(np.abs(estimate), floor), y, 'o', ms=4, label='|estimate|')
        known.plot(np.maximum(std, floor), y, '|', ms=9, mew=2, color='C1',
                   label='standard deviation')
        known.set_xscale('log')
        known.set_xlabel('magnitude')
        known.legend(fontsize=7, loc='best')

"""plots: a curve thinned to its extremes per bin keeps every peak and both ends; one draw."""

import numpy as np
import pytest

from arm_control.studies import plots


@pytest.mark.parametrize('n, bins', [(600_001, 1000), (20_000, 1000), (2_345, 1000), (7, 3)])
def test_an_envelope_keeps_each_bin_s_extremes_in_time_order(n, bins):
    t = np.arange(n) * 1e-3
    y = np.sin(7 * t) + 0.01 * np.random.default_rng(n).standard_normal(n)
    y[n // 3] = 5.0                                  # a one-sample spike
    kt, ky = plots.envelope(t, y, bins)
    assert len(kt) <= 2 * bins + 2 and np.all(np.diff(kt) > 0)
    assert (kt[0], kt[-1]) == (t[0], t[-1])
    assert np.array_equal(ky, y[np.searchsorted(t, kt)])        # samples, not averages
    assert ky.max() == 5.0 and ky.min() == y.min()
    m = -(-n // bins)                                # each bin's extremes are kept
    for a in range(0, n, m):
        inside = ky[(kt >= t[a]) & (kt <= t[min(a + m, n) - 1])]
        assert inside.max() == y[a:a + m].max() and inside.min() == y[a:a + m].min()


def test_a_curve_of_at_most_two_samples_a_bin_is_kept_whole():
    t, y = np.arange(2000.0), np.cos(np.arange(2000.0))
    kt, ky = plots.envelope(t, y, 1000)
    assert np.array_equal(kt, t) and np.array_equal(ky, y)


def test_a_figure_is_drawn_once_when_it_is_written(tmp_path, monkeypatch):
    """Draw the figure once when it is written: not a dry run for a layout engine, then again."""
    from matplotlib.figure import Figure
    draws, draw = [], Figure.draw
    monkeypatch.setattr(Figure, 'draw', lambda fig, renderer: draws.append(fig) or draw(
        fig, renderer))
    with plots.figure(tmp_path / 'one.png', 2, 2, (6, 4), 'title') as axes:
        axes[1, 1].plot([0, 1], [1, 0])
    assert len(draws) == 1
    assert (tmp_path / 'one.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_the_parameters_figure_shows_each_estimate_its_deviation_and_the_urdf_s_value(
        tmp_path, monkeypatch):
    """Each base parameter a row, the first at the top; a zero on the log axis at its floor."""
    from matplotlib.figure import Figure
    saved, savefig = [], Figure.savefig
    monkeypatch.setattr(Figure, 'savefig', lambda fig, *args, **kwargs: saved.append(fig) or
                        savefig(fig, *args, **kwargs))
    labels = ['link1.mx + 0.3 link2.m', 'link1.mz', 'joint1.b']
    plots.plot_parameters(labels, [0.42, -1e-14, 0.05], [1e-9, 2e-14, 0.0], [0.4, 0.0, 0.05],
                          tmp_path / 'parameters.png', 'title')
    fig, = saved
    values, known = fig.axes
    assert dict(zip(values.get_yticks(), (t.get_text() for t in values.get_yticklabels()))) \
        == {2: labels[0], 1: labels[1], 0: labels[2]}
    estimate, = values.containers
    np.testing.assert_array_equal(estimate.lines[0].get_xdata(), [0.42, -1e-14, 0.05])
    np.testing.assert_array_equal(estimate.lines[0].get_ydata(), [2, 1, 0])
    np.testing.assert_array_equal(values.lines[-1].get_xdata(), [0.4, 0.0, 0.05])   # the URDF
    magnitude, deviation = known.lines
    np.testing.assert_array_equal(magnitude.get_xdata(), [0.42, 1e-14, 0.05])
    np.testing.assert_allclose(deviation.get_xdata(), [1e-9, 2e-14, 0.42e-16])
    assert values.get_xscale() == 'symlog' and known.get_xscale() == 'log'
    assert (tmp_path / 'parameters.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'

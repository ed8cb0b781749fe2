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

"""studies.analysis: metrics of runs however short."""

import numpy as np
import pytest

from arm_control.cli import command_line
from arm_control.studies import analysis


@pytest.mark.parametrize('samples', [1, 2, 10, 19])
def test_min_step_of_a_run_too_short_to_take_its_noise_from_is_one_per_joint(samples):
    """Fewer than 20 samples leave one sample in the last 10 %: the floor is still per joint."""
    q = np.zeros((samples, 3))
    floor = analysis.min_step(q)
    assert floor.shape == (3,) and np.all(floor == analysis.COUNT / analysis.BAND)


def test_simulate_of_ten_samples_prints_its_metrics(capsys):
    """`simulate --duration 0.01` (10 steps of 1 ms) ended in an IndexError in metrics."""
    assert command_line.main(['simulate', '--duration', '0.01']) == 0
    assert 'max |e|' in capsys.readouterr().out

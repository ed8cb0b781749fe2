"""The excitation: rest to rest within the limits, better conditioned, the same for a seed."""

import numpy as np

from arm_control import robots
from arm_control.identify import base as bases
from arm_control.identify import excitation
from arm_control.identify.fourier import Fourier
from arm_control.messages.trajectory_file import trajectory_file
from arm_control.model.urdf import UrdfModel
from support import run_main


def test_the_series_starts_and_ends_at_rest_within_the_limits_better_conditioned():
    model = UrdfModel(robots.urdf('planar_3dof'))
    base, q0 = bases.base_parameters(model), np.array([0.5, 0.5, 0.5])
    lower, upper = robots.inner_limits(model)
    series, cond = excitation.design(model, base, q0, lower, upper, period=4.0, harmonics=3,
                                     seed=1, iterations=4)
    q, dq, ddq = series.sample([0.0, 4.0])
    assert np.allclose(q, q0, atol=1e-12) and np.allclose(dq, 0, atol=1e-12) and \
        np.allclose(ddq, 0, atol=1e-12)
    bounds = excitation.limits(model, lower, upper, q0)
    dense = np.linspace(0.0, 4.0, 2001)
    assert excitation.measure(model, base, series, dense, bounds)[1] == 0
    q, dq, _ = series.sample(dense)
    assert np.all((lower <= q) & (q <= upper)) and np.all(np.abs(dq) <= bounds[2])
    start = Fourier.from_free(q0, 0.5 * np.random.default_rng(1).uniform(-0.5, 0.5, 12)
                              * np.tile(bounds[2] / 3, 4), 3, 4.0)
    times = (np.arange(excitation.SAMPLES) + 0.5) * 4.0 / excitation.SAMPLES
    assert cond < excitation.measure(model, base, start, times, bounds)[0]


def test_excite_writes_a_trajectory_file_simulate_reads_the_same_for_the_same_seed(
        tmp_path, capsys):
    files = [tmp_path / f'{k}.yaml' for k in range(2)]
    for path, seed in zip(files, (0, 0)):
        code, out, err = run_main(['excite', '--out', str(path), '--period', '3',
                                   '--harmonics', '3', '--iterations', '2', '--seed',
                                   str(seed)], capsys)
        assert code == 0 and 'condition number' in out, err
    assert files[0].read_bytes() == files[1].read_bytes()
    msg = trajectory_file(files[0])
    assert msg.joint_names == ['joint1', 'joint2'] and len(msg.times) == 300
    assert np.allclose(msg.positions[-1], [0.0, 0.0], atol=1e-12)
    code, out, _ = run_main(['simulate', '--trajectory', str(files[0]), '--controller', 'ctc',
                             '--duration', '3'], capsys)
    assert code == 0 and 'ctc trajectory' in out

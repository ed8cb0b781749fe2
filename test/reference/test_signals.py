import numpy as np
import pytest

from arm_control.reference.sample import Sample
from arm_control.reference import signals
from arm_control.reference.signals import Sine, Step, sine_points
from arm_control.reference.trajectory import Trajectory

TIMES = np.array([0.5, 1.0, 1.7, 2.0, 3.2])
T0 = 1.5


def random_trajectory(degree, times=TIMES, start=None):
    """2-joint Trajectory with random waypoints, and the waypoints (None for fields not given)."""
    rng = np.random.default_rng(degree)
    m = len(times)
    positions = rng.uniform(-1, 1, (m, 2))
    velocities = rng.uniform(-1, 1, (m, 2)) if degree >= 3 else None
    accelerations = rng.uniform(-1, 1, (m, 2)) if degree == 5 else None
    traj = Trajectory(times, positions, velocities, accelerations, t0=T0, start=start)
    return traj, positions, velocities, accelerations


def polynomial_trajectory(degree):
    """Trajectory through a random polynomial of the given degree, and the polynomial."""
    rng = np.random.default_rng(degree)
    p = [np.polynomial.Polynomial(rng.uniform(-1, 1, degree + 1)) for _ in range(2)]
    fields = [np.stack([pj.deriv(d)(TIMES) for pj in p], axis=1) for d in range(degree // 2 + 1)]
    return Trajectory(TIMES, *fields, t0=T0), p


def assert_sample(sample, q, dq, ddq, **tol):
    for got, want in zip(sample, (q, dq, ddq)):
        np.testing.assert_allclose(got, want, **tol)


def test_step_before_and_after_t0():
    step = Step([0.3, -0.2], t0=1.0, initial=[0.0, 0.1])
    assert step.n == 2
    assert_sample(step.sample(0.5), [0.0, 0.1], [0, 0], [0, 0])
    assert_sample(step.sample(1.0), [0.3, -0.2], [0, 0], [0, 0])
    assert_sample(step.sample(5.0), [0.3, -0.2], [0, 0], [0, 0])


def test_step_without_initial_is_constant():
    step = Step([0.3, -0.2], t0=1.0)
    assert_sample(step.sample(0.0), [0.3, -0.2], [0, 0], [0, 0])


def test_step_sample_is_a_copy():
    step = Step([0.3, -0.2])
    step.sample(0.0).q[0] = 9.0
    np.testing.assert_array_equal(step.sample(0.0).q, [0.3, -0.2])


@pytest.mark.parametrize('reference', [
    Step([0.3, -0.2], t0=1.0, initial=[0.0, 0.1]), Step([[0.3, -0.2], [1.0, 2.0]], t0=0.5),
    Sine([0.5, 1.2], [1.0, 2.5], phase=[0.0, 0.4], offset=0.1),
    Sine([[0.5, 1.2], [1.0, 0.3], [2.0, 0.1]], 3.0, phase=0.2),
])
def test_sampling_many_times_at_once_gives_each_time_sampled_alone(reference):
    """
    Sample Step and Sine at an array of times as at each time alone, bit for bit.

    Times of shape (m, 1), or (m, 1, 1) for a batch: what `sample_run` relies on.
    """
    t = np.linspace(0.0, 7.0, 701)
    at_once = reference.sample(t.reshape((-1,) + (1,) * (1 + len(reference.batch_shape))))
    for k, t_k in enumerate(t.tolist()):
        for got, want in zip(at_once[:3], reference.sample(t_k)[:3]):
            np.testing.assert_array_equal(got[k], want)


def trajectories_of_every_kind():
    """Trajectories of each degree, with a start, an effort and of one point."""
    effort = np.random.default_rng(7).uniform(-2, 2, (len(TIMES), 2))
    start = Sample(np.array([0.2, -0.1]), np.array([0.5, 0.0]), np.array([0.0, 1.0]))
    return [random_trajectory(1)[0], random_trajectory(3)[0], random_trajectory(5)[0],
            random_trajectory(5, start=start)[0], random_trajectory(3, start=start)[0],
            Trajectory(TIMES, *random_trajectory(5)[1:], effort=effort),
            Trajectory([0.4], [[0.1, 0.2]], [[0.3, 0.4]], [[0.0, 1.0]], effort=[[1.0, 2.0]])]


@pytest.mark.parametrize('batch', [False, True])
def test_a_trajectory_sampled_at_many_times_at_once_gives_each_time_sampled_alone(batch):
    """
    Trajectory at an array of times, bit for bit what each time gives alone, effort included.

    Times before the start, on every point and the end, between them and after the end; of
    shape (m, 1), or (m, 1, 1) for a batch that shares the trajectory.
    """
    for traj in trajectories_of_every_kind():
        t = np.concatenate([np.linspace(-0.5, traj.end_time + 1.0, 333), T0 + TIMES,
                            [traj.end_time, T0, 0.0]])
        at_once = traj.sample(t.reshape((-1, 1, 1) if batch else (-1, 1)))
        assert at_once.q.shape == ((t.size, 1, 2) if batch else (t.size, 2))
        for k, t_k in enumerate(t.tolist()):
            for got, want in zip(at_once, traj.sample(t_k)):
                if want is None:
                    assert got is None
                else:
                    np.testing.assert_array_equal(got[k].reshape(-1), want, err_msg=f't={t_k}')


def test_times_not_in_a_column_are_refused_naming_the_shape():
    with pytest.raises(ValueError, match=r'shape \(m, 1\).*\(4,\)'):
        random_trajectory(5)[0].sample(np.arange(4.0))


def test_a_run_is_sampled_in_blocks_as_one_time_after_the_other(monkeypatch):
    """sample_run over more than one block: each Sample, q and dq as the times alone give."""
    monkeypatch.setattr(signals, 'BLOCK', 400)
    traj = trajectories_of_every_kind()[5]
    t = np.arange(1000) * (traj.end_time + 0.5) / 1000
    samples, q, dq = signals.sample_run(traj, t, (2,))
    for k, (got, t_k) in enumerate(zip(samples, t.tolist())):
        want = traj.sample(t_k)
        for x, y in zip(got, want):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(q[k], want.q)
        np.testing.assert_array_equal(dq[k], want.dq)
    assert k == t.size - 1


def test_step_rejects_wrong_initial_shape():
    with pytest.raises(ValueError, match='initial'):
        Step([0.3, -0.2], initial=[0.0])


@pytest.mark.parametrize('t', [0.0, 0.37, 2.9])
def test_sine_derivatives_match_finite_differences(t):
    sine = Sine([0.5, 1.2], [1.0, 2.5], phase=[0.0, 0.4], offset=0.1)
    eps = 1e-6
    before, after = sine.sample(t - eps), sine.sample(t + eps)
    now = sine.sample(t)
    np.testing.assert_allclose(now.dq, (after.q - before.q) / (2 * eps), atol=1e-8)
    np.testing.assert_allclose(now.ddq, (after.dq - before.dq) / (2 * eps), atol=1e-8)


def test_sine_value_and_broadcast():
    sine = Sine([0.5, 1.2], 2.0, offset=[0.1, -0.1])
    assert sine.n == 2
    want = np.array([0.5, 1.2]) * np.sin(0.6) + [0.1, -0.1]
    np.testing.assert_allclose(sine.sample(0.3).q, want)
    assert Sine(1.0, 1.0).n == 1


def test_sine_rejects_mismatched_lengths():
    with pytest.raises(ValueError, match='length'):
        Sine([1.0, 2.0], [1.0, 2.0, 3.0])


def test_sine_points_grid():
    times, q, dq, ddq = sine_points([0.5, 1.0], 1.0, duration=2.0, dt=0.1)
    assert times.shape == (21,) and q.shape == dq.shape == ddq.shape == (21, 2)
    np.testing.assert_allclose(np.diff(times), 0.1)
    assert times[0] == 0.0 and times[-1] == pytest.approx(2.0)


def test_quintic_sine_points_match_sine():
    args = ([0.5, 1.0], [1.0, 2 * np.pi * 0.5], [0.0, 0.3], [0.2, -0.1])
    traj = Trajectory(*sine_points(*args, duration=10.0, dt=0.01), t0=T0)
    sine = Sine(*args)
    for t in np.random.default_rng(0).uniform(0.0, 10.0, 200):
        got, want = traj.sample(T0 + t), sine.sample(t)
        np.testing.assert_allclose(got.q, want.q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(got.dq, want.dq, rtol=0, atol=1e-9)


@pytest.mark.parametrize('degree', [1, 3, 5])
def test_hold_first_point_before_start(degree):
    traj, positions, _, _ = random_trajectory(degree)
    for t in (T0 - 1.0, T0, T0 + TIMES[0] / 2):
        assert_sample(traj.sample(t), positions[0], np.zeros(2), np.zeros(2))


@pytest.mark.parametrize('degree', [1, 3, 5])
def test_exactly_on_a_point(degree):
    traj, positions, velocities, accelerations = random_trajectory(degree)
    for k, t_k in enumerate(TIMES):
        sample = traj.sample(T0 + t_k)
        np.testing.assert_array_equal(sample.q, positions[k])
        if velocities is not None:
            np.testing.assert_array_equal(sample.dq, velocities[k])
        if accelerations is not None:
            np.testing.assert_array_equal(sample.ddq, accelerations[k])


@pytest.mark.parametrize('degree', [1, 3, 5])
def test_hold_last_point_after_end(degree):
    traj, positions, _, _ = random_trajectory(degree)
    assert traj.end_time == T0 + TIMES[-1]
    for t in (traj.end_time + 1e-9, traj.end_time + 10.0):
        assert_sample(traj.sample(t), positions[-1], np.zeros(2), np.zeros(2))


def test_linear_between_points():
    traj, positions, _, _ = random_trajectory(1)
    assert traj.degree == 1
    for t in np.random.default_rng(0).uniform(TIMES[0], TIMES[-1], 50):
        k = np.searchsorted(TIMES, t) - 1
        slope = (positions[k + 1] - positions[k]) / (TIMES[k + 1] - TIMES[k])
        q = [np.interp(t, TIMES, positions[:, j]) for j in range(2)]
        assert_sample(traj.sample(T0 + t), q, slope, np.zeros(2), atol=1e-12)


@pytest.mark.parametrize('degree', [1, 3, 5])
def test_reproduces_polynomial_of_its_degree(degree):
    traj, p = polynomial_trajectory(degree)
    assert traj.degree == degree
    ts = np.concatenate((np.random.default_rng(0).uniform(TIMES[0], TIMES[-1], 50), TIMES[:-1]))
    for t in ts:
        want = [[pj.deriv(d)(t) for pj in p] for d in range(3)]
        assert_sample(traj.sample(T0 + t), *want, atol=1e-9)


@pytest.mark.parametrize('degree, continuous', [(3, 2), (5, 3)])
def test_continuity_at_segment_boundaries(degree, continuous):
    traj, *_ = random_trajectory(degree)
    eps = 1e-10
    for t_k in TIMES[1:-1]:
        left, right = traj.sample(T0 + t_k - eps), traj.sample(T0 + t_k + eps)
        for d in range(continuous):
            np.testing.assert_allclose(left[d], right[d], rtol=0, atol=1e-6)


def test_cubic_acceleration_jumps_at_boundaries():
    traj, *_ = random_trajectory(3)
    left, right = traj.sample(T0 + TIMES[1] - 1e-9), traj.sample(T0 + TIMES[1] + 1e-9)
    assert np.max(np.abs(left.ddq - right.ddq)) > 1e-3


@pytest.mark.parametrize('degree', [3, 5])
def test_start_state_interpolated_to_first_point(degree):
    start = Sample(np.array([0.2, -0.3]), np.array([0.5, 0.1]), np.array([-0.4, 0.7]))
    traj, *_ = random_trajectory(degree, start=start)
    at_t0 = traj.sample(T0)
    np.testing.assert_array_equal(at_t0.q, start.q)
    np.testing.assert_array_equal(at_t0.dq, start.dq)
    if degree == 5:
        np.testing.assert_array_equal(at_t0.ddq, start.ddq)
    assert_sample(traj.sample(T0 - 0.1), start.q, np.zeros(2), np.zeros(2))
    eps = 1e-9
    left, right = traj.sample(T0 + TIMES[0] - eps), traj.sample(T0 + TIMES[0])
    for d in range(degree // 2 + 1):
        np.testing.assert_allclose(left[d], right[d], rtol=0, atol=1e-6)


def test_linear_start_uses_only_position():
    start = Sample(np.array([0.2, -0.3]), np.array([5.0, 5.0]), np.array([5.0, 5.0]))
    traj, positions, _, _ = random_trajectory(1, start=start)
    slope = (positions[0] - start.q) / TIMES[0]
    assert_sample(traj.sample(T0), start.q, slope, np.zeros(2))
    assert_sample(traj.sample(T0 + TIMES[0] / 4), start.q + slope * TIMES[0] / 4, slope,
                  np.zeros(2))


def test_start_ignored_when_first_point_is_at_t0():
    start = Sample(np.array([0.2, -0.3]), np.zeros(2), np.zeros(2))
    traj, positions, velocities, _ = random_trajectory(3, times=TIMES - TIMES[0], start=start)
    sample = traj.sample(T0)
    np.testing.assert_array_equal(sample.q, positions[0])
    np.testing.assert_array_equal(sample.dq, velocities[0])


def test_single_point():
    traj = Trajectory([1.0], [[0.4, 0.5]], [[0.1, 0.2]])
    assert traj.end_time == 1.0
    assert_sample(traj.sample(0.5), [0.4, 0.5], [0, 0], [0, 0])
    assert_sample(traj.sample(1.0), [0.4, 0.5], [0.1, 0.2], [0, 0])
    assert_sample(traj.sample(2.0), [0.4, 0.5], [0, 0], [0, 0])


def test_rejects_start_of_wrong_shape():
    start = Sample(np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match='start.q'):
        random_trajectory(1, start=start)


GOOD = dict(times=[0.0, 1.0, 2.0], positions=np.zeros((3, 2)), velocities=np.zeros((3, 2)),
            accelerations=np.zeros((3, 2)))


@pytest.mark.parametrize('change, match', [
    (dict(times=[0.0, 1.0, 1.0]), r'times\[2\] = 1.0 is not greater'),
    (dict(times=[0.0, 2.0, 1.0]), r'times\[2\] = 1.0 is not greater'),
    (dict(times=[-0.5, 1.0, 2.0]), r'times\[0\] = -0.5 is negative'),
    (dict(times=[0.0, np.nan, 2.0]), r'times\[1\] = nan is not finite'),
    (dict(times=[0.0, 1.0, np.inf]), r'times\[2\] = inf is not finite'),
    (dict(times=[]), 'non-empty'),
    (dict(times=[[0.0, 1.0, 2.0]]), 'non-empty 1-D'),
    (dict(positions=np.zeros((4, 2))), 'positions has 4 rows but times has 3 points'),
    (dict(positions=np.zeros(3)), 'positions must be 2-D'),
    (dict(positions=[[0, 0], [0, np.nan], [0, 0]]), r'positions\[1, 1\] is not finite'),
    (dict(velocities=np.zeros((3, 3))), 'velocities has 3 columns but positions has 2'),
    (dict(velocities=np.zeros((2, 2))), 'velocities has 2 rows'),
    (dict(velocities=np.full((3, 2), np.inf)), r'velocities\[0, 0\] is not finite'),
    (dict(accelerations=np.zeros((3, 1))), 'accelerations has 1 columns'),
    (dict(accelerations=np.full((3, 2), np.nan)), r'accelerations\[0, 0\] is not finite'),
    (dict(velocities=None), 'accelerations given without velocities'),
    (dict(t0=np.nan), 't0 must be finite'),
])
def test_trajectory_rejects_bad_input(change, match):
    with pytest.raises(ValueError, match=match):
        Trajectory(**{**GOOD, **change})

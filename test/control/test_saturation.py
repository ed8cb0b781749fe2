"""The command limit: clipping, and the share of a run at the limit."""

import numpy as np

from arm_control.control import saturation


def test_clip_equals_numpy_clip_bit_for_bit():
    x = np.random.default_rng(1).normal(size=(50, 3)) * 2
    low, high = -np.array([1.0, 0.5, 2.0]), np.array([1.0, 0.5, 2.0])
    assert np.array_equal(saturation.clip(x, low, high), np.clip(x, low, high))


def test_share_counts_torques_at_the_limit_within_rounding():
    tau = np.array([[1.18, 0.0], [-1.18 * (1 - 1e-12), 0.5], [1.0, -0.5], [0.0, 0.5]])
    assert saturation.share(tau, 1.18).tolist() == [0.5, 0.0]
    assert saturation.share(tau, np.array([1.18, 0.5])).tolist() == [0.5, 0.75]

"""convert: the loop's messages, built once and filled in again, equal ones built afresh."""

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from arm_control.nodes import convert
from arm_control.reference.sample import Sample

JOINTS = ['joint1', 'joint2']


@pytest.mark.parametrize('effort', [None, np.array([0.5, -0.25])])
def test_the_reference_holds_the_sample_at_0_s_and_fills_in_again_as_new(effort):
    """~/reference: one point at 0 s with q_d, q_d', q_d'' and the effort; a reused one too."""
    first = Sample(np.array([0.1, 0.2]), np.array([1.0, 2.0]), np.array([-1.0, 3.0]), effort)
    second = Sample(np.array([0.3, -0.4]), np.array([0.0, 5.0]), np.array([7.0, 8.0]))
    msg = convert.reference(JOINTS, 1_500_000_000, first)
    assert list(msg.joint_names) == JOINTS and len(msg.points) == 1
    point = msg.points[0]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 500_000_000)
    assert (point.time_from_start.sec, point.time_from_start.nanosec) == (0, 0)
    assert list(point.positions) == [0.1, 0.2] and list(point.velocities) == [1.0, 2.0]
    assert list(point.accelerations) == [-1.0, 3.0]
    assert list(point.effort) == ([] if effort is None else [0.5, -0.25])
    again = convert.reference(JOINTS, 2_000_000_001, second, msg)
    assert again is msg
    assert serialize_message(again) == serialize_message(
        convert.reference(JOINTS, 2_000_000_001, second))

"""
cdr: a JointTrajectory, a JointState and a Float64MultiArray read from bytes as rclpy reads them.

Any other bytes are refused with a ValueError.
"""

import numpy as np
import pytest
from builtin_interfaces.msg import Duration
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.messages import cdr

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@st.composite
def uniform_trajectories(draw):
    """Trajectories as a controller takes them: every point with the same field lengths."""
    n = draw(st.integers(0, 7))
    m = draw(st.integers(0, 40))
    given_fields = {f: draw(st.booleans()) for f in cdr.FIELDS}
    names = draw(st.lists(st.text(max_size=12), min_size=n, max_size=n))
    # each field's values for all points at once: drawn whole, a few of them element by element
    values = {f: draw(arrays(np.float64, (m, n), elements=finite)) if given_fields[f] else None
              for f in cdr.FIELDS}
    points = [JointTrajectoryPoint(
        **{f: [] if v is None else v[k].tolist() for f, v in values.items()},
        time_from_start=Duration(sec=draw(st.integers(-2**31, 2**31 - 1)),
                                 nanosec=draw(st.integers(0, 2**32 - 1)))) for k in range(m)]
    msg = JointTrajectory(joint_names=names, points=points)
    msg.header.frame_id = draw(st.text(max_size=9))
    msg.header.stamp.sec = draw(st.integers(-2**31, 2**31 - 1))
    msg.header.stamp.nanosec = draw(st.integers(0, 2**32 - 1))
    return msg


def ns(d):
    return d.sec * 1_000_000_000 + d.nanosec


def damaged(msg, cuts, length):
    """Serialize msg, overwrite it with each (offset, bytes) of cuts and cut it to length."""
    data = bytearray(serialize_message(msg))
    for at, junk in cuts:
        at %= len(data)
        data[at:at + len(junk)] = junk
    return bytes(data[:length])


@settings(max_examples=300, deadline=None)
@given(msg=uniform_trajectories())
def test_reads_what_rclpy_serializes(msg):
    """Every field equals rclpy's own deserialization of the same bytes."""
    data = serialize_message(msg)
    got, want = cdr.read_joint_trajectory(data), deserialize_message(data, JointTrajectory)
    assert got.stamp_ns == ns(want.header.stamp)
    assert got.joint_names == list(want.joint_names)
    assert np.array_equal(got.times, np.array([ns(p.time_from_start) for p in want.points]) * 1e-9)
    for field in cdr.FIELDS:
        rows = [list(getattr(p, field)) for p in want.points]
        if not rows or not rows[0]:
            assert getattr(got, field) is None
        else:
            assert np.array_equal(getattr(got, field), np.array(rows))


@pytest.mark.parametrize('k', [1, 2, 5])
def test_points_of_other_lengths_are_refused_naming_the_point(k):
    """A point whose velocities differ in number from point 0's: refused, naming the point."""
    points = [JointTrajectoryPoint(positions=[0.0, 1.0], velocities=[0.0, 0.0],
                                   time_from_start=Duration(sec=j)) for j in range(6)]
    points[k].velocities = [0.0]
    with pytest.raises(ValueError, match=f'velocities like point 0, point {k} '):
        cdr.read_joint_trajectory(serialize_message(JointTrajectory(points=points)))


def test_more_points_than_the_limit_are_refused_before_reading_them():
    msg = JointTrajectory(points=[JointTrajectoryPoint(positions=[0.0])] * 11)
    with pytest.raises(ValueError, match='11 points, more than 10'):
        cdr.read_joint_trajectory(serialize_message(msg), max_points=10)
    assert cdr.read_joint_trajectory(serialize_message(msg), max_points=11).times.size == 11


def test_big_endian_bytes_are_read():
    """A big-endian peer's message: the header says so and the values come out the same."""
    data = bytes([0, 0, 0, 0]) + (1).to_bytes(4, 'big') + (7).to_bytes(4, 'big') + \
        (1).to_bytes(4, 'big') + b'\0' + b'\0' * 3 + (1).to_bytes(4, 'big') + \
        (2).to_bytes(4, 'big') + b'a\0' + b'\0' * 2 + (1).to_bytes(4, 'big') + \
        (1).to_bytes(4, 'big') + b'\0' * 4 + np.array([2.5], '>f8').tobytes() + \
        (0).to_bytes(4, 'big') * 3 + (3).to_bytes(4, 'big') + (0).to_bytes(4, 'big')
    msg = cdr.read_joint_trajectory(data)
    assert msg.stamp_ns == 1_000_000_007 and msg.joint_names == ['a']
    assert msg.positions.tolist() == [[2.5]] and msg.times.tolist() == [3.0]
    assert msg.velocities is None


@settings(max_examples=500, deadline=None)
@given(msg=uniform_trajectories(), cuts=st.lists(st.tuples(st.integers(0, 10**5),
                                                           st.binary(min_size=1, max_size=8)),
                                                 max_size=4), length=st.integers(0, 10**5))
def test_any_bytes_give_a_trajectory_or_a_value_error(msg, cuts, length):
    """Overwritten and cut-short bytes: a ValueError or a well-formed result, nothing else."""
    try:
        got = cdr.read_joint_trajectory(damaged(msg, cuts, length))
    except ValueError:
        return
    m = got.times.size
    for field in cdr.FIELDS:
        values = getattr(got, field)
        assert values is None or (values.ndim == 2 and values.shape[0] == m)


@st.composite
def joint_states(draw):
    """Any JointState: names and fields of any lengths, each its own."""
    values = st.lists(finite, max_size=9)
    msg = JointState(name=draw(st.lists(st.text(max_size=12), max_size=9)),
                     position=draw(values), velocity=draw(values), effort=draw(values))
    msg.header.frame_id = draw(st.text(max_size=9))
    msg.header.stamp.sec = draw(st.integers(-2**31, 2**31 - 1))
    msg.header.stamp.nanosec = draw(st.integers(0, 2**32 - 1))
    return msg


@st.composite
def multi_arrays(draw):
    """Any Float64MultiArray: labelled dimensions and data of any lengths."""
    dims = [MultiArrayDimension(label=draw(st.text(max_size=30)), size=draw(st.integers(
        0, 2**32 - 1)), stride=draw(st.integers(0, 2**32 - 1))) for _ in range(draw(
            st.integers(0, 3)))]
    return Float64MultiArray(layout=MultiArrayLayout(dim=dims, data_offset=draw(
        st.integers(0, 2**32 - 1))), data=draw(st.lists(finite, max_size=9)))


@settings(max_examples=300, deadline=None)
@given(msg=joint_states())
def test_a_joint_state_reads_as_rclpy_deserializes_it(msg):
    """Stamp, names and the three fields, whatever their lengths."""
    data = serialize_message(msg)
    got, want = cdr.read_joint_state(data), deserialize_message(data, JointState)
    assert got.stamp_ns == ns(want.header.stamp) and got.name == list(want.name)
    for field in ('position', 'velocity', 'effort'):
        assert np.array_equal(getattr(got, field), np.array(getattr(want, field), float))


@settings(max_examples=300, deadline=None)
@given(msg=multi_arrays())
def test_a_command_reads_as_rclpy_deserializes_it(msg):
    """The dimensions' labels and the data."""
    data = serialize_message(msg)
    got, want = cdr.read_float64_multi_array(data), deserialize_message(data, Float64MultiArray)
    assert got.labels == [d.label for d in want.layout.dim]
    assert np.array_equal(got.data, np.array(want.data, float))


@settings(max_examples=500, deadline=None)
@given(msg=st.one_of(joint_states(), multi_arrays()),
       cuts=st.lists(st.tuples(st.integers(0, 10**4), st.binary(min_size=1, max_size=8)),
                     max_size=4), length=st.integers(0, 10**4))
def test_any_bytes_give_a_state_or_command_or_a_value_error(msg, cuts, length):
    """Overwritten and cut-short bytes of either: a ValueError or well-formed fields."""
    read = cdr.read_joint_state if isinstance(msg, JointState) else cdr.read_float64_multi_array
    try:
        got = read(damaged(msg, cuts, length))
    except ValueError:
        return
    names = got.name if isinstance(msg, JointState) else got.labels
    assert all(isinstance(x, str) for x in names)
    arrays_read = (got.position, got.velocity, got.effort) if isinstance(msg, JointState) else \
        (got.data,)
    assert all(a.dtype == np.float64 and a.ndim == 1 for a in arrays_read)

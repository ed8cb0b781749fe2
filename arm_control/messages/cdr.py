"""
The loop's messages read from their serialized form (CDR), as DDS delivers them.

A JointTrajectory, a JointState and a Float64MultiArray (the effort commands). rclpy turns a
JointTrajectory into one Python object per point, about 10 us each: a 10,000-point message
held the controller's callback for 0.1 s. Read here, the points become numpy arrays in one
pass over the bytes, whatever their number: every point of a trajectory has the same field
lengths (or it is refused), so from the second point on the points lie at a fixed stride and
numpy reads them all at once. The loop's states and commands are read here too, in about half
of rclpy's time for a state and a third for a command, without a Python message object. The
same bytes are what a rosbag2 bag stores, so `arm-control analyze` reads recorded trajectories
with the same code.

The layout (OMG XCDR1, which rmw_fastrtps writes): a 4-byte encapsulation header (little- or
big-endian), then each field aligned to its own size counted from the end of that header; a
string is a uint32 length (with its NUL) and its bytes, a sequence a uint32 count and its
elements, a Time or Duration an int32 and a uint32.
"""

import struct
from typing import NamedTuple

import numpy as np

from ..reference.sample import MAX_POINTS

FIELDS = ('positions', 'velocities', 'accelerations', 'effort')


class JointTrajectory(NamedTuple):
    """
    What a JointTrajectory holds: each field an array (points x values), or None if empty.

    Parameters
    ----------
    stamp_ns : int
        The header's stamp (ns).
    joint_names : list of str
        The joints, in the order of the values.
    times : ndarray, shape (m,)
        time_from_start of each point (s).
    positions : ndarray, shape (m, n) or None
        Positions (rad, or m).
    velocities : ndarray, shape (m, n) or None
        Velocities (rad/s, or m/s).
    accelerations : ndarray, shape (m, n) or None
        Accelerations (rad/s^2, or m/s^2).
    effort : ndarray, shape (m, n) or None
        Efforts (N m, or N).

    """

    stamp_ns: int
    joint_names: list
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    effort: np.ndarray


class JointState(NamedTuple):
    """
    What a sensor_msgs/JointState holds, its fields named as the message's.

    Parameters
    ----------
    stamp_ns : int
        The header's stamp (ns).
    name : list of str
        The joints.
    position, velocity, effort : ndarray, shape (k,)
        Each field's values, as many as the message gave (rad or m, rad/s or m/s, N m or N).

    """

    stamp_ns: int
    name: list
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class Float64MultiArray(NamedTuple):
    """
    What a std_msgs/Float64MultiArray holds: its dimensions' labels and its data.

    Parameters
    ----------
    labels : list of str
        The label of each dimension of its layout (size, stride and data_offset not kept).
    data : ndarray, shape (k,)
        The values.

    """

    labels: list
    data: np.ndarray


# by byte order: a uint32, a Time (int32 sec, uint32 nanosec), float64 values
_FORMATS = {order: (struct.Struct(order + 'I'), struct.Struct(order + 'iI'),
                    np.dtype(order + 'f8')) for order in '<>'}


class _Reader:
    """Bounds-checked reads at an offset that moves on; every fault is a ValueError."""

    def __init__(self, data):
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise ValueError('not a CDR message (no encapsulation header)')
        self.data, self.pos = memoryview(data)[4:], 0
        self.size = len(self.data)
        self.order = '<' if data[1] == 1 else '>'
        self.u4, self.time, self.f8 = _FORMATS[self.order]

    def align(self, size):
        self.pos += -self.pos % size

    def take(self, size):
        start = self.pos
        if start + size > self.size:
            raise ValueError(f'message ends at byte {self.size}, inside a field')
        self.pos = start + size
        return start

    def uint32(self):
        start = self.pos + -self.pos % 4
        if start + 4 > self.size:
            raise ValueError(f'message ends at byte {self.size}, inside a field')
        self.pos = start + 4
        return self.u4.unpack_from(self.data, start)[0]

    def time_ns(self):
        self.align(4)
        sec, nanosec = self.time.unpack_from(self.data, self.take(8))
        return sec * 1_000_000_000 + nanosec

    def string(self):
        size = self.uint32()
        start = self.take(size)
        if size == 0 or self.data[self.pos - 1] != 0:
            raise ValueError('a string is not NUL-terminated')
        try:
            return str(self.data[start:self.pos - 1], 'utf-8')
        except UnicodeDecodeError:
            raise ValueError('a string is not UTF-8') from None

    def count(self, what, limit):
        k = self.uint32()
        if k > limit:
            raise ValueError(f'{k} {what}, more than {limit}')
        return k

    def doubles(self, k):
        self.align(8) if k else None
        return np.frombuffer(self.data, self.f8, k, self.take(8 * k))


def _header_and_names(r):
    """Read a std_msgs/Header and the joint names after it: (stamp in ns, names)."""
    stamp_ns = r.time_ns()
    r.string()                                          # frame_id: not used
    return stamp_ns, [r.string() for _ in range(r.count('joint names', len(r.data) // 5))]


def _point(r):
    """
    Read one point, leaving r after it.

    Returns its field lengths, its values (each field's array, then time_from_start in ns) and
    its layout: where, from the point's start, each field's count and data lie, and where
    time_from_start lies.
    """
    start, lengths, values, layout = r.pos, [], [], []
    for _ in FIELDS:
        k = r.count('values in a point field', len(r.data) // 8)
        at = r.pos - 4
        values.append(r.doubles(k))
        lengths.append(k)
        layout.append((at - start, r.pos - 8 * k - start))
    values.append(r.time_ns())
    layout.append(r.pos - 8 - start)
    return tuple(lengths), values, layout


def read_joint_trajectory(data, max_points=MAX_POINTS):
    """
    Read a serialized trajectory_msgs/JointTrajectory.

    Parameters
    ----------
    data : bytes
        The message as DDS delivers it or a bag stores it (with its 4-byte header).
    max_points : int, optional
        The most points taken; a message with more is refused before reading them.

    Returns
    -------
    JointTrajectory
        Its fields as arrays of shape (points, values) in message order.

    Raises
    ------
    ValueError
        Bytes that are not such a message, more than `max_points` points, or points whose
        fields differ in length (the message names the first that differs).

    """
    r = _Reader(data)
    stamp_ns, names = _header_and_names(r)
    m = r.count('points', max_points)
    if m == 0:
        return JointTrajectory(stamp_ns, names, np.zeros(0), *[None] * len(FIELDS))
    # Point 0 is read alone: its start may differ from the others' by 4 bytes modulo 8. From
    # point 1 on, equal field lengths give the same layout at a fixed stride.
    lengths, first, _ = _point(r)
    columns = [[x] for x in first]
    if m > 1:
        start = r.pos
        others, second, layout = _point(r)
        if others != lengths:
            name, a, b = next(x for x in zip(FIELDS, lengths, others) if x[1] != x[2])
            raise ValueError(f'every point needs {a} {name} like point 0, point 1 has {b}')
        for column, values in zip(columns, _at_stride(r, start, r.pos - start, m - 1, lengths,
                                                      layout)):
            column.append(values)
    fields = [np.vstack(columns[i]) if lengths[i] else None for i in range(len(FIELDS))]
    times = np.concatenate([np.atleast_1d(x) for x in columns[-1]]) * 1e-9
    return JointTrajectory(stamp_ns, names, times, *fields)


def read_joint_state(data):
    """
    Read a serialized sensor_msgs/JointState.

    Parameters
    ----------
    data : bytes
        The message as DDS delivers it or a bag stores it (with its 4-byte header).

    Returns
    -------
    JointState
        Its stamp, names and fields (the fields' lengths not checked: `JointOrder` does).

    Raises
    ------
    ValueError
        Bytes that are not such a message.

    """
    r = _Reader(data)
    stamp_ns, names = _header_and_names(r)
    fields = [r.doubles(r.count('values', len(r.data) // 8)) for _ in range(3)]
    return JointState(stamp_ns, names, *fields)


def read_float64_multi_array(data):
    """
    Read a serialized std_msgs/Float64MultiArray.

    Parameters
    ----------
    data : bytes
        The message as DDS delivers it or a bag stores it (with its 4-byte header).

    Returns
    -------
    Float64MultiArray
        Its dimensions' labels and its data.

    Raises
    ------
    ValueError
        Bytes that are not such a message.

    """
    r = _Reader(data)
    labels = []
    for _ in range(r.count('dimensions', len(r.data) // 13)):
        labels.append(r.string())
        r.uint32(), r.uint32()                          # size, stride: not used
    r.uint32()                                          # data_offset: not used
    return Float64MultiArray(labels, r.doubles(r.count('values', len(r.data) // 8)))


def _at_stride(r, start, stride, count, lengths, layout):
    """
    Read each field of `count` points at a fixed stride, one numpy read per field.

    The points from `start` on, `stride` bytes apart and laid out as `layout`: each field as an
    array (count, length), and their times_from_start in ns, after a check that every point has
    the field lengths of the first.
    """
    if start + stride * count > len(r.data):
        raise ValueError(f'message ends at byte {len(r.data)}, inside a point')
    block = np.frombuffer(r.data, np.uint8, stride * count, start).reshape(count, stride)

    def column(at, size, dtype):
        return block[:, at:at + size].copy().view(r.order + dtype)

    counts = np.stack([column(at, 4, 'u4')[:, 0] for at, _ in layout[:-1]], axis=1)
    bad = np.flatnonzero((counts != lengths).any(axis=1))
    if bad.size:        # the first point that differs; the points after it are misread
        i = int(np.argmax(counts[bad[0]] != lengths))
        raise ValueError(f'every point needs {lengths[i]} {FIELDS[i]} like point 0, point '
                         f'{bad[0] + 1} has {counts[bad[0], i]}')
    out = [column(data_at, 8 * k, 'f8') for k, (_, data_at) in zip(lengths, layout)]
    sec, nanosec = column(layout[-1], 4, 'i4')[:, 0], column(layout[-1] + 4, 4, 'u4')[:, 0]
    out.append(sec.astype(np.int64) * 1_000_000_000 + nanosec)
    return out

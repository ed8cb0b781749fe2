"""Messages to and from the core's arrays; no control or physics here."""

import math

import numpy as np
from builtin_interfaces.msg import Duration, Time
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint


def ns(stamp):
    """Nanoseconds of a builtin_interfaces Time or Duration."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def time_msg(t_ns):
    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def finite(a):
    """Whether every value of the array is finite (math on a joint vector: faster than numpy)."""
    return all(map(math.isfinite, a.tolist()))


def set_time(stamp, t_ns):
    """Set a builtin_interfaces Time in place (cheaper than a new one, in the loop)."""
    stamp.sec, stamp.nanosec = divmod(t_ns, 1_000_000_000)


ANSWERS = 'answers_stamp_ns='

# The loop's publishers keep their last 1000 messages: in lockstep the loop runs at a few
# thousand steps per second, and a subscriber outside it (a recorder) that falls more than the
# history behind loses messages. 10, the usual depth, is 5 ms of slack there; 1000 is 0.5 s.
PUBLISHED = QoSProfile(depth=1000)


def publisher(node, msg_type, topic):
    """
    A publisher of the loop: PUBLISHED, and without rclpy's default QoS-event handlers. Each
    handler is a waitable the executor handles at every wake-up, in Python; an incompatible
    subscriber is still reported, by that subscriber's own handler.
    """
    return node.create_publisher(msg_type, topic, PUBLISHED,
                                 event_callbacks=PublisherEventCallbacks(
                                     use_default_callbacks=False))


def command(tau, t_ns, out=None):
    """
    The torques as ros2_control's forward effort controller takes them.

    The one dimension's label names the stamp of the state they answer, which ros2_control
    ignores and the lockstep plant uses to drop a command that comes too late. `out`, a
    message made here before, is filled in and returned instead of a new one: the nodes keep
    one per publisher and fill it at every step (publish serializes it at once), which costs
    a seventh of building one.
    """
    msg = Float64MultiArray(layout=MultiArrayLayout(dim=[MultiArrayDimension()])) \
        if out is None else out
    msg.data = tau.tolist()
    dim = msg.layout.dim[0]
    dim.label, dim.size, dim.stride = f'{ANSWERS}{t_ns}', len(tau), len(tau)
    return msg


def answered_ns(msg):
    """The stamp a command answers, or None for a command that does not say."""
    label = msg.layout.dim[0].label if msg.layout.dim else ''
    return int(label[len(ANSWERS):]) if label.startswith(ANSWERS) else None


def joint_state(names, t_ns, position, velocity, effort, out=None):
    """A JointState; `out`, one made here before with the same names, is filled in instead."""
    msg = JointState(name=list(names)) if out is None else out
    msg.position, msg.velocity, msg.effort = position.tolist(), velocity.tolist(), effort.tolist()
    set_time(msg.header.stamp, t_ns)
    return msg


def trajectory(names, times, positions, velocities=None, accelerations=None, t_ns=0):
    """A JointTrajectory; a zero stamp means 'start now' (joint_trajectory_controller)."""
    msg = JointTrajectory(joint_names=list(names))
    msg.header.stamp = time_msg(t_ns)
    for k, t in enumerate(times):
        t_int = int(round(t * 1e9))
        point = JointTrajectoryPoint(
            positions=positions[k].tolist(),
            time_from_start=Duration(sec=t_int // 1_000_000_000, nanosec=t_int % 1_000_000_000))
        if velocities is not None:
            point.velocities = velocities[k].tolist()
        if accelerations is not None:
            point.accelerations = accelerations[k].tolist()
        msg.points.append(point)
    return msg


def trajectory_arrays(msg, joints):
    """
    times, positions[, velocities, accelerations] of a JointTrajectory in the order of `joints`.

    Raises ValueError unless the names are `joints` (in any order), or for points whose
    fields differ in length.
    """
    if sorted(msg.joint_names) != sorted(joints):
        raise ValueError(f'trajectory joints {list(msg.joint_names)} do not name each of '
                         f'{list(joints)} once')
    if not msg.points:
        raise ValueError('trajectory has no points')
    order = [list(msg.joint_names).index(j) for j in joints]
    n = len(msg.joint_names)
    times = np.array([ns(p.time_from_start) * 1e-9 for p in msg.points])
    fields = []
    for field in ('positions', 'velocities', 'accelerations'):
        lengths = {len(getattr(p, field)) for p in msg.points}
        if lengths == {0} and field != 'positions':
            fields.append(None)
            continue
        if lengths != {n}:
            raise ValueError(f'every point needs {n} {field}, got lengths {sorted(lengths)}')
        fields.append(np.array([getattr(p, field) for p in msg.points])[:, order])
    return (times, *fields)

"""Messages to and from the core's arrays; no control or physics here."""

import numpy as np
from builtin_interfaces.msg import Duration, Time
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from .. import stamps
from ..tracking import finite


def time_msg(t_ns):
    sec, nanosec = stamps.split(t_ns)
    return Time(sec=sec, nanosec=nanosec)


def set_time(stamp, t_ns):
    """Set a builtin_interfaces Time in place (cheaper than a new one, in the loop)."""
    stamp.sec, stamp.nanosec = stamps.split(t_ns)


ANSWERS = 'answers_stamp_ns='

# The loop's publishers keep their last 1000 messages: in lockstep the loop runs at a few
# thousand steps per second, and a subscriber outside it (a recorder) that falls more than the
# history behind loses messages. 10, the usual depth, is 5 ms of slack there; 1000 is 0.5 s.
PUBLISHED = QoSProfile(depth=1000)


def publisher(node, msg_type, topic, qos=PUBLISHED):
    """
    A publisher of the loop's nodes: PUBLISHED, and without rclpy's default QoS-event handlers.
    Each handler is a waitable the executor handles at every wake-up, in Python; an
    incompatible subscriber is still reported, by that subscriber's own handler.
    """
    return node.create_publisher(msg_type, topic, qos,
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
    """
    The stamp a command answers, or None for a command that does not say; ValueError for a
    label that says so but holds no stamp.
    """
    label = msg.layout.dim[0].label if msg.layout.dim else ''
    if not label.startswith(ANSWERS):
        return None
    digits = label[len(ANSWERS):]
    if not (digits.isascii() and digits.isdigit() and len(digits) <= 19):
        raise ValueError(f'its layout label {label[:60]!r} does not end in a stamp (ns)')
    return int(digits)


def command_values(msg, joints):
    """
    The values of a command as ros2_control's forward controllers take them: one per joint,
    all finite, or all NaN for "no command yet" (None). ValueError names the failed check.
    """
    tau = np.asarray(msg.data, float)
    if tau.size != len(joints):
        raise ValueError(f'{tau.size} values for the {len(joints)} joints {list(joints)}')
    if finite(tau):
        return tau
    if np.isnan(tau).all():
        return None
    k = int(np.argmax(~np.isfinite(tau)))
    raise ValueError(f'{tau[k]} for {joints[k]}: values must be finite (all NaN: no command '
                     f'yet)')


def joint_state(names, t_ns, position, velocity, effort, out=None):
    """A JointState; `out`, one made here before with the same names, is filled in instead."""
    msg = JointState(name=list(names)) if out is None else out
    msg.position, msg.velocity, msg.effort = position.tolist(), velocity.tolist(), effort.tolist()
    set_time(msg.header.stamp, t_ns)
    return msg


def trajectory(names, times, positions, velocities=None, accelerations=None, t_ns=0,
               effort=None):
    """A JointTrajectory; a zero stamp means 'start now' (joint_trajectory_controller)."""
    msg = JointTrajectory(joint_names=list(names))
    msg.header.stamp = time_msg(t_ns)
    for k, t in enumerate(times):
        sec, nanosec = stamps.split(int(round(t * 1e9)))
        point = JointTrajectoryPoint(positions=positions[k].tolist(),
                                     time_from_start=Duration(sec=sec, nanosec=nanosec))
        for field, values in (('velocities', velocities), ('accelerations', accelerations),
                              ('effort', effort)):
            if values is not None:
                setattr(point, field, values[k].tolist())
        msg.points.append(point)
    return msg

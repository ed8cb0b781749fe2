"""Messages to and from the core's arrays; no control or physics here."""

import numpy as np
from builtin_interfaces.msg import Duration, Time
from control_msgs.msg import JointTrajectoryControllerState
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from ..messages import stamps
from ..messages.joint_messages import all_finite


def time_msg(t_ns):
    """
    Build a builtin_interfaces Time.

    Parameters
    ----------
    t_ns : int
        The time (ns).

    Returns
    -------
    builtin_interfaces.msg.Time
        It, in seconds and nanoseconds.

    """
    sec, nanosec = stamps.split(t_ns)
    return Time(sec=sec, nanosec=nanosec)


def set_time(stamp, t_ns):
    """
    Set a builtin_interfaces Time in place (cheaper than a new one, in the loop).

    Parameters
    ----------
    stamp : builtin_interfaces.msg.Time
        The Time to set.
    t_ns : int
        The time (ns).

    """
    stamp.sec, stamp.nanosec = stamps.split(t_ns)


ANSWERS = 'answers_stamp_ns='

# The loop's publishers keep their last 1000 messages: in lockstep the loop runs at a few
# thousand steps per second, and a subscriber outside it (a recorder) that falls more than the
# history behind loses messages. 10, the usual depth, is 5 ms of slack there; 1000 is 0.5 s.
PUBLISHED = QoSProfile(depth=1000)


def publisher(node, msg_type, topic, qos=PUBLISHED):
    """
    Create a publisher of the loop's nodes: PUBLISHED, without rclpy's QoS-event handlers.

    Each handler is a waitable the executor handles at every wake-up, in Python; an
    incompatible subscriber is still reported, by that subscriber's own handler.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that publishes.
    msg_type : type
        The message class.
    topic : str
        The topic's name.
    qos : rclpy.qos.QoSProfile, optional
        The QoS (PUBLISHED: a history of 1000).

    Returns
    -------
    rclpy.publisher.Publisher
        The publisher.

    """
    return node.create_publisher(msg_type, topic, qos,
                                 event_callbacks=PublisherEventCallbacks(
                                     use_default_callbacks=False))


def command(tau, t_ns, out=None):
    """
    Build the torques' message as ros2_control's forward effort controller takes them.

    The one dimension's label names the stamp of the state they answer, which ros2_control
    ignores and the lockstep plant uses to drop a command that comes too late. `out`, a
    message made here before, is filled in and returned instead of a new one: the nodes keep
    one per publisher and fill it at every step (publish serializes it at once), which costs
    a seventh of building one.

    Parameters
    ----------
    tau : ndarray, shape (n,)
        The commands, one per joint (N m, or V).
    t_ns : int
        The stamp of the state they answer (ns).
    out : std_msgs.msg.Float64MultiArray, optional
        A message made here before, to fill in.

    Returns
    -------
    std_msgs.msg.Float64MultiArray
        The command; `out` if given.

    """
    msg = Float64MultiArray(layout=MultiArrayLayout(dim=[MultiArrayDimension()])) \
        if out is None else out
    msg.data = tau.tolist()
    dim = msg.layout.dim[0]
    dim.label, dim.size, dim.stride = f'{ANSWERS}{t_ns}', len(tau), len(tau)
    return msg


def answered_ns(msg):
    """
    Read the stamp a command answers from its layout label.

    Parameters
    ----------
    msg : messages.cdr.Float64MultiArray
        The command, as read from its bytes.

    Returns
    -------
    int or None
        The stamp (ns); None for a command that does not say.

    Raises
    ------
    ValueError
        For a label that says so but holds no stamp.

    """
    label = msg.labels[0] if msg.labels else ''
    if not label.startswith(ANSWERS):
        return None
    digits = label[len(ANSWERS):]
    if not (digits.isascii() and digits.isdigit() and len(digits) <= 19):
        raise ValueError(f'its layout label {label[:60]!r} does not end in a stamp (ns)')
    return int(digits)


def command_values(msg, joints):
    """
    Read the values of a command as ros2_control's forward controllers take them.

    One per joint, all finite, or all NaN for "no command yet".

    Parameters
    ----------
    msg : messages.cdr.Float64MultiArray
        The command, as read from its bytes.
    joints : sequence of str
        The joints it commands, in the order of its values.

    Returns
    -------
    ndarray, shape (n,) or None
        The values (N m, or V); None for all NaN.

    Raises
    ------
    ValueError
        Naming the failed check.

    """
    tau = np.array(msg.data, float)         # its own copy: the bytes' view is read-only
    if tau.size != len(joints):
        raise ValueError(f'{tau.size} values for the {len(joints)} joints {list(joints)}')
    if all_finite(tau):
        return tau
    if np.isnan(tau).all():
        return None
    k = int(np.argmax(~np.isfinite(tau)))
    raise ValueError(f'{tau[k]} for {joints[k]}: values must be finite (all NaN: no command '
                     f'yet)')


def joint_state(names, t_ns, position, velocity, effort, out=None):
    """
    Build a JointState; `out`, one made here before with the same names, is filled in instead.

    Parameters
    ----------
    names : sequence of str
        The joint names.
    t_ns : int
        The stamp (ns).
    position, velocity, effort : ndarray, shape (n,)
        The fields, in the order of `names` (rad, rad/s, N m; the controller's ~/error puts
        e, e' and the torque there).
    out : sensor_msgs.msg.JointState, optional
        A message made here before with the same names, to fill in.

    Returns
    -------
    sensor_msgs.msg.JointState
        The message; `out` if given.

    """
    msg = JointState(name=list(names)) if out is None else out
    msg.position, msg.velocity, msg.effort = position.tolist(), velocity.tolist(), effort.tolist()
    set_time(msg.header.stamp, t_ns)
    return msg


def trajectory(names, times, positions, velocities=None, accelerations=None, t_ns=0,
               effort=None):
    """
    Build a JointTrajectory; a zero stamp means 'start now' (joint_trajectory_controller).

    Parameters
    ----------
    names : sequence of str
        The joint names.
    times : sequence of float
        The points' times from the start (s).
    positions : sequence of ndarray, shape (n,)
        The points' positions (rad).
    velocities, accelerations : sequence of ndarray, shape (n,), optional
        The points' velocities (rad/s) and accelerations (rad/s^2); None leaves them empty.
    t_ns : int, optional
        The header stamp (ns).
    effort : sequence of ndarray, shape (n,), optional
        The points' feed-forward torques (N m); None leaves them empty.

    Returns
    -------
    trajectory_msgs.msg.JointTrajectory
        The message.

    """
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


def reference(names, t_ns, ref, out=None):
    """
    Build the controller's ~/reference: one point at 0 s holding the reference at a state.

    Parameters
    ----------
    names : sequence of str
        The joint names.
    t_ns : int
        The state's stamp (ns), the header's.
    ref : reference.Sample
        The reference sampled there: q_d, q_d', q_d'' and its feed-forward torque, if any.
    out : trajectory_msgs.msg.JointTrajectory, optional
        A message made here before with the same names, to fill in.

    Returns
    -------
    trajectory_msgs.msg.JointTrajectory
        The message; `out` if given.

    """
    msg = JointTrajectory(joint_names=list(names), points=[JointTrajectoryPoint()]) \
        if out is None else out
    set_time(msg.header.stamp, t_ns)
    fill_point(msg.points[0], ref.q, ref.dq, ref.ddq, ref.effort)
    return msg


def fill_point(point, positions, velocities, accelerations=None, effort=None):
    """
    Fill a JointTrajectoryPoint in place (a feedback's or a controller state's).

    Parameters
    ----------
    point : trajectory_msgs.msg.JointTrajectoryPoint
        The point to fill.
    positions, velocities : ndarray, shape (n,)
        Its positions (rad) and velocities (rad/s).
    accelerations, effort : ndarray, shape (n,), optional
        Its accelerations (rad/s^2) and efforts (N m); None leaves them empty.

    """
    point.positions, point.velocities = positions.tolist(), velocities.tolist()
    point.accelerations = [] if accelerations is None else accelerations.tolist()
    point.effort = [] if effort is None else effort.tolist()


def controller_state(names, t_ns, ref, q, dq, output, out=None):
    """
    Build a JointTrajectoryControllerState as joint_trajectory_controller publishes it.

    Parameters
    ----------
    names : sequence of str
        The joint names.
    t_ns : int
        The state's stamp (ns).
    ref : reference.Sample
        The reference sampled there: q_d, q_d', q_d''.
    q, dq : ndarray, shape (n,)
        The measured positions (rad) and velocities (rad/s).
    output : ndarray, shape (n,)
        The torques commanded (N m, or V).
    out : control_msgs.msg.JointTrajectoryControllerState, optional
        A message made here before with the same names, to fill in.

    Returns
    -------
    control_msgs.msg.JointTrajectoryControllerState
        reference, feedback, error (reference - feedback) and output (effort); `out` if given.

    """
    msg = JointTrajectoryControllerState(joint_names=list(names)) if out is None else out
    set_time(msg.header.stamp, t_ns)
    fill_point(msg.reference, ref.q, ref.dq, ref.ddq)
    fill_point(msg.feedback, q, dq)
    fill_point(msg.error, ref.q - q, ref.dq - dq)
    msg.output.effort = output.tolist()
    return msg


def feedback(msg, t_ns, ref, q, dq):
    """
    Fill a FollowJointTrajectory feedback in place: desired, actual and error at a state.

    Parameters
    ----------
    msg : control_msgs.action.FollowJointTrajectory.Feedback
        The feedback, its joint_names set.
    t_ns : int
        The state's stamp (ns).
    ref : reference.Sample
        The reference sampled there.
    q, dq : ndarray, shape (n,)
        The measured positions (rad) and velocities (rad/s).

    Returns
    -------
    control_msgs.action.FollowJointTrajectory.Feedback
        msg.

    """
    set_time(msg.header.stamp, t_ns)
    fill_point(msg.desired, ref.q, ref.dq, ref.ddq)
    fill_point(msg.actual, q, dq)
    fill_point(msg.error, ref.q - q, ref.dq - dq)
    return msg

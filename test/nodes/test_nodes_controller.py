"""
Test the controller node with bad input: refuse it, say so, keep going, never command garbage.

The stream rules themselves: test_tracking.
"""


import numpy as np
import rclpy.duration
from rclpy.serialization import serialize_message

from arm_control.nodes.controller import ControllerNode
from conftest import overrides
from support import raw_state, state


def test_controller_without_states_sends_zero_torque_once(ros):
    """
    No joint_states for state_timeout: one zero command, then silence.

    The integrators are reset only at a state stamped more than state_timeout after the last,
    not by the wait (in lockstep the stamps go on by a step after it).
    """
    ctl = ros.add(ControllerNode('pid', context=ros.context,
                                 parameter_overrides=overrides({'state_timeout': 0.2})))
    sent = []
    ctl.command_pub.publish = sent.append
    ctl.on_state(raw_state(['joint1', 'joint2'], [0.0, 0.0], [0.0, 0.0], (1, 0)))
    ctl.on_state(raw_state(['joint1', 'joint2'], [0.1, 0.1], [0.0, 0.0], (1, 1_000_000)))
    integral = ctl.tracker.law.integral.value.copy()
    assert len(sent) == 2 and np.any(integral != 0)
    ros.spin_until(lambda: len(sent) == 3, timeout=5)
    assert list(sent[2].data) == [0.0, 0.0]
    assert np.array_equal(ctl.tracker.law.integral.value, integral)
    ros.spin_for(0.5)
    assert len(sent) == 3
    ctl.on_state(raw_state(['joint1', 'joint2'], [0.1, 0.1], [0.0, 0.0], (1, 201_000_001)))
    assert len(sent) == 4 and np.all(ctl.tracker.law.integral.value == 0)


def test_controller_skips_repeated_stamps_and_bad_states(ros):
    """A repeated stamp, NaN, missing joints and length mismatches are skipped: no command."""
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    sent = []
    ctl.command_pub.publish = sent.append
    ctl.on_state(raw_state(['joint1', 'joint2'], [0.0, 0.0], [0.0, 0.0], (5, 0)))
    for bad in (state(['joint1', 'joint2'], [0.1, 0.0], [0.0, 0.0], (5, 0)),      # repeated
                state(['joint1', 'joint2'], [np.nan, 0.0], [0.0, 0.0], (6, 0)),   # NaN
                state(['joint1'], [0.0], [0.0], (6, 0)),                          # missing
                state(['joint1', 'joint2'], [0.0], [0.0, 0.0], (6, 0)),           # lengths
                state(['joint1', 'joint1'], [0.0, 0.0], [0.0, 0.0], (6, 0))):     # duplicate
        ctl.on_state(serialize_message(bad))
    assert len(sent) == 1


def test_controller_reads_its_joints_by_name_in_any_order(ros):
    """
    Read the joints by name, in another order or among others (before or after them).

    The same command, and a change of order between two states is followed.
    """
    cases = [(['joint1', 'joint2'], [0.1, -0.2], [0.3, 0.4]),
             (['joint2', 'joint1'], [-0.2, 0.1], [0.4, 0.3]),
             (['joint1', 'joint2', 'gripper'], [0.1, -0.2, 9.0], [0.3, 0.4, 9.0]),
             (['gripper', 'joint2', 'joint1'], [9.0, -0.2, 0.1], [9.0, 0.4, 0.3])]
    commands = []
    for names, q, dq in cases:
        ctl = ros.add(ControllerNode('pd', context=ros.context))
        sent = []
        ctl.command_pub.publish = lambda msg: sent.append(list(msg.data))
        ctl.on_state(raw_state(names, [0.0] * len(names), [0.0] * len(names), (1, 0)))
        ctl.on_state(raw_state(names, q, dq, (1, 1_000_000)))
        ctl.on_state(raw_state(*cases[0], (1, 2_000_000)))     # then in the plain order
        commands.append(sent[1:])
    assert all(c == commands[0] for c in commands), commands
    assert all(v != 0.0 for v in commands[0][0])


def test_controller_refuses_bad_trajectories_and_keeps_the_current_one(ros):
    """Unknown joints, non-increasing times, wrong lengths, NaN: refused, the current kept."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    def traj(names, *points):
        return JointTrajectory(joint_names=names, points=[
            JointTrajectoryPoint(positions=p, time_from_start=Duration(sec=t))
            for t, p in points])
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    ctl.on_trajectory(serialize_message(traj(['joint1', 'joint2'], (1, [0.5, 0.5]))))
    good = ctl.tracker.pending
    assert good is not None
    for bad in (traj(['joint1', 'elbow'], (1, [0.5, 0.5])),
                traj(['joint1', 'joint2', 'extra'], (1, [0.5, 0.5, 0.0])),
                traj(['joint1', 'joint2'], (2, [0.5, 0.5]), (1, [0.0, 0.0])),
                traj(['joint1', 'joint2'], (1, [0.5])),
                traj(['joint1', 'joint2'], (1, [float('nan'), 0.5])),
                traj(['joint1', 'joint2'])):
        ctl.on_trajectory(serialize_message(bad))
        assert ctl.tracker.pending is good


def test_controller_on_an_arm_with_a_mimic_joint_takes_a_trajectory_naming_it(ros):
    """
    A URDF arm's mimic joint named in a trajectory (the Panda's second finger) is followed.

    The trajectory is taken without the mimic's values, and a third joint of the 2-DOF arm is
    refused with a reason naming it (joint_trajectory_controller refuses it too).
    """
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    from support import GRIPPER

    def traj(names, positions):
        return serialize_message(JointTrajectory(joint_names=names, points=[
            JointTrajectoryPoint(positions=positions, time_from_start=Duration(sec=1))]))
    urdf = GRIPPER.replace('MIMIC', '<mimic joint="left" multiplier="1" offset="0"/>')
    ctl = ros.add(ControllerNode('pd', context=ros.context,
                                 parameter_overrides=overrides({'robot_description': urdf})))
    assert ctl.joints == ['shoulder', 'left']
    ctl.on_trajectory(traj(['shoulder', 'left', 'right'], [0.5, 0.02, 0.02]))
    assert np.array_equal(ctl.tracker.pending[1][1], [[0.5, 0.02]])
    source = ros.add(ControllerNode('pd', context=ros.context, namespace='source'))
    said = []
    source.tracker._report = lambda level, kind, text: said.append(text)
    source.on_trajectory(traj(['joint1', 'joint2', 'joint3'], [0.5, 0.5, 0.0]))
    assert source.tracker.pending is None
    assert said == ["trajectory refused, keeping the current one: trajectory names "
                    "['joint3'], not among the arm's joints ['joint1', 'joint2']"]


def test_controller_takes_a_trajectory_from_a_volatile_one_shot_publisher(ros):
    """What `ros2 topic pub --once` does (a volatile publisher, one message): taken."""
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    pub = ros.node('cli').create_publisher(JointTrajectory, 'joint_trajectory', 10)
    ros.spin_until(lambda: pub.get_subscription_count() > 0)
    pub.publish(JointTrajectory(joint_names=['joint1', 'joint2'], points=[
        JointTrajectoryPoint(positions=[0.5, -0.5])]))
    ros.spin_until(lambda: ctl.tracker.pending is not None)
    assert np.array_equal(ctl.tracker.pending[1][1], [[0.5, -0.5]])


def test_controller_started_after_the_reference_node_gets_its_trajectory(ros):
    """The reference node publishes at start; a controller that comes later still gets it."""
    from arm_control.nodes.reference import ReferenceNode
    ros.add(ReferenceNode(context=ros.context, parameter_overrides=overrides(
        {'step.target': [0.4, 0.2]})))
    ros.spin_for(1.0)                              # the reference node has published
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    ros.spin_until(lambda: ctl.tracker.pending is not None)
    assert np.array_equal(ctl.tracker.pending[1][1], [[0.4, 0.2]])


def test_controller_takes_trajectories_up_to_max_points_and_refuses_longer_ones(ros):
    """
    Take reference.MAX_POINTS points; refuse one more, naming the limit.

    The longer one is refused before its points are read.
    """
    from arm_control.reference import signals
    from arm_control.reference.sample import MAX_POINTS
    from arm_control.nodes import convert
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    said = []
    ctl.tracker._report = lambda level, kind, text: said.append(text)
    for m in (MAX_POINTS, MAX_POINTS + 1):
        times, q, dq, ddq = signals.sine_points([1.0, 1.0], [1.0, 1.0], duration=0.01 * (m - 1))
        ctl.on_trajectory(serialize_message(convert.trajectory(['joint1', 'joint2'], times, q,
                                                               dq, ddq)))
    assert ctl.tracker.pending[1][0].size == MAX_POINTS
    assert f'{MAX_POINTS + 1} points, more than {MAX_POINTS}' in said[-1]


def test_a_parameter_change_is_checked_off_the_executor(ros, monkeypatch):
    """
    Answer states while a change through the parameter service is still being checked.

    The check is held until a state has been answered: a service that checked on the
    executor would never answer that state, and the test would time out.
    """
    import threading
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    from arm_control.configure import validation
    from support import set_parameters
    checking, release, change = threading.Event(), threading.Event(), validation.change

    def held(*args):
        checking.set()
        assert release.wait(timeout=30)
        return change(*args)
    monkeypatch.setattr(validation, 'change', held)
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    test = ros.node('test')
    commands = []
    test.create_subscription(Float64MultiArray, 'effort_controller/commands', commands.append, 10)
    states = test.create_publisher(JointState, 'joint_states', 10)
    client = test.create_client(SetParameters, '/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=10)
    future = client.call_async(SetParameters.Request(parameters=[
        Parameter('pd.wn', value=[6.0, 6.0]).to_parameter_msg()]))
    ros.spin_until(checking.is_set)
    ros.spin_until(lambda: states.get_subscription_count() > 0)
    states.publish(state(['joint1', 'joint2'], [0.1, 0.1], [0.0, 0.0], (1, 0)))
    ros.spin_until(lambda: commands)                # answered while the check waits
    assert not future.done()
    release.set()
    ros.spin_until(future.done)
    assert future.result().results[0].successful
    assert list(ctl.get_parameter('pd.wn').value) == [6.0, 6.0]
    assert set_parameters(ros, client, **{'pd.wn': [0.0, 6.0]})[0].successful is False


def test_controller_answers_the_newest_state_not_a_backlog(ros):
    """
    States that queued while the controller was busy: only the newest valid one is answered.

    A controller that answered each queued state in turn would send torques for states some
    periods old, one after another; a malformed state behind the newest does not displace it.
    """
    from sensor_msgs.msg import JointState
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    sent = []
    ctl.command_pub.publish = sent.append
    states = ros.node('test').create_publisher(JointState, 'joint_states', 10)
    ros.spin_until(lambda: states.get_subscription_count() > 0)
    for k in range(5):          # nothing spins: they wait in the controller's subscription
        states.publish(state(['joint1', 'joint2'], [0.1 * k, 0.0], [0.0, 0.0],
                             (1, 2_000_000 * k)))
    states.publish(state(['joint1', 'joint2'], [np.nan, 0.0], [0.0, 0.0], (1, 10_000_000)))
    assert states.wait_for_all_acked(rclpy.duration.Duration(seconds=60))   # six queued
    ros.spin_for(0.5)
    assert [m.layout.dim[0].label for m in sent] == [f'answers_stamp_ns={1_008_000_000}']
    assert ctl.tracker.counts['skipped'] == 4 and ctl.tracker.counts['refused state'] == 1

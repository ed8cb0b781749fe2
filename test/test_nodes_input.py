"""What the nodes do with bad input: refuse it, say so, keep going, never command garbage."""

from types import SimpleNamespace

import numpy as np
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64MultiArray

from arm_control import plants
from arm_control.nodes import plant as plant_node
from arm_control.nodes.controller import ControllerNode
from arm_control.nodes.plant import PlantNode
from conftest import overrides
from test_fuzz import state


def test_plant_refuses_bad_commands_and_keeps_the_last_valid_one(ros):
    """Wrong size and NaN/inf are refused (last valid command kept); all-NaN means no command."""
    plant = ros.add(PlantNode(context=ros.context,
                              parameter_overrides=overrides({'mode': 'realtime'})))
    plant.on_command(Float64MultiArray(data=[0.5, -0.5]))
    for bad in ([1.0], [1.0, 2.0, 3.0], [float('nan'), 1.0], [float('inf'), 0.0]):
        plant.on_command(Float64MultiArray(data=bad))
        assert plant.command.tolist() == [0.5, -0.5], bad
    plant.on_command(Float64MultiArray(data=[float('nan'), float('nan')]))
    assert plant.command.tolist() == [0.0, 0.0]


def test_plant_holds_instead_of_publishing_a_diverged_state(ros):
    """A step that would leave a non-finite state is not taken; ~/reset clears the hold."""
    plant = ros.add(PlantNode(context=ros.context))
    published = []
    plant.state_pub.publish = published.append
    q, k = plant.plant.q.copy(), plant.k

    def blow_up(tau, dt):
        plant.plant.q = np.array([np.nan, 0.0])
    plant.plant.step = blow_up
    plant.advance((np.zeros(2), 1))
    assert plant.diverged and plant.k == k and not published
    assert np.array_equal(plant.plant.q, q)
    del plant.plant.step
    plant.on_reset(None, type('R', (), {})())
    plant.advance((np.zeros(2), 1))
    assert not plant.diverged and plant.k == k + 1 and published


def test_realtime_plant_takes_the_steps_of_a_late_tick(ros, monkeypatch):
    """A tick 10 periods late takes the 10 steps: the command while younger than
    command_timeout (5 periods here), zero torque after; one state is published, and it is the
    offline plant's after the same steps. After ~/reset the count starts again."""
    clock = SimpleNamespace(ns=10**12)
    monkeypatch.setattr(plant_node, 'time', SimpleNamespace(monotonic_ns=lambda: clock.ns))
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=overrides(
        {'mode': 'realtime', 'command_timeout': 0.005})))
    published = []
    plant.state_pub.publish = lambda msg: published.append(np.array(msg.position))
    plant.on_command(Float64MultiArray(data=[0.5, -0.5]))
    plant.tick()
    clock.ns += 10 * plant.dt_ns
    plant.tick()
    assert plant.k == 11 and len(published) == 2
    offline = plants.build_plant(plant.p)
    for tau in [[0.5, -0.5]] * 6 + [[0.0, 0.0]] * 5:
        offline.step(np.array(tau), plant.dt_ns * 1e-9)
    assert np.array_equal(published[-1], offline.q)
    plant.on_reset(None, SimpleNamespace())      # ~/reset: the periods count from the next tick
    clock.ns += 50 * plant.dt_ns
    plant.tick()
    assert plant.k == 12


def test_controller_without_states_sends_zero_torque_once(ros):
    """No joint_states for state_timeout: one zero command, integrators reset, then silence."""
    ctl = ros.add(ControllerNode('pid', context=ros.context,
                                 parameter_overrides=overrides({'state_timeout': 0.2})))
    sent = []
    ctl.command_pub.publish = sent.append
    ctl.on_state(state(['joint1', 'joint2'], [0.0, 0.0], [0.0, 0.0], (1, 0)))
    ctl.on_state(state(['joint1', 'joint2'], [0.1, 0.1], [0.0, 0.0], (1, 1_000_000)))
    assert len(sent) == 2 and np.any(ctl.tracker.law.integral.value != 0)
    ros.spin_until(lambda: len(sent) == 3, timeout=5)
    assert list(sent[2].data) == [0.0, 0.0] and np.all(ctl.tracker.law.integral.value == 0)
    ros.spin_for(0.5)
    assert len(sent) == 3


def test_controller_skips_repeated_stamps_and_bad_states(ros):
    """A repeated stamp, NaN, missing joints and length mismatches are skipped: no command."""
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    sent = []
    ctl.command_pub.publish = sent.append
    ctl.on_state(state(['joint1', 'joint2'], [0.0, 0.0], [0.0, 0.0], (5, 0)))
    for bad in (state(['joint1', 'joint2'], [0.1, 0.0], [0.0, 0.0], (5, 0)),      # repeated
                state(['joint1', 'joint2'], [np.nan, 0.0], [0.0, 0.0], (6, 0)),   # NaN
                state(['joint1'], [0.0], [0.0], (6, 0)),                          # missing
                state(['joint1', 'joint2'], [0.0], [0.0, 0.0], (6, 0)),           # lengths
                state(['joint1', 'joint1'], [0.0, 0.0], [0.0, 0.0], (6, 0))):     # duplicate
        ctl.on_state(bad)
    assert len(sent) == 1


def test_controller_reads_its_joints_by_name_in_any_order(ros):
    """Joints in another order, or among others (before or after them): the same command, and
    a change of order between two states is followed."""
    cases = [(['joint1', 'joint2'], [0.1, -0.2], [0.3, 0.4]),
             (['joint2', 'joint1'], [-0.2, 0.1], [0.4, 0.3]),
             (['joint1', 'joint2', 'gripper'], [0.1, -0.2, 9.0], [0.3, 0.4, 9.0]),
             (['gripper', 'joint2', 'joint1'], [9.0, -0.2, 0.1], [9.0, 0.4, 0.3])]
    commands = []
    for names, q, dq in cases:
        ctl = ros.add(ControllerNode('pd', context=ros.context))
        sent = []
        ctl.command_pub.publish = lambda msg: sent.append(list(msg.data))
        ctl.on_state(state(names, [0.0] * len(names), [0.0] * len(names), (1, 0)))
        ctl.on_state(state(names, q, dq, (1, 1_000_000)))
        ctl.on_state(state(*cases[0], (1, 2_000_000)))     # then in the plain order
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


def test_plant_names_the_failed_check_of_a_refused_command(ros):
    """Wrong length, a NaN among numbers, a layout label that claims a stamp but holds none:
    refused with the reason, the last valid command kept; the lockstep plant keeps running."""
    from std_msgs.msg import MultiArrayDimension, MultiArrayLayout
    plant = ros.add(PlantNode(context=ros.context))
    said = []
    plant.log = lambda level, kind, text: said.append(text)
    plant.started = True
    plant.on_command(Float64MultiArray(data=[0.1, 0.2], layout=MultiArrayLayout(
        dim=[MultiArrayDimension(label='answers_stamp_ns=0')])))
    assert plant.k == 1 and plant.command.tolist() == [0.1, 0.2]
    for data, label, reason in (
            ([0.1, 0.2, 0.3], '', '3 values for the 2 joints'),
            ([float('nan'), 1.0], '', 'nan for joint1: values must be finite'),
            ([1.0, float('inf')], '', 'inf for joint2'),
            ([0.1, 0.2], 'answers_stamp_ns=abc', "'answers_stamp_ns=abc' does not end in a"),
            ([0.1, 0.2], 'answers_stamp_ns=' + '9' * 40, 'does not end in a stamp')):
        plant.on_command(Float64MultiArray(data=data, layout=MultiArrayLayout(
            dim=[MultiArrayDimension(label=label)])))
        assert reason in said[-1], (reason, said[-1])
    assert plant.k == 1 and plant.command.tolist() == [0.1, 0.2] and plant.refused == 5


def test_controller_takes_trajectories_up_to_max_points_and_refuses_longer_ones(ros):
    """reference.MAX_POINTS points are taken; one more is refused, naming the limit, before
    its points are read."""
    from arm_control import reference
    from arm_control.nodes import convert
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    said = []
    ctl.tracker._report = lambda level, kind, text: said.append(text)
    for m in (reference.MAX_POINTS, reference.MAX_POINTS + 1):
        times, q, dq, ddq = reference.sine_points([1.0, 1.0], [1.0, 1.0], duration=0.01 * (m - 1))
        ctl.on_trajectory(serialize_message(convert.trajectory(['joint1', 'joint2'], times, q,
                                                               dq, ddq)))
    assert ctl.tracker.pending[1][0].size == reference.MAX_POINTS
    assert f'{reference.MAX_POINTS + 1} points, more than {reference.MAX_POINTS}' in said[-1]

"""
Test the nodes on any arm, the 6-DOF one and URDFs from the robot_description topic.

Lockstep on the 6-DOF arm equals the offline loop, the URDF taken from the robot_description
topic (published after the controller, or by the plant), refusals of wrong-length lists and
of an arm whose joints are not the states', a switch of law mid-run on the 6-DOF arm through
the parameter service.
"""

import numpy as np
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String

from arm_control.configure import builders, validation
from arm_control.control import computed_torque, independent_joint
from arm_control.studies import offline, scenarios
from arm_control.params import declarations
from arm_control import robots
from arm_control.reference.sample import Sample
from arm_control.params.schema import ConfigError
from arm_control.model.closed_form import ArmModel
from arm_control.nodes.controller import ControllerNode
from arm_control.nodes.plant import PlantNode
from conftest import overrides, start_loop
from support import set_parameters

SPECS = (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE)
UR5 = {'robot': 'ur5_like'}
POSES = {**UR5, 'kind': 'trajectory', 'trajectory.file': robots.path('ur5_like_poses.yaml')}
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def stamp_ns(msg):
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


@pytest.mark.events
def test_lockstep_on_the_6dof_arm_equals_the_offline_simulation(ros):
    """
    Run CTC on ur5_like through the demo's poses over ROS in lockstep, as offline.

    Every state (6 joints, by name), velocity and applied torque equals `arm-control simulate`'s
    loop to 1e-9.
    """
    n = 1500
    _, _, plant, states = start_loop(ros, 'ctc', POSES, UR5, controller_p=UR5)
    ros.spin_until(lambda: len(states) > n, timeout=60)
    assert plant.stepper.misses == 0
    base = [validation.validate(s, validation.complete(s, UR5)) for s in SPECS]
    run = offline.run(*scenarios.parameters(scenarios.SIX_DOF[1], *base), duration=n / 1000.0)
    assert list(states[0].name) == list(robots.load('ur5_like').joint_names)
    assert [stamp_ns(s) for s in states[:n + 1]] == list(range(0, (n + 1) * 10**6, 10**6))
    for field, want, rows in (('position', run.q, states[:n]), ('velocity', run.dq, states[:n]),
                              ('effort', run.tau, states[1:n + 1])):
        got = np.array([getattr(s, field) for s in rows])
        assert got.shape == (n, 6) and np.max(np.abs(got - want)) < 1e-9, field
    assert np.max(np.abs(run.q[-1] - run.q[0])) > 0.5      # the arm did move


def test_a_controller_takes_its_urdf_from_a_robot_description_published_after_it(ros):
    """
    Take the arm from a robot_description published after the controller (robot: topic).

    Nothing is declared or commanded while it waits; a malformed URDF is refused and it goes on
    waiting; the URDF published then (latched, by a node started after it) is its arm, joints
    and design; a later, other URDF changes nothing.
    """
    commands = []
    ctl = ros.add(ControllerNode('pdg', context=ros.context,
                                 parameter_overrides=overrides({'robot': 'topic'})))
    test = ros.node('robot_state_publisher')
    test.create_subscription(Float64MultiArray, 'effort_controller/commands',
                             lambda msg: commands.append(list(msg.data)), 10)
    state_pub = test.create_publisher(JointState, 'joint_states', 10)
    ros.spin_for(0.2)
    assert ctl.tracker is None and not ctl.has_parameter('joints')
    assert state_pub.get_subscription_count() == 0          # it listens to no state yet
    description = test.create_publisher(String, 'robot_description', LATCHED)
    description.publish(String(data='<robot name="x"><link name="a">\n</robot>'))
    ros.spin_until(lambda: ctl.robot.refused == 1)
    assert ctl.tracker is None
    text = robots.urdf('planar_3dof')
    description.publish(String(data=text))
    ros.spin_until(lambda: ctl.tracker is not None)
    assert ctl.get_parameter('joints').value == ['joint1', 'joint2', 'joint3']
    assert ctl.get_parameter('robot_description').value == text
    assert list(ctl.get_parameter('pd.Jp').value) == robots.default_design(
        'planar_3dof')['pd.Jp']
    ros.spin_until(lambda: state_pub.get_subscription_count() > 0)
    q, dq = np.array([0.5, 0.4, 0.3]), np.zeros(3)
    msg = JointState(name=['joint1', 'joint2', 'joint3'], position=q.tolist(),
                     velocity=dq.tolist())
    state_pub.publish(msg)
    ros.spin_until(lambda: commands)
    law = builders.build_law(ctl.p, robots.load('planar_3dof'))
    want = law.update(0.0, q, dq, Sample(q, dq, dq))     # holds the first position
    np.testing.assert_allclose(commands[0], want, atol=1e-12)
    description.publish(String(data=robots.urdf('ur5_like')))
    ros.spin_for(0.2)
    assert ctl.p.joints == ['joint1', 'joint2', 'joint3']


def test_a_plant_publishes_the_urdf_it_simulates_for_controllers_without_it(ros):
    """
    Publish the plant's URDF (publish_robot_description) for a controller without one.

    The source's arm's URDF (the closed form's, which the shipped source_2dof.urdf holds) reaches
    a controller started later with robot: topic, which then has the source's design and runs
    the loop; the plant may not take its URDF from there.
    """
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=overrides(
        {'publish_robot_description': True})))
    got = []
    ros.node('rviz').create_subscription(String, 'robot_description', got.append, LATCHED)
    ros.spin_until(lambda: got)
    assert got[0].data == ArmModel().urdf() and robots.shipped(got[0].data) == 'source_2dof'
    ctl = ros.add(ControllerNode('pd', context=ros.context,
                                 parameter_overrides=overrides({'robot': 'topic'})))
    ros.spin_until(lambda: ctl.tracker is not None)
    assert ctl.p.pd.Jp == [0.0263, 0.0236] and ctl.p.torque_limit == [1.18, 1.18]
    ros.spin_until(lambda: plant.stepper.k > 200, timeout=30)
    with pytest.raises(ConfigError, match='^publish_robot_description: .*robot: topic'):
        validation.validate(declarations.PLANT, validation.complete(declarations.PLANT, {
            'robot': 'topic', 'robot_description': got[0].data,
            'publish_robot_description': True}))


def test_wrong_length_lists_and_an_arm_of_other_joints_are_refused(ros):
    """
    Refuse wrong-length lists, and answer no state of an arm of other joints.

    A 2-joint list on the 6-DOF arm stops a node at start and is refused at runtime, naming it
    and the joints; a controller whose URDF's joints are not the plant's answers none of its
    states, commanding nothing.
    """
    with pytest.raises(ConfigError, match=r"^pd\.wn: 2 values for the 6 joints of ur5_like "
                                          r"\['shoulder_pan_joint'"):
        ControllerNode('pd', context=ros.context, parameter_overrides=overrides(
            {**UR5, 'pd.wn': [12.0, 12.0]}))
    ctl = ros.add(ControllerNode('pd', context=ros.context,
                                 parameter_overrides=overrides({'robot': 'planar_3dof'})))
    client = ros.node('client').create_client(SetParameters, '/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)
    result, = set_parameters(ros, client, **{'ctc.ki': [1.0, 1.0]})
    assert not result.successful and result.reason.startswith('ctc.ki: 2 values for the 3 '
                                                              'joints of planar_3dof')
    sent = []
    ctl.command_pub.publish = lambda msg: sent.append(msg)
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=overrides(
        {**UR5, 'lockstep_timeout': 0.05})))
    ros.spin_until(lambda: plant.stepper.k >= 5, timeout=30)      # stepping under zero torque
    assert not sent and ctl.tracker.counts['refused state'] >= 5
    assert plant.stepper.misses == plant.stepper.k


@pytest.mark.events
@pytest.mark.slow
def test_switch_pdg_to_ctc_mid_run_on_the_6dof_arm(ros):
    """
    Switch PD+G to CTC through the parameter service, mid-move on the demo's poses.

    A CTC design of the wrong length is refused and PD+G goes on; type ctc takes over at the
    next state and, from a second after the switch, tracks ten times closer than PD+G does on
    the same stretch of the trajectory (offline).
    """
    _, ctl, plant, states = start_loop(ros, 'pdg', POSES, UR5, controller_p=UR5)
    client = ros.node('param_client').create_client(SetParameters, '/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)
    ros.spin_until(lambda: plant.stepper.k >= 2500, timeout=240)
    result, = set_parameters(ros, client, **{'ctc.poles': [-4.0, -4.0, -9.0, -9.0]})
    assert not result.successful and '4 values, needs 12' in result.reason
    assert isinstance(ctl.tracker.law, independent_joint.PDG)
    result, = set_parameters(ros, client, type='ctc')
    assert result.successful, result.reason
    ros.spin_until(lambda: isinstance(ctl.tracker.law, computed_torque.CTC))
    switched = plant.stepper.k
    ros.spin_until(lambda: plant.stepper.k >= switched + 3000, timeout=240)
    assert plant.stepper.misses == 0
    trajectory = ctl.tracker.reference
    after = [s for s in states if switched + 1000 <= stamp_ns(s) // 10**6 <= switched + 3000]
    ctc = max(np.max(np.abs(trajectory.sample(stamp_ns(s) * 1e-9).q - s.position))
              for s in after)
    base = [validation.validate(s, validation.complete(s, UR5)) for s in SPECS]
    pdg = offline.run(*scenarios.parameters(scenarios.SIX_DOF[0], *base),
                      duration=(switched + 3001) / 1000.0)
    window = slice(switched + 1000, switched + 3001)
    assert np.max(np.abs(pdg.e[window])) > 10 * ctc, (np.max(np.abs(pdg.e[window])), ctc)

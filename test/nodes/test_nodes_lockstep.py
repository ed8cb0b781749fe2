"""The loop over ROS in lockstep: the offline simulator's numbers, swappable laws, joint names."""

import numpy as np
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState

from arm_control.sim import arm_plant, simulate
from arm_control.configure import builders
from arm_control.control import computed_torque
from arm_control.params import declarations, schema
from arm_control.studies import scenarios
from arm_control.messages import stamps
from arm_control.reference.sample import Sample
from arm_control.nodes.controller import ControllerNode
from conftest import start_loop
from support import set_parameters


@pytest.mark.events
@pytest.mark.parametrize('name', ['pd_step', 'pdg_step', 'ctc_sine'])
def test_lockstep_reproduces_offline_simulation(ros, name):
    """Every step of a lockstep run over ROS equals the offline simulation to 1e-9 rad."""
    scenario = next(s for s in scenarios.SECTION_7 if s.name == name)
    base = [schema.defaults(s)
            for s in (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE)]
    plant_p, ctrl_p, ref_p = scenarios.parameters(scenario, *base)
    n = 1500
    _, _, plant, states = start_loop(
        ros, scenario.controller, {'kind': ref_p.kind},
        {'initial_position': plant_p.initial_position,
         'initial_velocity': plant_p.initial_velocity})
    ros.spin_until(lambda: len(states) > n, timeout=60)
    assert plant.stepper.misses == 0

    model = builders.build_model(plant_p)
    run = simulate.simulate(
        arm_plant.Plant(model, plant_p.initial_position, plant_p.initial_velocity),
        builders.build_law(ctrl_p, model), builders.build_trajectory(ref_p), n / 1000.0)
    stamps = np.array([s.header.stamp.sec * 10**9 + s.header.stamp.nanosec for s in states])
    assert np.array_equal(stamps[:n + 1], np.arange(n + 1) * 10**6)
    q = np.array([s.position for s in states[:n]])
    dq = np.array([s.velocity for s in states[:n]])
    tau = np.array([s.effort for s in states[1:n + 1]])    # effort: torque applied before it
    assert np.max(np.abs(q - run.q)) < 1e-9
    assert np.max(np.abs(dq - run.dq)) < 1e-9
    assert np.max(np.abs(tau - run.tau)) < 1e-9
    assert np.max(np.abs(run.q[-1] - run.q[0])) > 0.5     # the arm did move


def test_switch_pd_to_ctc_while_running_and_refuse_bad_values(ros):
    """Switch `type` from pd to ctc mid-run: PD's steady-state error goes; refuse bad values."""
    _, ctl, plant, states = start_loop(ros, 'pd', {'kind': 'step'})
    client = ros.node('param_client').create_client(SetParameters, '/controller/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)
    ros.spin_until(lambda: plant.stepper.k >= 1500, timeout=240)
    e_pd = np.abs(1.0 - np.array(states[-1].position))
    assert e_pd[0] > 0.01                                  # PD leaves a steady-state error

    pd_law = ctl.tracker.law
    for bad, words in [({'type': 'foo'}, 'foo'),
                       ({'ctc.poles': [1.0, -4.0, -9.0, -9.0]}, 'pole'),
                       ({'pd.wn': [-1.0, 12.0]}, 'pd.wn'),
                       ({'ctc.ki': [0.6]}, 'ctc.ki'),
                       ({'pid.ki': [500.0, 500.0]}, 'PID')]:
        result, = set_parameters(ros, client, **bad)
        assert not result.successful and words in result.reason, (bad, result.reason)
    assert ctl.tracker.law is pd_law and ctl.get_parameter('type').value == 'pd'
    k = plant.stepper.k
    ros.spin_until(lambda: plant.stepper.k >= k + 100)             # still running, same law

    result, = set_parameters(ros, client, type='ctc')
    assert result.successful, result.reason
    ros.spin_until(lambda: isinstance(ctl.tracker.law, computed_torque.CTC))   # at the next state
    k = plant.stepper.k
    ros.spin_until(lambda: plant.stepper.k >= k + 2000, timeout=240)     # 8 time constants
    assert plant.stepper.misses == 0
    assert np.max(np.abs(1.0 - np.array(states[-1].position))) < 1e-3


def test_controller_matches_joints_by_name(ros):
    """States and trajectories listing the joints in another order, or with extras, work."""
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    from std_msgs.msg import Float64MultiArray
    from rclpy.qos import DurabilityPolicy
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    test = ros.node('test')
    commands = []
    test.create_subscription(Float64MultiArray, 'effort_controller/commands', commands.append, 10)
    state_pub = test.create_publisher(JointState, 'joint_states', 10)
    traj_pub = test.create_publisher(JointTrajectory, 'joint_trajectory', QoSProfile(
        depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    traj_pub.publish(JointTrajectory(joint_names=['joint2', 'joint1'], points=[
        JointTrajectoryPoint(positions=[0.5, 0.2])]))
    ros.spin_until(lambda: ctl.tracker.pending is not None)
    ros.spin_until(lambda: state_pub.get_subscription_count() > 0)
    q, dq = np.array([0.1, -0.3]), np.array([0.7, 0.4])    # in the order joint1, joint2
    msg = JointState(name=['joint2', 'extra', 'joint1'], position=[q[1], 9.0, q[0]],
                     velocity=[dq[1], 9.0, dq[0]], effort=[0.0, 0.0, 0.0])
    msg.header.stamp.sec = 5
    state_pub.publish(msg)
    ros.spin_until(lambda: commands)
    p = schema.defaults(declarations.CONTROLLER)
    law = builders.build_law(p, builders.build_model(p))
    ref = Sample(np.array([0.2, 0.5]), np.zeros(2), np.zeros(2))
    expected = np.clip(law.update(0.0, q, dq, ref), -1.18, 1.18)
    assert np.allclose(commands[0].data, expected, atol=1e-12)


def test_lockstep_drops_a_late_command_and_stays_in_step(ros):
    """With the opt-in lockstep_timeout, a missed command is counted, and dropped when it comes."""
    from std_msgs.msg import Float64MultiArray
    from arm_control.nodes import convert
    from arm_control.nodes.plant import PlantNode
    from conftest import overrides
    test = ros.node('fake_controller')
    pub = test.create_publisher(Float64MultiArray, 'effort_controller/commands', 10)
    states, held = [], []

    def answer(msg):
        states.append(msg)
        k = len(states) - 1
        reply = convert.command(np.array([1e-3 * k, 0.0]), stamps.ns(msg.header.stamp))
        if k == 5:
            held.append(reply)          # too late: sent only after the plant moved on
        else:
            pub.publish(reply)
        if k == 6:
            pub.publish(held[0])

    test.create_subscription(JointState, 'joint_states', answer, QoSProfile(depth=100))
    plant = ros.add(PlantNode(context=ros.context,
                              parameter_overrides=overrides({'lockstep_timeout': 0.3})))
    ros.spin_until(lambda: len(states) >= 20, timeout=30)
    assert plant.stepper.misses == 1
    effort = [s.effort[0] for s in states[:20]]
    for k in range(19):                # state k + 1 carries the torque that answered state k
        assert effort[k + 1] == (0.0 if k == 5 else pytest.approx(1e-3 * k)), k
    assert plant.stepper.k == len(states) - 1


def test_gains_reset_service_and_hold_before_any_trajectory(ros):
    """
    Hold the first position without a trajectory; change the gains at runtime; reset the arm.

    pd.wn changes the gains; ~/reset puts the arm back to its initial state.
    """
    from std_srvs.srv import Trigger
    from arm_control.nodes.plant import PlantNode
    from conftest import overrides
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    states = []
    ros.node('probe').create_subscription(JointState, 'joint_states', states.append,
                                          QoSProfile(depth=10000))
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=overrides(
        {'initial_position': [0.3, -0.2]})))
    ros.spin_until(lambda: plant.stepper.k >= 2000, timeout=240)
    assert ctl.tracker.pending is None
    assert np.allclose(ctl.tracker.reference.sample(1.0).q, [0.3, -0.2])
    q = np.array(states[-1].position)            # at rest, PD's Kp e balances gravity
    G = builders.build_model(ctl.p).G(q)
    assert np.allclose(ctl.tracker.law.Kp * ([0.3, -0.2] - q), G, rtol=1e-2)

    client = ros.node('client').create_client(SetParameters, '/controller/set_parameters')
    Kp = ctl.tracker.law.Kp
    result, = set_parameters(ros, client, **{'pd.wn': [6.0, 6.0]})
    assert result.successful
    ros.spin_until(lambda: ctl.tracker.law.Kp is not Kp)          # at the next state
    assert np.allclose(ctl.tracker.law.Kp, Kp / 4)                  # Kp ~ wn^2, eq. 38

    reset = ros.nodes[-1].create_client(Trigger, '/plant/reset')
    future = reset.call_async(Trigger.Request())
    ros.spin_until(future.done)
    assert future.result().success
    # back at q0 (the loop ran on for a few steps while the response travelled)
    assert np.allclose(plant.plant.q, [0.3, -0.2], atol=1e-3)
    assert np.max(np.abs(q - [0.3, -0.2])) > 0.1


def test_reference_republishes_when_its_parameters_change(ros):
    """
    Setting kind on the reference node publishes the new trajectory (transient local).

    The step may come more than once before it: latched, then sent again to the listener that
    joined (`resend`).
    """
    from rclpy.qos import DurabilityPolicy
    from trajectory_msgs.msg import JointTrajectory
    from arm_control.nodes.reference import ReferenceNode
    ros.add(ReferenceNode(context=ros.context))
    got = []
    latched = QoSProfile(depth=5, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    ros.node('listener').create_subscription(JointTrajectory, 'joint_trajectory', got.append,
                                             latched)
    ros.spin_until(lambda: got)
    assert len(got[0].points) == 1 and list(got[0].points[0].positions) == [1.0, 1.0]
    client = ros.node('client').create_client(SetParameters, '/reference/set_parameters')
    result, = set_parameters(ros, client, kind='sine')
    assert result.successful
    ros.spin_until(lambda: len(got[-1].points) > 1)
    *steps, sine = got
    assert all(len(m.points) == 1 for m in steps), [len(m.points) for m in steps]
    assert len(sine.points) == 6001 and len(sine.points[10].accelerations) == 2
    result, = set_parameters(ros, client, kind='ramp')
    assert not result.successful and 'ramp' in result.reason

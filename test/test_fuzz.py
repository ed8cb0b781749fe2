"""
Test with malformed and random messages: none raises out of a callback.

Every command a controller publishes is finite and within its torque limit.
"""

import itertools
import math
import re

import numpy as np
import pytest
from builtin_interfaces.msg import Duration
from hypothesis import HealthCheck, event, given, settings, strategies as st
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.configure import builders, validation
from arm_control.params import declarations, schema
from arm_control.sim import linearize
from arm_control.reference import signals
from arm_control import robots
from arm_control.reference.sample import MAX_POINTS, Sample
from arm_control.nodes.controller import ControllerNode
from arm_control.nodes.plant import PlantNode
from arm_control.nodes.reference import ReferenceNode
from support import raw_state, state


def command(**fields):
    """Give a Float64MultiArray as the plant's raw subscription gets it: serialized."""
    return serialize_message(Float64MultiArray(**fields))


FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])
values = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    [0.0, 1e300, -1e300, 1e-300, float('nan'), float('inf')])
arrays = st.lists(values, max_size=4)
names = st.lists(st.sampled_from(['joint1', 'joint2', 'extra', '']), max_size=4)
stamps = st.tuples(st.integers(0, 2**31 - 1), st.integers(0, 999_999_999))


points = st.builds(
    lambda p, v, a, t: JointTrajectoryPoint(positions=p, velocities=v, accelerations=a,
                                            time_from_start=Duration(sec=t[0], nanosec=t[1])),
    arrays, arrays, arrays, stamps)
trajectories = st.builds(lambda n, p: JointTrajectory(joint_names=n, points=p), names,
                         st.lists(points, max_size=4))


@pytest.fixture(params=['pd', 'pid', 'pdg', 'ctc'])
def controller(ros, request):
    """Build a controller whose published commands are collected instead of sent."""
    node = ros.add(ControllerNode(request.param, context=ros.context))
    node.sent = []      # the data of each command: the node fills one message again each time
    node.command_pub.publish = lambda msg: node.sent.append(np.array(msg.data))
    for pub in (node.reference_pub, node.error_pub):     # as if listened to: built, dropped
        pub.get_subscription_count, pub.publish = (lambda: 1), (lambda msg: None)
    return node


def assert_commands_safe(node):
    for tau in node.sent:
        assert tau.shape == (2,) and np.isfinite(tau).all()
        assert np.all(np.abs(tau) <= node.p.torque_limit)


@FUZZ
@given(messages=st.lists(st.builds(state, names, arrays, arrays, stamps), min_size=1,
                         max_size=6))
def test_controller_survives_any_joint_state(controller, messages):
    """Random names, lengths, values and stamps: skipped or answered, never raised."""
    for msg in messages:
        controller.on_state(serialize_message(msg))
    assert_commands_safe(controller)


@FUZZ
@given(trajectory=trajectories, q=st.lists(values, min_size=2, max_size=2),
       stamp=stamps)
def test_controller_survives_any_trajectory(controller, trajectory, q, stamp):
    """Random trajectories are refused or followed; the commands stay finite and limited."""
    controller.on_trajectory(serialize_message(trajectory))
    controller.on_state(raw_state(['joint1', 'joint2'], q, [0.0, 0.0], stamp))
    controller.on_state(raw_state(['joint1', 'joint2'], [0.1, 0.2], [0.0, 0.0],
                                  (stamp[0] + 1, stamp[1])))
    assert controller.sent                   # the well-formed state was answered
    assert_commands_safe(controller)


@FUZZ
@given(trajectory=trajectories, cuts=st.lists(st.tuples(st.integers(0, 10**6), st.binary(
    max_size=8)), max_size=4), length=st.integers(0, 10**6))
def test_controller_survives_any_bytes_as_a_trajectory(controller, trajectory, cuts, length):
    """
    Refuse or take a trajectory of any bytes (a peer may publish any), never raise.

    A serialized trajectory with bytes overwritten and cut short; the commands stay finite and
    limited.
    """
    data = bytearray(serialize_message(trajectory))
    for at, junk in cuts:
        at %= len(data)
        data[at:at + len(junk)] = junk
    controller.on_trajectory(bytes(data[:length]))
    controller.on_state(raw_state(['joint1', 'joint2'], [0.1, 0.2], [0.0, 0.0], (1, 0)))
    assert controller.sent
    assert_commands_safe(controller)


labels = st.one_of(st.text(max_size=30), st.builds(
    lambda s: 'answers_stamp_ns=' + s, st.text(max_size=25) | st.integers(-10**30, 10**30).map(
        str)))


@FUZZ
@given(commands=st.lists(st.tuples(arrays, labels), min_size=1, max_size=6))
def test_plant_survives_any_command_and_stays_finite(ros, commands):
    """
    Refuse or apply (saturated) a command of any length, value and layout label.

    The state stays finite.
    """
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=[]))
    plant.stepper.started = True
    for data, label in commands:
        plant.on_command(command(data=data, layout=MultiArrayLayout(
            dim=[MultiArrayDimension(label=label)])))
    assert np.isfinite(plant.plant.q).all() and np.isfinite(plant.plant.dq).all()
    assert np.all(np.abs(plant.plant.tau) <= 1.18)
    ros.nodes.remove(plant)
    ros.executor.remove_node(plant)
    plant.destroy_node()


# ---------------------------------------------------------------------------------------------
# Parameters at the edges of their ranges and beyond: refused naming the parameter, or taken
# with the plant, the controller and the reference then giving only finite output.

def edge_values(p):
    """Values of one element of parameter p: its bounds, just past them, and extremes."""
    kind = type(p.default[0] if isinstance(p.default, list) else p.default)
    if kind is float:
        near = [v for b in (p.low, p.high, p.off) if b is not None
                for v in (b, math.nextafter(b, -math.inf), math.nextafter(b, math.inf))]
        inside = [d * f for d in np.atleast_1d(p.default).tolist() for f in (0.5, 2.0, 10.0)]
        return near + inside + [0.0, -0.0, 1.0, -1.0, 1e308, -1e308, 5e-324, math.inf,
                                -math.inf, math.nan]
    if kind is int:
        near = [v for b in (p.low, p.high) if b is not None for v in (int(b), int(b) + 1,
                                                                      int(b) - 1)]
        return near + [0, 1, -1, 2**63, 1.5]
    if kind is str:
        return list(p.one_of or ()) + ['', 'x' * 1000, 1.0]
    return [True, False, 0]


def edge_value(p):
    """Draw whole values of parameter p: scalars, or lists of edge elements."""
    edges = st.sampled_from(edge_values(p))
    element = st.one_of(edges, edges, edges, st.floats(allow_nan=True, allow_infinity=True))
    if not isinstance(p.default, list):
        return element
    n = p.length or len(p.default)
    return (element.map(lambda v: [v] * n) |
            st.tuples(st.integers(0, n - 1), element).map(
                lambda iv: [iv[1] if k == iv[0] else d for k, d in enumerate(p.default)]) |
            st.lists(element, max_size=n + 1))


NUMBERS = {node: [p for p in declarations.NODES[node] if not p.read_only and edge_values(p)]
           for node in ('plant', 'controller', 'reference')}


@st.composite
def changes(draw, node):
    """1 to 3 parameters of `node` set at once to edge values."""
    chosen = draw(st.lists(st.sampled_from(NUMBERS[node]), min_size=1,
                           max_size=draw(st.sampled_from([1, 1, 2, 3])),
                           unique_by=lambda p: p.name))
    return {p.name: draw(edge_value(p)) for p in chosen}


def names_one_of(reason, names):
    return any(re.search(rf'(?<![\w.]){re.escape(n)}(?!\w)', reason) for n in names)


def finite_plant(p):
    """Every reading and torque of 300 steps under commands at +-the limit are finite."""
    plant = builders.build_plant(p)
    for k in range(300):
        tau = plant.step(plant.limit * np.array([1.0, -1.0]) * (-1) ** (k // 50),
                         1.0 / p.rate_hz)
        q, dq = plant.measure()
        assert np.isfinite(q).all() and np.isfinite(dq).all() and np.isfinite(tau).all(), k


def finite_laws(p):
    """Every law's torque is finite at rest, far out (1e3 rad, 1e3 rad/s) and in between."""
    model = builders.build_model(p)
    states = [np.zeros(2), np.array([1e3, -1e3]), np.array([0.3, -2.0])]
    for kind in declarations.TYPES:
        law = builders.build_law(p.replace({'type': kind}), model)
        for k, (q, dq) in enumerate(itertools.product(states, states)):
            ref = Sample(-q, dq[::-1], 10 * dq)
            assert np.isfinite(law.update(0.001 * k, q, dq, ref)).all(), (kind, q, dq)


def finite_reference(p):
    """Check the points are finite and at most MAX_POINTS; the reference sampled at them too."""
    times, *fields = builders.trajectory_points(p)
    assert len(times) <= MAX_POINTS
    assert all(np.isfinite(f).all() for f in fields if f is not None)
    trajectory = builders.build_trajectory(p)
    for t in (-1.0, 0.0, times[-1] / 2, times[-1], times[-1] + 1.0):
        assert all(np.isfinite(x).all() for x in trajectory.sample(t)[:3])


FINITE = {'plant': finite_plant, 'controller': finite_laws, 'reference': finite_reference}


@pytest.mark.parametrize('node', list(FINITE))
@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_any_parameter_change_is_refused_by_name_or_gives_finite_output(node, data):
    """The core's check of a runtime change (validation.change) at the edges of every range."""
    new = data.draw(changes(node))
    specs = declarations.NODES[node]
    try:
        p = validation.change(specs, schema.defaults(specs), new).p
    except schema.ConfigError as err:
        assert names_one_of(str(err), new) and '\n' not in str(err), (new, str(err))
        event('refused')
        return
    event('taken')
    with np.errstate(over='raise', invalid='raise'):     # no overflow on the way either
        FINITE[node](p)


def of_type(p, v):
    """Whether v has the ROS type of p's elements (a float parameter takes no integer)."""
    kind = type(p.default[0] if isinstance(p.default, list) else p.default)
    return type(v) is kind


@st.composite
def typed_changes(draw, node):
    """
    Draw 1 to 3 parameters of `node` at edge values of their own ROS type.

    rclpy refuses other types itself, before any check of the node's.
    """
    chosen = draw(st.lists(st.sampled_from(NUMBERS[node]), min_size=1,
                           max_size=draw(st.sampled_from([1, 1, 2, 3])),
                           unique_by=lambda p: p.name))
    new = {}
    for p in chosen:
        element = st.sampled_from([v for v in edge_values(p) if of_type(p, v)])
        if isinstance(p.default, list):
            n = p.length or len(p.default)
            element = element.map(lambda v, n=n: [v] * n) | st.lists(element, min_size=1,
                                                                     max_size=n + 1)
        new[p.name] = draw(element)
    return new


def run_plant(plant):
    """100 lockstep steps under commands at +-the limit; the states published."""
    sent = []
    plant.state_pub.publish = lambda msg: sent.append(
        (list(msg.position), list(msg.velocity), list(msg.effort)))
    plant.stepper.started, limit = True, plant.plant.limit
    for k in range(100):
        plant.on_command(command(data=[limit * (-1) ** (k // 25), -limit]))
    return sent


def set_on(node, new, values):
    """
    Set `new` on `node` at once (the parameter services' call).

    Return the old values to set back, or None if refused, and then the reason must name one of
    them.
    """
    values = values.to_dict() if isinstance(values, schema.Params) else values
    old = [Parameter(n, value=values[n]) for n in new]
    result = node.set_parameters_atomically([Parameter(n, value=v) for n, v in new.items()])
    event('taken' if result.successful else 'refused')
    assert result.successful or names_one_of(result.reason, new), (new, result.reason)
    return old if result.successful else None


NODE_FUZZ = settings(max_examples=100, deadline=None,
                     suppress_health_check=[HealthCheck.function_scoped_fixture,
                                            HealthCheck.filter_too_much, HealthCheck.too_slow])


@NODE_FUZZ
@given(data=st.data())
def test_plant_node_refuses_by_name_or_publishes_finite_states(ros, data):
    """
    Refuse a plant parameter by name, or publish finite states and never hold diverged.

    Set through rclpy's parameter API (what the services call): refused naming one of the
    parameters, or the plant's published states stay finite and it never holds diverged.
    """
    plant = ros.add(PlantNode(context=ros.context)) if not ros.nodes else ros.nodes[0]
    old = set_on(plant, data.draw(typed_changes('plant')), plant.p)
    if old is None:
        return
    try:
        states = run_plant(plant)
        assert states and not plant.stepper.diverged
        assert np.isfinite(np.array([x for s in states for x in s], float)).all()
    finally:
        plant.on_reset(None, Trigger.Response())
        assert plant.set_parameters_atomically(old).successful


@NODE_FUZZ
@given(data=st.data())
def test_controller_node_refuses_by_name_or_commands_within_its_limit(controller, data):
    """
    Refuse a controller parameter by name, or command within the limit.

    As for the plant: refused naming a parameter, or every command of the next 20 states (far
    from the reference too) finite and within the command limit.
    """
    old = set_on(controller, data.draw(typed_changes('controller')), controller.p)
    if old is None:
        return
    try:
        controller.sent.clear()
        start = data.draw(stamps)
        for k in range(20):
            q = [1e3 * (-1) ** k, 0.3 * k] if k % 5 == 4 else [0.01 * k, -0.02 * k]
            controller.on_state(raw_state(['joint1', 'joint2'], q, [0.5, -0.5 * k],
                                          (start[0] + k, start[1])))
        limit = builders.command_limit(controller.p)
        assert len(controller.sent) >= 10
        assert all(np.isfinite(tau).all() and np.all(np.abs(tau) <= limit)
                   for tau in controller.sent)
    finally:
        assert controller.set_parameters_atomically(old).successful


@NODE_FUZZ
@given(data=st.data())
def test_reference_node_refuses_by_name_or_publishes_a_finite_bounded_trajectory(ros, data):
    """
    Refuse a reference parameter by name, or publish a finite, bounded trajectory.

    As for the plant: refused naming a parameter, or the trajectory published finite and of at
    most MAX_POINTS points.
    """
    node = ros.add(ReferenceNode(context=ros.context)) if not ros.nodes else ros.nodes[0]
    published = []
    node.pub.publish = published.append
    old = set_on(node, data.draw(typed_changes('reference')),
                 {p.name: node.get_parameter(p.name).value for p in declarations.REFERENCE})
    if old is None:
        assert not published
        return
    try:
        msg, = published
        assert 1 <= len(msg.points) <= MAX_POINTS
        assert np.isfinite([x for pt in msg.points for x in (
            *pt.positions, *pt.velocities, *pt.accelerations)]).all()
    finally:
        assert node.set_parameters_atomically(old).successful


# ---------------------------------------------------------------------------------------------
# The same on the 6-DOF arm (ur5_like): its joints' names, six values, per-joint limits.

UR5 = {'robot': 'ur5_like'}
UR5_JOINTS = ['shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', 'wrist_1_joint',
              'wrist_2_joint', 'wrist_3_joint']
names6 = st.lists(st.sampled_from(UR5_JOINTS + ['joint1', 'extra', '']), max_size=7)
arrays6 = st.lists(values, max_size=7)
FUZZ6 = settings(max_examples=60, deadline=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(params=['pdg', 'ctc'])
def controller6(ros, request):
    """
    Build a 6-DOF controller whose published commands are collected instead of sent.

    PD+G or CTC: the laws that use the arm's model.
    """
    node = ros.add(ControllerNode(request.param, context=ros.context,
                                  parameter_overrides=[Parameter('robot', value='ur5_like')]))
    node.sent = []
    node.command_pub.publish = lambda msg: node.sent.append(np.array(msg.data))
    return node


def assert_six_safe(node):
    limit = np.array(node.p.torque_limit)
    for tau in node.sent:
        assert tau.shape == (6,) and np.isfinite(tau).all() and np.all(np.abs(tau) <= limit)


@FUZZ6
@given(messages=st.lists(st.builds(state, names6, arrays6, arrays6, stamps), min_size=1,
                         max_size=6),
       trajectory=st.builds(lambda n, p: JointTrajectory(joint_names=n, points=p), names6,
                            st.lists(st.builds(
                                lambda p, v, t: JointTrajectoryPoint(
                                    positions=p, velocities=v,
                                    time_from_start=Duration(sec=t[0], nanosec=t[1])),
                                arrays6, arrays6, stamps), max_size=3)))
def test_a_6dof_controller_survives_any_state_and_trajectory(controller6, messages, trajectory):
    """
    Skip, refuse or answer any state and trajectory on the 6-DOF arm, within each joint's limit.

    Random names among the arm's, lengths, values and stamps, and a random trajectory; every
    command six finite values within each joint's own limit (150 N m, 28 N m at the wrists),
    also far from the reference.
    """
    controller6.on_trajectory(serialize_message(trajectory))
    for msg in messages:
        controller6.on_state(serialize_message(msg))
    controller6.on_state(raw_state(UR5_JOINTS, [1e3, -1e3, 0.3, 0.0, 2.0, -0.5], [50.0] * 6,
                                   (2**31 - 1, 0)))
    assert controller6.sent
    assert_six_safe(controller6)


@FUZZ6
@given(commands=st.lists(arrays6, min_size=1, max_size=6))
def test_a_6dof_plant_survives_any_command_and_stays_finite(ros, commands):
    """
    Refuse or apply any command on the 6-DOF plant; the state stays finite.

    Commands of any length and value: refused (a refusal names its six joints) or applied within
    each joint's limit.
    """
    plant = ros.add(PlantNode(context=ros.context, parameter_overrides=[
        Parameter('robot', value='ur5_like')])) if not ros.nodes else ros.nodes[0]
    plant.stepper.started = True
    for data in commands:
        plant.on_command(command(data=data))
    assert np.isfinite(plant.plant.q).all() and np.isfinite(plant.plant.dq).all()
    assert np.all(np.abs(plant.plant.tau) <= [150, 150, 150, 28, 28, 28])
    plant.on_reset(None, Trigger.Response())


def finite_plant6(p):
    """
    Check the 6-DOF plant stays finite within the speeds its step was checked at.

    Every reading and torque of 1000 steps of the arm driven by PD+G (the arm's default design)
    to 0.1 rad from home and back is finite while the arm moves within those speeds: a URDF's
    <limit velocity> bounds them (`linearize`), and beyond them the plant node holds once the
    step cannot follow.
    """
    plant = builders.build_plant(p)
    checked = linearize.top_speed(plant, min(np.linalg.eigvalsh(plant.model.D(q))[0]
                                             for q in linearize.poses(plant)))
    ctrl_p = validation.complete(declarations.CONTROLLER, UR5)
    law = builders.build_law(ctrl_p.replace({'type': 'pdg'}), builders.build_model(ctrl_p))
    home = np.array(robots.DESIGNS['ur5_like']['home'])
    for k in range(1000):
        within = np.all(np.abs(plant.dq) <= checked)
        target = signals.Step(home + 0.1 * (k // 250 % 2)).sample(0.0)
        with np.errstate(over='ignore', invalid='ignore'):
            tau = plant.step(law.update(k * 1e-3, *plant.measure(), target), 1 / p.rate_hz)
            q, dq = plant.measure()
        if not within:
            event('past the checked speed')
            return
        assert np.isfinite(q).all() and np.isfinite(dq).all() and np.isfinite(tau).all(), k


def finite_laws6(p):
    """Every law's torque is finite at home, far out and in between."""
    model = builders.build_model(p)
    states = [np.zeros(6), np.array([1e3, -1e3] * 3), np.array([0.3, -2.0, 1.0, 0.0, 1.0, 2.0])]
    for kind in declarations.TYPES:
        law = builders.build_law(p.replace({'type': kind}), model)
        for k, (q, dq) in enumerate(itertools.product(states, states)):
            assert np.isfinite(law.update(0.001 * k, q, dq,
                                          Sample(-q, dq[::-1], 10 * dq))).all()


FINITE6 = {'plant': finite_plant6, 'controller': finite_laws6, 'reference': finite_reference}


@pytest.mark.slow
@pytest.mark.parametrize('node', list(FINITE6))
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_any_parameter_change_on_the_6dof_arm_is_refused_or_gives_finite_output(node, data):
    """
    Refuse by name or give finite output for any parameter change on the 6-DOF arm.

    validation.change on ur5_like at the edges of every range (lists of its length and
    others): refused naming one of the parameters, or finite output.
    """
    specs = declarations.NODES[node]
    base = validation.validate(specs, validation.complete(specs, UR5))
    chosen = data.draw(st.lists(st.sampled_from([p for p in NUMBERS[node] if p.name in base]),
                                min_size=1, max_size=2, unique_by=lambda p: p.name))
    new, given = {}, base.to_dict()
    for p in chosen:
        element = st.sampled_from(edge_values(p))
        new[p.name] = data.draw(element.map(lambda v, n=len(given[p.name]): [v] * n) |
                                st.lists(element, max_size=7)
                                if isinstance(given[p.name], list) else element)
    try:
        p = validation.change(specs, base, new).p
    except schema.ConfigError as err:
        assert names_one_of(str(err), new) and '\n' not in str(err), (new, str(err))
        event('refused')
        return
    event('taken')
    with np.errstate(over='raise', invalid='raise'):
        FINITE6[node](p)

"""
The controller's FollowJointTrajectory action and controller_state, with an rclpy ActionClient.

Plant and controller in lockstep in the test's executor, on the source's arm and on the 6-DOF
arm, one loop per arm for every test of this file (goals one after another, as a user sends
them). The loops are spun by the EventsExecutor (the demo's), 3 to 5 times faster; one test
serves a goal under the executables' executor (`LoopExecutor`). The rules themselves:
runtime/test_goal.
"""

import math

import numpy as np
import pytest
from action_msgs.msg import GoalStatus
from builtin_interfaces.msg import Duration
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance, JointTrajectoryControllerState
from hypothesis import HealthCheck, given, settings, strategies as st
from rclpy.action import ActionClient
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.nodes.controller import ControllerNode
from arm_control.nodes.plant import PlantNode
from arm_control.runtime import goal
from conftest import Ros, overrides
from support import set_parameters

Result = FollowJointTrajectory.Result
ARMS = {'source': {}, 'ur5_like': {'robot': 'ur5_like'}}


class Received(list):
    """Messages as received, raw (cheap in the loop); read when indexed or sliced."""

    def __init__(self, msg_type):
        super().__init__()
        self.msg_type = msg_type

    def __getitem__(self, i):
        got = super().__getitem__(i)
        if isinstance(i, slice):
            return [deserialize_message(m, self.msg_type) for m in got]
        return deserialize_message(got, self.msg_type)


class Loop:
    """Plant and controller in lockstep, an action client, what the controller publishes."""

    def __init__(self, arm, events=False):
        from rcl_interfaces.srv import SetParameters
        self.ros = ros = Ros(events)
        self.ctl = ros.add(ControllerNode('pdg', events_executor=events, context=ros.context,
                                          parameter_overrides=overrides(
                                              {**arm, 'state_timeout': 3600.0})))
        self.joints = self.ctl.joints
        client = ros.node('client')
        self.client = ActionClient(client, FollowJointTrajectory,
                                   '/controller/follow_joint_trajectory')
        self.params = client.create_client(SetParameters, '/controller/set_parameters')
        self.states = Received(JointTrajectoryControllerState)
        self.commands = Received(Float64MultiArray)
        for msg_type, topic, into in (
                (JointTrajectoryControllerState, '/controller/controller_state', self.states),
                (Float64MultiArray, 'effort_controller/commands', self.commands)):
            client.create_subscription(msg_type, topic, into.append, QoSProfile(depth=10000),
                                       raw=True)
        self.topic = client.create_publisher(JointTrajectory, 'joint_trajectory', 10)
        self.plant = PlantNode(context=ros.context, parameter_overrides=overrides(arm))
        ros.nodes.append(self.plant)
        ros.spin_until(lambda: self.plant.state_pub.get_subscription_count() >= 1 and
                       self.client.server_is_ready() and self.params.service_is_ready() and
                       self.ctl.state_pub.get_subscription_count() >= 1 and
                       self.topic.get_subscription_count() >= 1)
        ros.executor.add_node(self.plant)
        self.run(0.05)

    def run(self, seconds):
        """Spin until `seconds` more of the loop's time have passed."""
        k = self.plant.stepper.k
        self.ros.spin_until(lambda: self.plant.stepper.k >= k + round(seconds * 1000),
                            timeout=60)

    def settle(self, speed=1e-3, within=5.0):
        """Run until every joint is slower than `speed` rad/s, in at most `within` s."""
        for _ in range(round(within / 0.1)):
            if np.max(np.abs(self.states[-1].feedback.velocities)) < speed:
                return
            self.run(0.1)
        raise AssertionError(f'the arm still moves after {within} s')

    @property
    def q(self):
        return np.array(self.states[-1].feedback.positions)

    def goal(self, points, stamp_ns=0, names=None, **fields):
        """Make a goal of (time, positions) points (at rest at each), and `fields`."""
        msg = JointTrajectory(joint_names=names or self.joints)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 10**9)
        for t, q in points:
            sec, nanosec = divmod(round(t * 1e9), 10**9)
            msg.points.append(JointTrajectoryPoint(
                positions=[float(v) for v in q], velocities=[0.0] * len(q),
                time_from_start=Duration(sec=sec, nanosec=nanosec)))
        return FollowJointTrajectory.Goal(trajectory=msg, **fields)

    def send(self, request):
        """Send a goal; give its handle, once accepted, and the list its feedback goes in."""
        feedback = []
        sent = self.client.send_goal_async(request, lambda f: feedback.append(f.feedback))
        self.ros.spin_until(sent.done)
        assert sent.result().accepted
        return sent.result(), feedback

    def result(self, handle, timeout=60):
        """Wait for a goal's result: (status, error_code, error_string)."""
        future = handle.get_result_async()
        self.ros.spin_until(future.done, timeout)
        r = future.result()
        return r.status, r.result.error_code, r.result.error_string

    def follow(self, request):
        """Send a goal and wait for its result; give the result, feedback and states meanwhile."""
        n = len(self.states)
        handle, feedback = self.send(request)
        end = self.result(handle)
        return end, feedback, self.states[n:]

    def held(self, since):
        """Check that the arm holds a position measured at a state since `since`; give it."""
        self.run(0.3)
        states = self.states[since:]
        hold = states[-1].reference
        i = len(states) - 1
        while i > 0 and list(states[i - 1].reference.positions) == list(hold.positions):
            i -= 1
        assert len(states) - i >= 250, 'the reference still moves'
        assert not any(hold.velocities) and not any(hold.accelerations)
        assert list(states[i - 1].feedback.positions) == list(hold.positions)
        return np.array(hold.positions)


@pytest.fixture(scope='module', params=sorted(ARMS))
def arm_loop(request):
    """One loop per arm for the whole file: tests send their goals one after another."""
    loop = Loop(ARMS[request.param], events=True)
    yield loop
    loop.client.destroy()
    loop.ros.close()


@pytest.fixture
def loop(arm_loop):
    """
    Give the arm's loop at rest: each test starts from where it holds, whatever ran before.

    Under xdist's worksteal, any test of this file may follow any other; a canceled goal
    started while the arm still swung back from an abort measured 0.017 rad, not 0.05.
    """
    arm_loop.settle()
    return arm_loop


def test_the_action_is_served_under_the_executables_single_threaded_executor():
    """Serve a goal as `ros2 run` spins the controller: it succeeds, with its feedback."""
    loop = Loop({})
    try:
        (status, code, _), feedback, _ = loop.follow(loop.goal([(0.2, loop.q + 0.05)]))
        assert (status, code) == (GoalStatus.STATUS_SUCCEEDED, Result.SUCCESSFUL)
        assert len(feedback) >= 4
    finally:
        loop.client.destroy()
        loop.ros.close()


def tolerances(joints, position=0.0, velocity=0.0):
    return [JointTolerance(name=j, position=position, velocity=velocity) for j in joints]


def test_a_three_point_goal_succeeds_within_its_goal_tolerance(loop):
    """
    Three points in 0.6 s: SUCCESSFUL, the last state within the goal tolerance.

    Feedback every 50 ms of the loop's time (action_monitor_rate 20 Hz), desired - actual as
    its error; controller_state's reference, feedback, error and output at every state.
    """
    q0 = loop.q
    points = [(0.2, q0 + 0.1), (0.4, q0 + 0.2), (0.6, q0 + 0.15)]
    (status, code, text), feedback, states = loop.follow(loop.goal(
        points, goal_tolerance=tolerances(loop.joints, 0.02), path_tolerance=tolerances(
            loop.joints, 0.2), goal_time_tolerance=Duration(sec=1)))
    assert (status, code, text) == (GoalStatus.STATUS_SUCCEEDED, Result.SUCCESSFUL,
                                    'Goal successfully reached!')
    assert np.max(np.abs(np.array(states[-1].feedback.positions) - points[-1][1])) < 0.02
    t = [f.header.stamp.sec + f.header.stamp.nanosec * 1e-9 for f in feedback]
    assert len(t) >= 12 and np.allclose(np.diff(t), 0.05)
    for f in feedback[:3]:
        assert list(f.joint_names) == loop.joints
        assert np.allclose(f.error.positions, np.subtract(f.desired.positions, f.actual.positions))
    s = states[len(states) // 2]
    assert np.allclose(s.error.positions, np.subtract(s.reference.positions, s.feedback.positions))
    assert len(s.output.effort) == len(loop.joints) and any(s.output.effort)
    assert list(s.joint_names) == loop.joints


def test_a_goal_too_fast_for_the_torque_limit_aborts_on_the_path_and_the_arm_holds(loop):
    """1 rad in 20 ms: PATH_TOLERANCE_VIOLATED, then the arm holds where it was then."""
    q0, n = loop.q, len(loop.states)
    (status, code, text), _, _ = loop.follow(loop.goal(
        [(0.02, q0 + 1.0)], path_tolerance=tolerances(loop.joints, 0.05)))
    assert (status, code) == (GoalStatus.STATUS_ABORTED, Result.PATH_TOLERANCE_VIOLATED)
    assert text.startswith('Aborted due to path tolerance violation: ')
    hold = loop.held(n)
    assert np.max(np.abs(hold - q0)) < 0.5


def test_pd_droops_out_of_a_goal_tolerance_that_pd_with_gravity_meets(loop):
    """
    Go 0.1 rad up in 0.3 s, 5 mrad and 1 s allowed: PD's droop leaves it out, PD+G meets it.

    Each goal starts at rest under its law (1 s after the switch): the loop is this file's,
    and what the tests before left moving (PD's droop after its abort) changed when PD+G got
    within the stopped velocity (measured from rest: 0.0119 rad/s still at 0.55 s).
    """
    target = loop.q + 0.1
    for law, want in (('pd', Result.GOAL_TOLERANCE_VIOLATED), ('pdg', Result.SUCCESSFUL)):
        result, = set_parameters(loop.ros, loop.params, type=law)
        assert result.successful, result.reason
        loop.run(1.0)
        (status, code, text), _, _ = loop.follow(loop.goal(
            [(0.3, target)], goal_tolerance=tolerances(loop.joints, 0.005),
            goal_time_tolerance=Duration(sec=1)))
        assert code == want, (law, text)
        assert law == 'pdg' or 'position error' in text


def test_a_goal_canceled_mid_way_ends_canceled_and_the_arm_holds(loop):
    """Canceled half way through: CANCELED, and the arm holds the position it had then."""
    q0, n = loop.q, len(loop.states)
    handle, _ = loop.send(loop.goal([(1.0, q0 + 0.3)]))
    loop.run(0.4)
    cancel = handle.cancel_goal_async()
    loop.ros.spin_until(cancel.done)
    assert len(cancel.result().goals_canceling) == 1
    assert loop.result(handle)[:2] == (GoalStatus.STATUS_CANCELED, Result.SUCCESSFUL)
    hold = loop.held(n)
    assert 0.05 < np.min(np.abs(hold - q0)) and np.max(np.abs(hold - q0)) < 0.25


def test_a_second_goal_or_a_topic_trajectory_preempts_the_first(loop):
    """The running goal ends aborted, INVALID_GOAL, JTC's words; the new one runs."""
    q0 = loop.q
    first, _ = loop.send(loop.goal([(1.0, q0 + 0.2)]))
    loop.run(0.1)
    second, _ = loop.send(loop.goal([(0.2, q0)]))
    assert loop.result(first) == (GoalStatus.STATUS_ABORTED, Result.INVALID_GOAL, goal.PREEMPTED)
    assert loop.result(second)[:2] == (GoalStatus.STATUS_SUCCEEDED, Result.SUCCESSFUL)
    third, _ = loop.send(loop.goal([(1.0, q0 + 0.2)]))
    loop.run(0.1)
    loop.topic.publish(loop.goal([(0.2, q0)]).trajectory)
    assert loop.result(third)[:2] == (GoalStatus.STATUS_ABORTED, Result.INVALID_GOAL)
    loop.run(0.3)


def test_wrong_joints_nan_and_old_stamps_are_refused_with_their_codes(loop):
    """
    Each aborted at once with its code and reason, the running goal going on untouched.

    Wrong or repeated joints: INVALID_JOINTS; NaN, times not increasing, no points, a
    malformed tolerance, a multi-DOF trajectory: INVALID_GOAL; a trajectory that ended
    before now: OLD_HEADER_TIMESTAMP.
    """
    q0, j = loop.q, loop.joints
    running, _ = loop.send(loop.goal([(0.6, q0 + 0.1)]))
    nan = loop.goal([(0.2, q0)])
    nan.trajectory.points[0].positions[0] = math.nan
    twice = loop.goal([(0.2, q0), (0.2, q0)])
    multi = loop.goal([(0.2, q0)])
    multi.multi_dof_trajectory.joint_names = ['base']
    for request, code, words in (
            (loop.goal([(0.2, q0)], names=['elbow'] + j[1:]), Result.INVALID_JOINTS, 'elbow'),
            (loop.goal([(0.2, q0)], names=[j[0]] + j[:-1]), Result.INVALID_JOINTS, 'once'),
            (nan, Result.INVALID_GOAL, 'finite'),
            (twice, Result.INVALID_GOAL, 'greater'),
            (loop.goal([]), Result.INVALID_GOAL, 'no points'),
            (loop.goal([(0.2, q0)], path_tolerance=tolerances(['elbow'])), Result.INVALID_GOAL,
             'elbow'),
            (multi, Result.INVALID_GOAL, 'multi-DOF'),
            (loop.goal([(0.01, q0)], stamp_ns=1), Result.OLD_HEADER_TIMESTAMP, 'before')):
        handle, _ = loop.send(request)
        status, got, text = loop.result(handle)
        assert (status, got) == (GoalStatus.STATUS_ABORTED, code) and words in text, text
    assert loop.result(running)[:2] == (GoalStatus.STATUS_SUCCEEDED, Result.SUCCESSFUL)


finite = st.floats(-10.0, 10.0)
values = st.one_of(finite, st.floats(), st.sampled_from([math.nan, math.inf, -1.0, 0.0]))


@settings(max_examples=20, deadline=None, suppress_health_check=list(HealthCheck))
@given(positions=st.lists(st.lists(values, min_size=1, max_size=7), min_size=0, max_size=3),
       times=st.lists(st.floats(-1.0, 0.3), min_size=0, max_size=3),
       tolerance=st.tuples(st.sampled_from(['joint1', 'elbow', 'shoulder_pan_joint']),
                           values, values, values),
       goal_time=st.integers(-3, 3))
def test_fuzzed_goals_are_refused_or_followed_and_never_give_an_unsafe_command(
        loop, positions, times, tolerance, goal_time):
    """
    Refuse a malformed goal with a code, or follow it: every command finite and in limits.

    The controller states meanwhile are finite too.
    """
    request = FollowJointTrajectory.Goal(
        trajectory=JointTrajectory(joint_names=loop.joints, points=[
            JointTrajectoryPoint(positions=p, time_from_start=Duration(
                sec=math.floor(t), nanosec=int((t - math.floor(t)) * 1e9) % 10**9))
            for p, t in zip(positions, times)]),
        path_tolerance=[JointTolerance(name=tolerance[0], position=tolerance[1],
                                       velocity=tolerance[2], acceleration=tolerance[3])],
        goal_time_tolerance=Duration(sec=goal_time))
    n = len(loop.commands)
    handle, _ = loop.send(request)
    loop.run(0.02)
    if handle.status not in (GoalStatus.STATUS_ABORTED, GoalStatus.STATUS_SUCCEEDED):
        cancel = handle.cancel_goal_async()
        loop.ros.spin_until(cancel.done)
    status, code, _ = loop.result(handle)
    assert code in (0, -1, -2, -3, -4, -5)
    commands = np.array([c.data for c in loop.commands[n:]])
    limit = np.asarray(loop.ctl.tracker.limit)
    assert np.all(np.isfinite(commands)) and np.all(np.abs(commands) <= limit)
    for state in loop.states[-3:]:
        for point in (state.reference, state.feedback, state.error):
            assert np.all(np.isfinite(point.positions + point.velocities))
    assert loop.ctl.action.running is None

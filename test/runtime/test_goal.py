"""goal.Goal: a FollowJointTrajectory goal's tolerances and end, without ROS."""

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from arm_control.messages import cdr
from arm_control.params import declarations, schema
from arm_control.runtime import goal, tracking

JOINTS = ['joint1', 'joint2']
MS = 1_000_000


def params(**values):
    return schema.defaults(declarations.CONTROLLER).replace(values)


def traj(times, positions, stamp_ns=0, names=JOINTS, velocities=None):
    """Make a JointTrajectory as `cdr` reads it."""
    return cdr.JointTrajectory(stamp_ns, list(names), np.array(times, float),
                               np.array(positions, float),
                               None if velocities is None else np.array(velocities, float),
                               None, None)


def started(msg, p=None, **tolerances):
    """Give a Tracker that took msg (it starts at the first state) and the goal on it."""
    tracker = tracking.Tracker(JOINTS)
    tracker.take(msg)
    return tracker, goal.Goal(JOINTS, msg, p or params(), **tolerances)


def follow(tracker, g, stamps, q=None, dq=None):
    """
    Run the goal over states at `stamps` (ns); the arm at q(t) (the reference's, by default).

    Returns the goal's end, the time of the state it ended at and how many feedbacks were due.
    """
    due = 0
    for t_ns in stamps:
        t = t_ns * 1e-9
        ref_q = tracker.reference.sample(t).q if tracker.reference is not None else np.zeros(2)
        position = ref_q if q is None else np.asarray(q(t), float)
        velocity = np.zeros(2) if dq is None else np.asarray(dq(t), float)
        step = tracker.state(t_ns, position, velocity)
        due += g.state(tracker, step, position, velocity)
        if g.end is not None:
            return g.end, t, due
    return None, None, due


def test_a_goal_followed_exactly_succeeds_at_its_last_point_and_not_before():
    """On the reference all along (and at rest at the end): SUCCESSFUL at the last point."""
    tracker, g = started(traj([0.5, 1.0], [[0.2, 0.1], [0.4, -0.2]], velocities=[[0.0] * 2] * 2),
                         params(**{'constraints.goal': [1e-6, 1e-6],
                                   'constraints.trajectory': [1e-6, 1e-6]}))
    end, t, _ = follow(tracker, g, range(0, 2 * 10**9, MS))
    assert end == ('succeeded', goal.SUCCESSFUL, 'Goal successfully reached!')
    assert t == pytest.approx(1.0)


def test_a_path_error_beyond_its_tolerance_aborts_and_the_arm_holds_where_it_is():
    """
    The arm lags 0.2 rad behind on joint2: with a 0.1 rad path tolerance, aborted, holding.

    Without a path tolerance (the default, 0) the same run is not aborted on the way.
    """
    msg = traj([1.0], [[0.0, 1.0]])
    lag = (lambda t: [0.0, max(0.0, t - 0.2)])
    tracker, g = started(msg, params(**{'constraints.trajectory': [0.1, 0.1]}))
    end, t, _ = follow(tracker, g, range(0, 2 * 10**9, MS), q=lag)
    assert end[:2] == ('aborted', goal.PATH_TOLERANCE_VIOLATED)
    assert 'joint2 position error' in end[2] and 'beyond 0.1' in end[2]
    assert 0.1 < t < 0.12
    held = tracker.state(int(t * 1e9) + MS, np.zeros(2), np.zeros(2)).ref
    assert np.allclose(held.q, lag(t)) and not held.dq.any()
    tracker, g = started(msg)
    end, t, _ = follow(tracker, g, range(0, 990 * MS, MS), q=lag)
    assert end is None


def test_a_goal_tolerance_not_met_in_goal_time_is_violated_and_met_in_time_succeeds():
    """
    Stop 0.05 rad short of the last point: GOAL_TOLERANCE_VIOLATED after goal_time.

    SUCCESSFUL when the arm gets there within goal_time; with goal_time 0, no limit.
    """
    msg = traj([0.5], [[0.5, 0.5]])
    short = (lambda t: [0.45, 0.5])
    p = params(**{'constraints.goal': [0.01, 0.01], 'constraints.goal_time': 0.3})
    tracker, g = started(msg, p)
    end, t, _ = follow(tracker, g, range(0, 2 * 10**9, MS), q=short)
    assert end[:2] == ('aborted', goal.GOAL_TOLERANCE_VIOLATED) and 'joint1 position' in end[2]
    assert 0.8 <= t <= 0.801                                  # goal_time after the point
    assert np.allclose(tracker.state(int(t * 1e9) + MS, np.zeros(2), np.zeros(2)).ref.q,
                       short(t))                             # it holds where it is
    tracker, g = started(msg, p)
    end, t, _ = follow(tracker, g, range(0, 2 * 10**9, MS),
                       q=lambda t: [0.45 if t < 0.7 else 0.5, 0.5])
    assert end[:2] == ('succeeded', goal.SUCCESSFUL) and t == pytest.approx(0.7)
    tracker, g = started(msg, params(**{'constraints.goal': [0.01, 0.01]}))
    assert follow(tracker, g, range(0, 100 * 10**9, 10 * MS), q=short)[0] is None


def test_a_moving_arm_at_its_goal_is_not_done_until_below_the_stopped_velocity_tolerance():
    """At the last point still moving at 0.1 rad/s: not done; stopped (below 0.01): done."""
    tracker, g = started(traj([0.2], [[0.0, 0.0]]))
    end, t, _ = follow(tracker, g, range(0, 10**9, MS),
                       dq=lambda t: [0.1 if t < 0.5 else 0.005, 0.0])
    assert end[0] == 'succeeded' and t == pytest.approx(0.5)


@pytest.mark.parametrize('given, default, want', [
    (0.0, 0.3, 0.3),        # zero: the default
    (0.2, 0.3, 0.2),        # positive: itself
    (-1.0, 0.3, 0.0),       # negative: none
    (-0.5, 0.3, 0.0),
    (0.0, 0.0, 0.0),        # no default: none
])
def test_a_goals_tolerance_is_its_own_the_default_or_none_as_control_msgs_says(
        given, default, want):
    """Path, goal and goal_time tolerances resolve as control_msgs' comments say."""
    p = params(**{'constraints.trajectory': [default, 0.7], 'constraints.goal': [default, 0.7],
                  'constraints.goal_time': default})
    g = goal.Goal(JOINTS, traj([1.0], [[0.0, 0.0]]), p,
                  path_tolerance=[('joint1', given, given, given)],
                  goal_tolerance=[('joint1', given, 0.0, given)], goal_time=given)
    assert g.path[0, 0] == want and g.goal[0, 0] == want and g.goal_time == want
    assert g.path[1].tolist() == [0.7, 0.0, 0.0]            # joint2: the defaults
    assert g.goal[1].tolist() == [0.7, 0.01, 0.0]
    assert g.path[0, 1] == max(given, 0.0) and g.goal[0, 1] == 0.01


@pytest.mark.parametrize('path, words', [
    ([('elbow', 0.1, 0.0, 0.0)], "'elbow', not among"),
    ([('joint1', 0.1, 0.0, 0.0), ('joint1', 0.2, 0.0, 0.0)], 'twice'),
    ([('joint1', float('nan'), 0.0, 0.0)], 'position of joint1'),
    ([('joint2', 0.1, float('inf'), 0.0)], 'velocity of joint2'),
    ([('joint2', 0.1, 0.0, '0.1')], 'acceleration of joint2'),
])
def test_a_malformed_tolerance_refuses_the_goal_naming_it(path, words):
    """Unknown or repeated joints and non-finite values: ValueError, INVALID_GOAL."""
    with pytest.raises(ValueError, match='path_tolerance') as err:
        goal.Goal(JOINTS, traj([1.0], [[0.0, 0.0]]), params(), path_tolerance=path)
    assert words in str(err.value)
    assert goal.Goal.refusal(err.value)[:2] == ('aborted', goal.INVALID_GOAL)


def test_refusals_carry_the_code_of_their_fault():
    """Wrong joints: INVALID_JOINTS; ending before the last state: OLD_HEADER_TIMESTAMP."""
    tracker = tracking.Tracker(JOINTS)
    tracker.state(5 * 10**9, np.zeros(2), np.zeros(2))
    for msg, code in ((traj([1.0], [[0.0, 0.0]], names=['joint1', 'elbow']),
                       goal.INVALID_JOINTS),
                      (traj([1.0], [[0.0, 0.0]], names=['joint1', 'joint1']),
                       goal.INVALID_JOINTS),
                      (traj([1.0], [[0.0, 0.0]], stamp_ns=3 * 10**9), goal.OLD_HEADER_TIMESTAMP),
                      (traj([1.0], [[np.nan, 0.0]]), goal.INVALID_GOAL),
                      (traj([1.0, 1.0], [[0.0, 0.0]] * 2), goal.INVALID_GOAL),
                      (traj([], np.zeros((0, 2))), goal.INVALID_GOAL)):
        with pytest.raises(ValueError) as err:
            tracker.check(msg)
        assert goal.Goal.refusal(err.value)[1] == code, err.value


def test_a_cancel_ends_the_goal_at_the_next_state_holding_the_position_there():
    """Canceled mid-way: canceled at the next state, and the arm holds that state's q."""
    tracker, g = started(traj([1.0], [[1.0, 1.0]]))
    follow(tracker, g, range(0, 300 * MS, MS))
    g.cancel()
    end, t, _ = follow(tracker, g, [300 * MS], q=lambda t: [0.25, 0.2])
    assert end == ('canceled', goal.SUCCESSFUL, '') and t == pytest.approx(0.3)
    assert tracker.state(301 * MS, np.zeros(2), np.zeros(2)).ref.q.tolist() == [0.25, 0.2]


def test_a_preempted_goal_ends_as_joint_trajectory_controller_ends_it():
    """Preempted: aborted, INVALID_GOAL, JTC's words; preempting an ended goal changes nothing."""
    tracker, g = started(traj([1.0], [[1.0, 1.0]]))
    g.preempt()
    assert g.end == ('aborted', goal.INVALID_GOAL, goal.PREEMPTED)
    assert follow(tracker, g, [0])[2] == 0              # ended: no feedback, no change
    tracker, g = started(traj([0.01], [[0.0, 0.0]]))
    follow(tracker, g, range(0, 20 * MS, MS))
    g.preempt()
    assert g.end[0] == 'succeeded'


def test_a_trajectory_refused_at_its_start_ends_the_goal_with_old_header_timestamp():
    """A goal whose trajectory ended before the state it was to start at: -3."""
    tracker = tracking.Tracker(JOINTS)
    tracker.state(0, np.zeros(2), np.zeros(2))
    msg = traj([0.5], [[1.0, 1.0]], stamp_ns=1)
    tracker.take(msg)
    g = goal.Goal(JOINTS, msg, params())
    assert follow(tracker, g, [900 * MS])[0][:2] == ('aborted', goal.OLD_HEADER_TIMESTAMP)


def test_a_stray_stamp_ends_no_goal():
    """A state stamped 50 s on (an outlier the next state undoes) is not checked."""
    tracker, g = started(traj([1.0], [[0.5, 0.5]]))
    assert follow(tracker, g, [*range(0, 100 * MS, MS), 50 * 10**9, 100 * MS])[0] is None
    assert tracker.counts['outlier'] == 1
    assert follow(tracker, g, range(101 * MS, 1100 * MS, MS))[0][0] == 'succeeded'


def test_feedback_is_due_at_the_first_state_and_every_period_of_the_states_time():
    """20 Hz over 1 s of 1 kHz states: 20 feedbacks, whatever the states' own rate."""
    for step_ns in (MS, 3 * MS):
        tracker, g = started(traj([5.0], [[1.0, 1.0]]), params(action_monitor_rate=20.0))
        assert follow(tracker, g, range(0, 10**9, step_ns))[2] == 20


finite = st.floats(-1e3, 1e3, allow_nan=False)
value = st.one_of(finite, st.floats(), st.sampled_from([0.0, -1.0, math.inf, -math.inf]),
                  st.integers(-5, 5), st.text(max_size=3), st.none())
tolerance = st.tuples(st.sampled_from(JOINTS + ['elbow', '', 'joint1 ']), value, value, value)


@given(st.lists(tolerance, max_size=4), st.lists(tolerance, max_size=4), value)
def test_fuzzed_tolerances_are_refused_or_give_finite_non_negative_ones(path, goal_tol, time):
    """Whatever the tolerances, a goal is refused (ValueError) or has finite ones >= 0."""
    try:
        g = goal.Goal(JOINTS, traj([1.0], [[0.0, 0.0]]), params(), path_tolerance=path,
                      goal_tolerance=goal_tol, goal_time=time)
    except ValueError as err:
        assert goal.Goal.refusal(err)[1] == goal.INVALID_GOAL
        return
    for t in (g.path, g.goal, np.array([g.goal_time])):
        assert np.all(np.isfinite(t)) and np.all(t >= 0)

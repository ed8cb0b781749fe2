"""
A FollowJointTrajectory goal without ROS: its tolerances, and when and how it ends.

The controller node converts the action's messages and calls a `Goal` at each state; the rules
are joint_trajectory_controller's (Jazzy):

- tolerances (position, velocity, acceleration, per joint): a goal's own for the joints it
  names, else the parameters' (path: `constraints.trajectory` on the position; goal:
  `constraints.goal` on the position, `constraints.stopped_velocity_tolerance` on the velocity;
  the time after the last point: `constraints.goal_time`). In a goal 0 means the default and a
  negative value none; in the parameters 0 means none, and a goal_time of 0 no limit. A
  tolerance that is not a finite number, or that names a joint not the arm's or a joint twice,
  refuses the goal with INVALID_GOAL (joint_trajectory_controller logs it and uses its
  defaults: a tolerance asked for is kept or refused here, never dropped);
- path: at each state before the trajectory's last point (and at the first state whatever its
  time), each joint's |q_d - q| and |q_d' - q'| within its path tolerance, else the goal is
  aborted with PATH_TOLERANCE_VIOLATED and the arm holds where it is. The states carry no
  acceleration: its error counts as zero, as in joint_trajectory_controller without an
  acceleration state interface;
- from the last point's time on: the goal tolerances met, SUCCESSFUL (the last point is held);
  not yet, it waits up to goal_time after that point, then GOAL_TOLERANCE_VIOLATED, holding;
- a cancel ends the goal at the next state, canceled, holding the position measured there;
- a new goal or a trajectory on the topic preempts it: aborted with INVALID_GOAL;
- a trajectory refused when it was to start (it ended before that state) ends the goal with
  OLD_HEADER_TIMESTAMP; a goal refused at once has the code of its fault (`refusal`);
- feedback is due at the goal's first state and then every `1 / action_monitor_rate` of the
  states' time, so that a lockstep run gives the same feedback whatever the wall clock does;
- a state the Tracker takes provisionally (a stamp off the stream: `Tracker.state`) is not
  checked: a stray stamp ends no goal.
"""

import math

import numpy as np

from ..messages.joint_messages import JointNamesError
from .tracking import LateError

# FollowJointTrajectory.Result's error codes
SUCCESSFUL, INVALID_GOAL, INVALID_JOINTS, OLD_HEADER_TIMESTAMP = 0, -1, -2, -3
PATH_TOLERANCE_VIOLATED, GOAL_TOLERANCE_VIOLATED = -4, -5
PREEMPTED = 'Current goal preempted by new incoming action.'     # joint_trajectory_controller's
COMPONENTS = ('position', 'velocity', 'acceleration')
EPSILON = 1e-9      # s: a feedback due at a state stamped within a rounding error of its time


class Goal:
    """
    Check a goal's trajectory at each state and end it as joint_trajectory_controller does.

    Parameters
    ----------
    joints : sequence of str
        The controller's joints, in the order of q.
    trajectory : cdr.JointTrajectory
        The goal's trajectory, the object the Tracker takes (`Tracker.take`): the goal is
        followed while it is the Tracker's.
    p : schema.Params
        The controller's parameters: `constraints.*` and `action_monitor_rate`.
    path_tolerance, goal_tolerance : sequence of tuple, optional
        The goal's (name, position, velocity, acceleration) of each JointTolerance.
    goal_time : float, optional
        The goal's goal_time_tolerance (s).
    multi_dof : bool, optional
        The goal has a multi-DOF trajectory or component tolerances (refused: the arm has no
        multi-DOF joint).

    Attributes
    ----------
    path, goal : ndarray, shape (n, 3)
        The tolerances in force on each joint's position, velocity and acceleration error
        (rad, rad/s, rad/s^2; 0: none).
    goal_time : float
        How long after the last point the goal tolerances may take to be met (s; 0: no limit).
    end : tuple or None
        (status, error_code, error_string) once ended, status 'succeeded', 'aborted' or
        'canceled'; None while it runs.

    Raises
    ------
    ValueError
        For a malformed tolerance, naming it (the goal is refused with INVALID_GOAL).

    """

    def __init__(self, joints, trajectory, p, path_tolerance=(), goal_tolerance=(),
                 goal_time=0.0, multi_dof=False):
        if multi_dof:
            raise ValueError('a multi-DOF trajectory or component tolerance: the arm has no '
                             'multi-DOF joint')
        self.joints, self.trajectory = list(joints), trajectory
        n = len(self.joints)
        c = p.constraints
        path = np.zeros((n, 3))
        path[:, 0] = c.trajectory
        goal = np.zeros((n, 3))
        goal[:, 0], goal[:, 1] = c.goal, c.stopped_velocity_tolerance
        self.path = self._merge(path, path_tolerance, 'path_tolerance')
        self.goal = self._merge(goal, goal_tolerance, 'goal_tolerance')
        self.goal_time = self._resolve(c.goal_time, goal_time, 'goal_time_tolerance')
        # position and velocity columns as lists, checked at every state: faster than numpy on
        # a joint vector; a column without a tolerance is not checked at all
        self._checks = [[(k, column.tolist()) for k, column in enumerate(t.T[:2]) if column.any()]
                        for t in (self.path, self.goal)]
        self.period = 1.0 / p.action_monitor_rate
        self.end, self._next, self._cancel, self._checked = None, None, False, False

    @staticmethod
    def _resolve(default, value, what):
        """Resolve a goal's tolerance: above 0 itself, below 0 none (0), 0 the default."""
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise ValueError(f'{what} {value!r} is not a finite number')
        return float(value) if value > 0 else 0.0 if value < 0 else float(default)

    def _merge(self, default, given, what):
        tolerances, named = default.copy(), set()
        for name, *values in given:
            if name not in self.joints:
                raise ValueError(f'{what} names {name!r}, not among the arm\'s joints '
                                 f'{self.joints}')
            if name in named:
                raise ValueError(f'{what} names {name!r} twice')
            named.add(name)
            i = self.joints.index(name)
            for k, value in enumerate(values):
                tolerances[i, k] = self._resolve(default[i, k], value,
                                                 f'{what} {COMPONENTS[k]} of {name}')
        return tolerances

    @staticmethod
    def refusal(err):
        """
        Give the end of a goal refused at once (`Tracker.check`'s or this class's fault).

        Parameters
        ----------
        err : ValueError
            The fault.

        Returns
        -------
        tuple
            ('aborted', error_code, the fault's text): INVALID_JOINTS for its joints,
            OLD_HEADER_TIMESTAMP for a trajectory that ends before the last state,
            INVALID_GOAL otherwise.

        """
        code = INVALID_JOINTS if isinstance(err, JointNamesError) else \
            OLD_HEADER_TIMESTAMP if isinstance(err, LateError) else INVALID_GOAL
        return 'aborted', code, str(err)

    def cancel(self):
        """Ask for a cancel: the goal ends canceled at the next state (`state`)."""
        self._cancel = True

    def preempt(self):
        """End the goal for a new goal or trajectory: aborted with INVALID_GOAL."""
        if self.end is None:
            self.end = 'aborted', INVALID_GOAL, PREEMPTED

    def state(self, tracker, step, q, dq):
        """
        Check the goal at a state the Tracker answered; set `end` if it ends there.

        A goal that ends holding (a cancel, a violation) makes the Tracker hold q
        (`Tracker.hold`).

        Parameters
        ----------
        tracker : tracking.Tracker
            The Tracker that took the goal's trajectory.
        step : tracking.Step
            Its step at this state.
        q : ndarray, shape (n,)
            The measured positions (rad).
        dq : ndarray, shape (n,)
            The measured velocities (rad/s).

        Returns
        -------
        bool
            Whether feedback is due at this state.

        """
        if self.end is not None or tracker.provisional:     # the next state decides on it
            return False
        due = self._next is None or step.t >= self._next - EPSILON
        if due:
            self._next = step.t + self.period
        if self._cancel:
            return self._hold(tracker, q, 'canceled', SUCCESSFUL, '', due)
        current, pending = tracker.current, tracker.pending
        if pending is not None and pending[0] is self.trajectory:
            return due                          # it starts at the next state
        if current is None or current[0] is not self.trajectory:
            self.end = 'aborted', OLD_HEADER_TIMESTAMP, \
                'the trajectory ended before the state it was to start at'
            return due
        end_time = tracker.reference.end_time
        errors = (step.ref.q - q).tolist(), (step.ref.dq - dq).tolist()
        first, self._checked = not self._checked, True
        if step.t < end_time or first:
            fault = self._violation(self._checks[0], errors)
            if fault:
                return self._hold(tracker, q, 'aborted', PATH_TOLERANCE_VIOLATED,
                                  f'Aborted due to path tolerance violation: {fault}', due)
        if step.t < end_time:
            return due
        fault = self._violation(self._checks[1], errors)
        if not fault:
            self.end = 'succeeded', SUCCESSFUL, 'Goal successfully reached!'
        elif self.goal_time and step.t - end_time > self.goal_time:
            return self._hold(tracker, q, 'aborted', GOAL_TOLERANCE_VIOLATED,
                              f'Aborted due to goal tolerance violation: {fault}, '
                              f'{step.t - end_time:.3f} s after the last point', due)
        return due

    def _hold(self, tracker, q, status, code, text, due):
        self.end = status, code, text
        tracker.hold(q)
        return due

    def _violation(self, checks, errors):
        """Say the first error beyond its tolerance ('' if none); the acceleration's is 0."""
        for k, limits in checks:
            for i, (limit, error) in enumerate(zip(limits, errors[k])):
                if limit > 0 and abs(error) > limit:
                    return (f'{self.joints[i]} {COMPONENTS[k]} error {error:.6g} beyond '
                            f'{limit:g}')
        return ''

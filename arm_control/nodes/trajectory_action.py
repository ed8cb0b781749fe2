"""
The controller's `~/follow_joint_trajectory` action server (control_msgs FollowJointTrajectory).

Message conversion only: the trajectory is read by `cdr` and checked by the controller's
Tracker (`Tracker.check`, the topic's code), the tolerances and the end of a goal are
`goal.Goal`'s. Nothing here waits: a goal is checked in the goal callback (rclpy calls the
accepted callback right after it, in the same task, with nothing in between), and a refused one
(wrong joints, malformed, too old, a malformed tolerance) is accepted only to be aborted at
once with its error code and reason, so that a client learns why (joint_trajectory_controller
rejects it, and its client learns nothing); it never touches the goal that runs. A goal
accepted preempts the one that runs; it is checked at each state the controller answers
(`state`), which ends it and publishes its feedback; the execute callback is a coroutine
awaiting the future that `state` completes, so that no callback blocks the executor.
"""

from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.serialization import serialize_message
from rclpy.task import Future

from . import convert
from ..messages import cdr, stamps
from ..runtime import goal

FINISH = {'succeeded': 'succeed', 'aborted': 'abort', 'canceled': 'canceled'}


def _tolerances(msgs):
    return [(t.name, t.position, t.velocity, t.acceleration) for t in msgs]


class TrajectoryAction:
    """
    Serve FollowJointTrajectory on a controller node (the module docstring).

    Parameters
    ----------
    node : controller.ControllerNode
        The controller: its `tracker`, `joints` and parameters `p`.

    """

    def __init__(self, node):
        self.node, self.running, self._checked, self._results = node, None, None, {}
        self.feedback = FollowJointTrajectory.Feedback(joint_names=list(node.joints))
        self.server = ActionServer(node, FollowJointTrajectory, '~/follow_joint_trajectory',
                                   self.execute, goal_callback=self.on_goal,
                                   handle_accepted_callback=self.on_accepted,
                                   cancel_callback=self.on_cancel)

    def on_goal(self, request):
        """
        Check a goal (accepted either way: a refused one is aborted at once, `on_accepted`).

        Parameters
        ----------
        request : control_msgs.action.FollowJointTrajectory.Goal
            The goal.

        Returns
        -------
        rclpy.action.GoalResponse
            ACCEPT.

        """
        node = self.node
        try:
            msg = cdr.read_joint_trajectory(serialize_message(request.trajectory))
            node.tracker.check(msg)
            multi = request.multi_dof_trajectory
            checked = goal.Goal(
                node.joints, msg, node.p, _tolerances(request.path_tolerance),
                _tolerances(request.goal_tolerance),
                stamps.ns(request.goal_time_tolerance) * 1e-9,
                multi_dof=bool(multi.joint_names or multi.points or
                               request.component_path_tolerance or
                               request.component_goal_tolerance))
        except ValueError as err:
            checked = goal.Goal.refusal(err)
            node.tracker.note('error', 'refused goal', f'goal refused: {err}')
        self._checked = checked
        return GoalResponse.ACCEPT

    def on_accepted(self, handle):
        """
        Execute a goal checked by `on_goal`: abort a refused one, or start it.

        Parameters
        ----------
        handle : rclpy.action.server.ServerGoalHandle
            The goal's handle.

        """
        checked, self._checked = self._checked, None     # on_goal's, just before
        future = self._results[bytes(handle.goal_id.uuid)] = Future()
        handle.execute()
        if isinstance(checked, tuple):
            self._finish(handle, future, checked)
            return
        self.preempt()
        self.node.tracker.take(checked.trajectory)
        self.running = checked, handle, future

    async def execute(self, handle):
        """
        Wait for the goal's end (`state`, `preempt`) without blocking the executor.

        Parameters
        ----------
        handle : rclpy.action.server.ServerGoalHandle
            The goal's handle.

        Returns
        -------
        control_msgs.action.FollowJointTrajectory.Result
            Its result.

        """
        return await self._results.pop(bytes(handle.goal_id.uuid))

    def on_cancel(self, handle):
        """
        Accept a cancel of the goal that runs: it ends at the next state (`goal.Goal.cancel`).

        Parameters
        ----------
        handle : rclpy.action.server.ServerGoalHandle
            The goal's handle.

        Returns
        -------
        rclpy.action.CancelResponse
            ACCEPT for the goal that runs, REJECT for another.

        """
        if self.running is None or self.running[1] is not handle:
            return CancelResponse.REJECT
        self.running[0].cancel()
        return CancelResponse.ACCEPT

    def preempt(self):
        """End the goal that runs, if any, for a new goal or trajectory."""
        if self.running is not None:
            checked, handle, future = self.running
            checked.preempt()
            self._finish(handle, future, checked.end)

    def state(self, step, t_ns, q, dq):
        """
        Check the goal that runs at a state; publish its feedback when due, end it if it ends.

        Parameters
        ----------
        step : tracking.Step
            The Tracker's step at the state.
        t_ns : int
            The state's stamp (ns).
        q, dq : ndarray, shape (n,)
            The measured positions (rad) and velocities (rad/s).

        """
        checked, handle, future = self.running
        if checked.state(self.node.tracker, step, q, dq):
            handle.publish_feedback(convert.feedback(self.feedback, t_ns, step.ref, q, dq))
        if checked.end is not None:
            self._finish(handle, future, checked.end)

    def _finish(self, handle, future, end):
        status, code, text = end
        if self.running is not None and self.running[1] is handle:
            self.running = None
        getattr(handle, FINISH[status])()
        future.set_result(FollowJointTrajectory.Result(error_code=code, error_string=text))
        self.node.tracker.note('info' if status == 'succeeded' else 'warning', f'goal {status}',
                               f'goal {status}' + (f': {text}' if text else ''))

    def destroy(self):
        """Destroy the action server."""
        self.server.destroy()

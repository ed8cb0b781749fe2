"""
Controller node: any law of `control`, chosen by the parameter `type`, swappable at runtime.

Subscribes `joint_states` and `joint_trajectory` (joint_trajectory_controller semantics), serves
its FollowJointTrajectory action `~/follow_joint_trajectory` (`trajectory_action`), publishes
`effort_controller/commands` and, for plotting and analysis, `~/reference` (the reference sampled
at each state), `~/error` (e, e' and the torque before saturation) and `~/controller_state`
(joint_trajectory_controller's JointTrajectoryControllerState). Reports on `/diagnostics`
(`diagnostics.controller`). The arm is its parameters' (`robot`, `robot_description`) or, with
`robot: topic`, the robot_description topic's (`ros_params.Robot`): it commands nothing before.
Parameter changes are checked and designed in a worker thread while the loop goes on
(`param_service`).
"""

import sys
import time

import numpy as np
from control_msgs.msg import JointTrajectoryControllerState
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from . import convert, logs, param_service, reporter, ros_params, spin, trajectory_action
from ..configure import arms, builders
from ..messages import cdr, joint_messages
from ..runtime import diagnostics, tracking
from ..params import declarations
from ..runtime.diagnostic_windows import Durations


# parameters that leave the law as it is: a change of them is not a new law
GOAL_ONLY = ('diagnostics.', 'constraints.', 'action_monitor_rate')


class ControllerNode(Node):
    """
    Control the arm with the law of the parameter `type` (module docstring).

    Parameters
    ----------
    law_type : {'pd', 'pid', 'pdg', 'ctc'}, optional
        Overrides the parameter `type` at start.
    events_executor : bool, optional
        Spun by rclpy's EventsExecutor (the demo's), which gives the states no MessageInfo (whose
        DDS source timestamp dates their age for /diagnostics) and does not await a coroutine
        callback: the states' age is not measured, and rclpy's own parameter services design
        on the loop.
    **kwargs : dict
        Passed to rclpy.node.Node (context, parameter_overrides, ...).

    """

    def __init__(self, law_type=None, events_executor=False, **kwargs):
        super().__init__('controller', start_parameter_services=events_executor, **kwargs)
        # a gain change is checked and designed in a worker thread (`param_service`) while the
        # loop goes on, python-control's place() in a process of its own (`ctc_design`)
        self.parameter_service = None if events_executor else \
            param_service.ParameterService(self)
        self.law_type, self.message_info, self.tracker = law_type, not events_executor, None
        self.action = None
        self.robot = ros_params.Robot(self, self.start)

    def start(self, description):
        """
        Declare the parameters on the arm and start controlling it (`ros_params.Robot`).

        Parameters
        ----------
        description : str or None
            The URDF text of the robot_description topic; None for the parameters' arm.

        """
        law_type, message_info = self.law_type, self.message_info
        built = ros_params.declare(self, declarations.CONTROLLER, self.configure,
                                   start={'type': law_type} if law_type else None,
                                   description=description)
        self.p = built.p
        self.joints = self.p.joints
        self.tracker = tracking.Tracker(self.joints, report=logs.Throttled(self.get_logger()),
                                        mimic=arms.arm_of(self.p).mimic)
        self.configure(built)
        self.command_pub = convert.publisher(self, Float64MultiArray, 'effort_controller/commands')
        self.reference_pub = convert.publisher(self, JointTrajectory, '~/reference')
        self.error_pub = convert.publisher(self, JointState, '~/error')
        self.state_pub = convert.publisher(self, JointTrajectoryControllerState,
                                           '~/controller_state')
        # messages filled in again at each state
        self.command_msg = self.reference_msg = self.error_msg = self.state_msg = None
        self.action = trajectory_action.TrajectoryAction(self)
        # raw, read by `cdr` in about half of rclpy's time, without a Python message
        self.state_sub = self.create_subscription(
            JointState, 'joint_states', (lambda data, info: self.on_state(data, info))
            if message_info else self.on_state, QoSProfile(depth=10), raw=True)
        # volatile, so that every publisher matches (a transient-local subscription refuses
        # volatile ones); raw, read by `cdr` in one pass instead of an object per point
        self.create_subscription(JointTrajectory, 'joint_trajectory', self.on_trajectory,
                                 QoSProfile(depth=10), raw=True)
        self.create_timer(0.05, self.watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.order = joint_messages.JointOrder(self.joints)
        self.update_time, self.state_age = Durations(), Durations()
        self.reporter = reporter.Reporter(self, 'control loop', ', '.join(self.joints),
                                          self.p.diagnostics.period, time.monotonic_ns())
        self.get_logger().info(f'{self.p.type} on joints {self.joints} of '
                               f'{arms.arm_of(self.p).name}, {self.p.command_interface} '
                               f'commands within +-{np.ravel(self.tracker.limit).tolist()}')

    def configure(self, built):
        """
        Take the law of `type` built: it takes over at the next state (`Tracker.switch`).

        A change of the diagnostics' thresholds alone leaves the law as it is. At runtime it is
        called in the parameter worker (`param_service`), beside the loop's callbacks: what
        they read is set whole.

        Parameters
        ----------
        built : builders.Built
            Every parameter's value and the laws they build (`ros_params.declare`).

        """
        p = built.p
        changed = self.p.type != p.type
        new, old = p.to_dict(), self.p.to_dict()
        law = built.law if self.tracker.law is None or any(
            new[k] != old[k] for k in new if not k.startswith(GOAL_ONLY)) else None
        self.p = p
        self.tracker.limit = builders.command_limit(p)
        self.tracker.max_gap_ns = int(p.max_stamp_jump * 1e9)
        self.tracker.max_pause_ns = int(p.state_timeout * 1e9)
        if law is not None:
            self.tracker.switch(law, p.bumpless)
        if changed:
            self.get_logger().info(f'switched to {p.type}' + (
                ' (bumpless)' if p.bumpless and p.type in ('pid', 'ctc') else ''))

    def on_trajectory(self, data):
        """
        Take a trajectory (`Tracker.trajectory`); a refused one is logged and counted.

        One taken preempts the running goal of the action (`trajectory_action`).

        Parameters
        ----------
        data : bytes
            The serialized JointTrajectory (a raw subscription, read by `cdr`).

        """
        try:
            taken = self.tracker.trajectory(cdr.read_joint_trajectory(data))
        except ValueError as err:
            self.tracker.note('error', 'refused trajectory',
                              f'trajectory refused, keeping the current one: {err}')
            return
        if taken:
            self.action.preempt()

    def on_state(self, data, info=None):
        """
        Answer the newest state with the law's command, check the goal, publish the reference.

        States that queued behind this one while the controller was busy are taken with it
        (`queued_states`), and only the newest valid one is answered, the others counted as
        skipped: answering each in turn sent torques for states some periods old, one after
        another (at 500 Hz on a busy machine a backlog of 10 states, 20 ms, held for a second).
        A malformed one among them is refused and does not displace a valid one. In lockstep
        one state is in flight: nothing queues.

        ~/reference, ~/error and ~/controller_state are built only when something listens,
        and not again for a state sent again (`Tracker.state`), nor is the goal checked again.

        Parameters
        ----------
        data : bytes
            The serialized sensor_msgs/JointState (a raw subscription, read by `cdr`); a bad
            state is logged and refused.
        info : dict, optional
            Its MessageInfo; its source_timestamp (ns, system clock) dates its age.

        """
        state = self.read_state(data, info)
        for data, info in self.queued_states():
            newer = self.read_state(data, info)
            if newer is not None:
                if state is not None:
                    self.tracker.counts['skipped'] += 1
                state = newer
        if state is None:
            return
        t_ns, q, dq = state
        start = time.perf_counter_ns()
        step = self.tracker.state(t_ns, q, dq)
        self.update_time.add(time.perf_counter_ns() - start)
        if step is None:
            return
        self.tracker.heard(time.monotonic_ns())
        self.command_msg = convert.command(step.command, t_ns, self.command_msg)
        self.command_pub.publish(self.command_msg)
        if step.again:          # a state sent again: its reference and error went out with it
            return
        ref = step.ref
        if self.reference_pub.get_subscription_count():     # built only for a listener
            self.reference_msg = convert.reference(self.joints, t_ns, ref, self.reference_msg)
            self.reference_pub.publish(self.reference_msg)
        if self.error_pub.get_subscription_count():
            self.error_msg = convert.joint_state(self.joints, t_ns, ref.q - q, ref.dq - dq,
                                                 step.tau, self.error_msg)
            self.error_pub.publish(self.error_msg)
        if self.state_pub.get_subscription_count():
            self.state_msg = convert.controller_state(self.joints, t_ns, ref, q, dq,
                                                      step.command, self.state_msg)
            self.state_pub.publish(self.state_msg)
        if self.action.running is not None:
            self.action.state(step, t_ns, q, dq)

    def read_state(self, data, info):
        """
        Read a state, dating its age; a malformed one is logged and counted.

        Parameters
        ----------
        data : bytes
            The serialized sensor_msgs/JointState.
        info : dict or None
            Its MessageInfo; its source_timestamp dates its age.

        Returns
        -------
        tuple or None
            Its stamp (ns) and q, dq in the law's joint order; None if malformed.

        """
        if info is not None:        # the plant published the state then (DDS, system clock)
            self.state_age.add(time.time_ns() - info['source_timestamp'])
        try:
            msg = cdr.read_joint_state(data)
            q, dq = self.order(msg.name, msg.position, msg.velocity)
        except ValueError as err:
            self.tracker.note('warning', 'refused state', f'joint_states refused: {err}')
            return None
        return msg.stamp_ns, q, dq

    def queued_states(self):
        """
        Take the states waiting in the subscription, oldest first.

        Yields
        ------
        tuple
            The serialized state (bytes) and its MessageInfo (None under the EventsExecutor).

        """
        sub = self.state_sub
        while True:
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
            if taken is None:
                return
            yield taken[0], taken[1] if self.message_info else None

    def destroy_node(self):
        """
        Destroy the node once a parameter change under way is done (`param_service`).

        Its action server first: rclpy's destroy_node leaves waitables alone.

        Returns
        -------
        bool
            rclpy's Node.destroy_node's.

        """
        if self.parameter_service is not None:
            self.parameter_service.shutdown()
        if self.action is not None:
            self.action.destroy()
        return super().destroy_node()

    def watch(self):
        """Check the state timeout and, when due, report on /diagnostics (every 50 ms)."""
        self.watch_states()
        now = time.monotonic_ns()
        if not self.reporter.due(now):
            return
        integral = getattr(self.tracker.law, 'integral', None)
        counts = {**self.tracker.counts, 'frozen': getattr(integral, 'frozen', 0)}
        seconds, grown = self.reporter.take(now, counts)
        last = self.tracker.last_wall_ns
        since = None if last is None else (now - last) * 1e-9
        self.reporter.publish(diagnostics.controller(
            self.p, seconds, grown, counts, self.update_time.take(), self.state_age.take(),
            since, integral is not None))

    def watch_states(self):
        """Command zero torque once if no state came for state_timeout (`Tracker.timed_out`)."""
        if self.tracker.timed_out(time.monotonic_ns(), self.p.state_timeout):
            self.command_pub.publish(convert.command(np.zeros(len(self.joints)),
                                                     self.tracker.last_ns))
            self.get_logger().warning(f'no joint_states for {self.p.state_timeout} s: '
                                      f'zero torque, waiting')


def main(args=None, law_type=None):
    """
    Run the controller node as an executable (`spin.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).
    law_type : {'pd', 'pid', 'pdg', 'ctc'}, optional
        Overrides the parameter `type`.

    """
    sys.exit(spin.main(lambda: ControllerNode(law_type), args))


def pd_main(args=None):
    """
    Run the PD controller as an executable (`spin.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    main(args, 'pd')


def pid_main(args=None):
    """
    Run the PID controller as an executable (`spin.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    main(args, 'pid')


def pdg_main(args=None):
    """
    Run the PD + gravity compensation controller (`spin.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    main(args, 'pdg')


def ctc_main(args=None):
    """
    Run the computed torque controller as an executable (`spin.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    main(args, 'ctc')

"""
Plant node: the simulated arm (`arm_plant.Plant`) behind ROS topics.

Publishes `joint_states` (effort = torque applied after saturation), takes
`effort_controller/commands` (std_msgs/Float64MultiArray in `joints` order). In `stepping` mode it
publishes `/clock` and advances one step per command, however long the command takes; in
`realtime` mode a wall-clock timer steps it at `rate_hz` (`stepping.Lockstep`,
`stepping.Realtime`: the stepping itself). Reports on
`/diagnostics` (`diagnostics.plant`) from the timer it has in either mode. The arm is its
parameters' (`robot`, `robot_description`) or, with `robot: topic`, the robot_description
topic's (`ros_params.Robot`: nothing is published before); with publish_robot_description it
publishes its URDF there. Joints at their position limits (`joint_limits`) are logged.
"""

import collections
import sys
import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import Trigger

from . import convert, logs, reporter, ros_params, spin
from ..configure import arms, builders
from ..messages import cdr, stamps
from ..runtime import diagnostics, stepping
from ..params import declarations


class PlantNode(Node):
    """
    Simulate the arm behind ROS topics (module docstring).

    Parameters
    ----------
    **kwargs : dict
        Passed to rclpy.node.Node (context, parameter_overrides, ...).

    """

    def __init__(self, **kwargs):
        super().__init__('plant', **kwargs)
        self.plant = self.stepper = None
        self.robot = ros_params.Robot(self, self.start)

    def start(self, description):
        """
        Declare the parameters on the arm and start simulating it (`ros_params.Robot`).

        Parameters
        ----------
        description : str or None
            The URDF text of the robot_description topic; None for the parameters' arm.

        """
        built = ros_params.declare(self, declarations.PLANT, self.configure,
                                   check=builders.check_keeps_up, description=description)
        self.p = built.p
        self.lockstep = self.p.mode == 'lockstep'
        self.log = logs.Throttled(self.get_logger())
        self.stepper = (stepping.Lockstep if self.lockstep else stepping.Realtime)(
            None, int(round(1e9 / self.p.rate_hz)), self.p.joints, None, self.log)
        self.configure(built)
        self.state_pub = convert.publisher(self, JointState, 'joint_states')
        self.state_msg = None           # the joint_states message, filled in again at each step
        self.command_sub = self.create_subscription(     # raw, read by `cdr`
            Float64MultiArray, 'effort_controller/commands', self.on_command, QoSProfile(depth=10),
            raw=True)
        self.create_service(Trigger, '~/reset', self.on_reset)
        self.refused = 0
        self.counts = collections.Counter()     # for /diagnostics, beside the stepper's
        self.reporter = reporter.Reporter(self, 'simulated arm', ', '.join(self.p.joints),
                                          self.p.diagnostics.period, time.monotonic_ns())
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)   # timers in wall time, whatever
        # the ROS time; timeouts are measured with time.monotonic_ns, the same clock
        if self.lockstep:
            self.clock_pub = convert.publisher(self, ClockMsg, '/clock')
            self.clock_msg = ClockMsg()
            timeout = self.p.lockstep_timeout       # the start, the waits and the opt-in
            period = min(0.05, 0.5 * timeout) if timeout else 0.05
            self.create_timer(period, self.watch_lockstep, clock=self.steady)
        else:
            self.create_timer(self.stepper.dt_ns * 1e-9, self.tick, clock=self.steady)
        if self.p.publish_robot_description:
            self.description_pub = self.create_publisher(String, 'robot_description', QoSProfile(
                depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.description_pub.publish(String(data=builders.robot_urdf(self.p)))
        self.get_logger().info(
            f'{self.p.mode} at {self.p.rate_hz:g} Hz, {arms.arm_of(self.p).name}, '
            f'joints {self.p.joints}, q0 {self.p.initial_position}, '
            f'{builders.describe_plant(self.p)}')

    def configure(self, built):
        """
        Take the arm built from the parameters, keeping the state of the one before.

        Parameters
        ----------
        built : builders.Built
            Every parameter's value and the plant they build (`ros_params.declare`).

        """
        p = built.p
        old, self.p = self.plant, p
        self.plant = self.stepper.plant = built.plant
        self.stepper.timeout = p.lockstep_timeout if self.lockstep else p.command_timeout
        if self.lockstep:
            self.stepper.listeners = p.lockstep_listeners
        if old is not None:
            self.plant.take_state(old)

    def publish_state(self):
        """Publish the measured state on joint_states (and, in lockstep, its time on /clock)."""
        if self.lockstep:
            t_ns = self.stepper.now_ns()
            if self.clock_pub.get_subscription_count():
                convert.set_time(self.clock_msg.clock, t_ns)
                self.clock_pub.publish(self.clock_msg)
        else:
            t_ns = self.get_clock().now().nanoseconds
            if self.state_msg is not None and t_ns <= stamps.ns(self.state_msg.header.stamp):
                self.log('warning', 'time stands still', f'joint_states stamped {t_ns * 1e-9:.9f}'
                         f' s again: the ROS time stands still (use_sim_time '
                         f'{self.get_clock().ros_time_is_active}, and /clock does not advance '
                         f'it); a controller skips a state stamped as the one before')
        self.state_msg = convert.joint_state(self.p.joints, t_ns, *self.plant.measure(),
                                             self.plant.tau, self.state_msg)
        self.state_pub.publish(self.state_msg)
        self.counts['published'] += 1

    def on_command(self, data):
        """
        Take a command as ros2_control's forward controller does.

        Wrong sizes and non-finite values are refused (the last valid command stays); all-NaN
        is "no command yet".

        Parameters
        ----------
        data : bytes
            The serialized std_msgs/Float64MultiArray (a raw subscription, read by `cdr`):
            the command, in `joints` order (N m, or V).

        """
        self.counts['commands'] += 1
        try:
            msg = cdr.read_float64_multi_array(data)
            tau = convert.command_values(msg, self.p.joints)
            answered = convert.answered_ns(msg) if self.stepper.answers else None
        except ValueError as err:
            self.refused += 1
            self.log('error', 'refused command', f'command refused: {err}')
            return
        if self.stepper.on_command(tau, answered, time.monotonic_ns()):
            self.publish_state()

    def watch_lockstep(self):
        """Start once a controller listens, and watch the graph for it (`Lockstep.watch`)."""
        self.report()
        if self.stepper.watch(time.monotonic_ns(), self.state_pub.get_subscription_count(),
                              self.command_sub.get_publisher_count()):
            self.publish_state()

    def tick(self):
        """Step through the periods passed, in realtime mode (`stepping.Realtime.tick`)."""
        self.report()
        if self.stepper.tick(time.monotonic_ns()):
            self.publish_state()

    def report(self):
        """Report on /diagnostics when due: the counts over the window (`diagnostics.plant`)."""
        now = time.monotonic_ns()
        if not self.reporter.due(now):
            return
        s = self.stepper
        counts = {**self.counts, **s.counts, 'steps': s.k, 'misses': s.misses,
                  'refused': self.refused}
        seconds, grown = self.reporter.take(now, counts)
        self.reporter.publish(diagnostics.plant(self.p, seconds, grown, counts, s.started,
                                                s.diverged, s.alone))

    def on_reset(self, request, response):
        """
        Reset the arm to initial_position (the ~/reset service; the stepper's reset).

        Parameters
        ----------
        request : std_srvs.srv.Trigger.Request
            The request (empty).
        response : std_srvs.srv.Trigger.Response
            The response to fill in.

        Returns
        -------
        std_srvs.srv.Trigger.Response
            `response`, successful.

        """
        if self.stepper.reset(time.monotonic_ns()):
            self.publish_state()
        response.success, response.message = True, f'state reset to {self.p.initial_position}'
        return response


def main(args=None):
    """
    Run the plant node as an executable (`spin.main`); exits with its status.

    Spun by rclpy's EventsExecutor: the plant needs no MessageInfo and no coroutine callback,
    and its loop then takes half the CPU (docs/benchmarks.md).

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    sys.exit(spin.main(PlantNode, args, events=True))

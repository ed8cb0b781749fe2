"""
Plant node: the simulated arm (`simulate.Plant`) behind ROS topics.

Publishes `joint_states` (effort = torque applied after saturation), takes
`effort_controller/commands` (std_msgs/Float64MultiArray in `joints` order). In `lockstep` mode it
publishes `/clock` and advances one step per command; in `realtime` mode a wall-clock timer steps
it at `rate_hz`, and a late tick takes the steps of the periods it missed. Reports on
`/diagnostics` (`diagnostics.plant`) from the timer it has in either mode. The arm is its
parameters' (`robot`, `robot_description`) or, with `robot: topic`, the robot_description
topic's (`ros_params.Robot`: nothing is published before); with publish_robot_description it
publishes its URDF there. Joints at their position limits (`joint_limits`) are logged.
"""

import collections
import sys
import time

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from rclpy.qos import DurabilityPolicy
from std_msgs.msg import Float64MultiArray, String
from std_srvs.srv import Trigger

from . import convert, logs, reporter, ros_params, run
from .. import arms, diagnostics, param_table, plants

LATE = 10   # realtime: a tick more periods late than this is logged (the soak's gap bound)


class PlantNode(Node):

    def __init__(self, **kwargs):
        super().__init__('plant', **kwargs)
        self.plant = None
        self.robot = ros_params.Robot(self, self.start)

    def start(self, description):
        """Declare the parameters on the arm and start simulating it (`ros_params.Robot`)."""
        self.p = ros_params.declare(self, param_table.PLANT, self.configure,
                                    check=plants.check_keeps_up, description=description)
        self.dt_ns = int(round(1e9 / self.p.rate_hz))
        self.configure(self.p)
        self.state_pub = convert.publisher(self, JointState, 'joint_states')
        self.state_msg = None           # the joint_states message, filled in again at each step
        self.command_sub = self.create_subscription(
            Float64MultiArray, 'effort_controller/commands', self.on_command, QoSProfile(depth=10))
        self.create_service(Trigger, '~/reset', self.on_reset)
        self.zero = np.zeros(len(self.p.joints))     # the torque of no command
        self.k, self.misses, self.command, self.command_ns = 0, 0, self.zero, None
        self.refused, self.log = 0, logs.Throttled(self.get_logger())
        self.diverged = False
        self.counts = collections.Counter()     # for /diagnostics, beside misses and refused
        self.reporter = reporter.Reporter(self, 'simulated arm', ', '.join(self.p.joints),
                                          self.p.diagnostics.period, time.monotonic_ns())
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)   # timers in wall time, whatever
        # the ROS time; timeouts are measured with time.monotonic_ns, the same clock
        self.lockstep = self.p.mode == 'lockstep'
        if self.lockstep:
            self.clock_pub = convert.publisher(self, ClockMsg, '/clock')
            self.clock_msg = ClockMsg()
            self.started, self.waiting_since = False, None
            period = min(0.05, 0.5 * self.p.lockstep_timeout)    # start and timeouts
            self.create_timer(period, self.watch_lockstep, clock=self.steady)
        else:
            self.origin_ns = None       # monotonic time at which step 0 began, set at first tick
            self.create_timer(self.dt_ns * 1e-9, self.tick, clock=self.steady)
        if self.p.publish_robot_description:
            self.description_pub = self.create_publisher(String, 'robot_description', QoSProfile(
                depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.description_pub.publish(String(data=plants.robot_urdf(self.p)))
        self.get_logger().info(
            f'{self.p.mode} at {self.p.rate_hz:g} Hz, {arms.arm_of(self.p).name}, '
            f'joints {self.p.joints}, q0 {self.p.initial_position}, '
            f'{plants.describe_plant(self.p)}')

    def configure(self, p):
        """(Re)build the arm from the parameters, keeping its state."""
        old, self.p = self.plant, p
        self.plant = plants.build_plant(p)
        if old is not None:
            self.plant.take_state(old)

    def now_ns(self):
        return self.k * self.dt_ns if self.lockstep else self.get_clock().now().nanoseconds

    def publish_state(self):
        t_ns = self.now_ns()
        if self.lockstep:
            if self.clock_pub.get_subscription_count():
                convert.set_time(self.clock_msg.clock, t_ns)
                self.clock_pub.publish(self.clock_msg)
            self.waiting_since = time.monotonic_ns()
        self.state_msg = convert.joint_state(self.p.joints, t_ns, *self.plant.measure(),
                                             self.plant.tau, self.state_msg)
        self.state_pub.publish(self.state_msg)
        self.counts['published'] += 1

    def on_command(self, msg):
        """Take a command as ros2_control's forward controller does: refuse wrong sizes and
        non-finite values (the last valid command stays), all-NaN is "no command yet"."""
        self.counts['commands'] += 1
        try:
            tau = convert.command_values(msg, self.p.joints)
            answered = convert.answered_ns(msg) if self.lockstep else None
        except ValueError as err:
            self.refused += 1
            self.log('error', 'refused command', f'command refused: {err}')
            return
        if answered is not None and answered != self.now_ns():
            self.counts['late commands'] += 1
            self.log('warning', 'late command', f'late command for t = {answered * 1e-9:.3f} s '
                     f'dropped')
            return
        self.command = self.zero if tau is None else tau    # all-NaN: no command yet
        self.command_ns = time.monotonic_ns()
        if self.lockstep and self.started:
            self.advance((self.command, 1))

    def advance(self, *spans):
        """
        The steps of each (torque, count) span in turn, then the state; a state that is not
        finite is not taken: the plant holds and says so.
        """
        if self.diverged:
            return
        q, dq = self.plant.q, self.plant.dq
        for tau, count in spans:
            for _ in range(count):
                self.plant.step(tau, self.dt_ns * 1e-9)
        if not (convert.finite(self.plant.q) and convert.finite(self.plant.dq)):
            self.plant.q, self.plant.dq, self.diverged = q, dq, True
            self.get_logger().error(f'integration diverged at step {self.k} (torque '
                                    f'{[tau.tolist() for tau, _ in spans]}): holding the last '
                                    f'finite state; call ~/reset to go on')
            return
        self.k += sum(count for _, count in spans)
        if self.plant.limits is not None and self.plant.at_limit.any():
            self.log('warning', 'joint limit', f'at their position limits: '
                     f'{[j for j, at in zip(self.p.joints, self.plant.at_limit) if at]}')
        self.publish_state()

    def watch_lockstep(self):
        """Start once a controller listens; step with zero torque when no command comes."""
        self.report()
        if self.diverged:
            return
        if not self.started:
            if (self.state_pub.get_subscription_count() >= self.p.lockstep_listeners and
                    self.command_sub.get_publisher_count()):
                self.started = True
                self.publish_state()
            return
        waited = (time.monotonic_ns() - self.waiting_since) * 1e-9
        if waited > self.p.lockstep_timeout:
            self.misses += 1
            self.get_logger().warning(f'no command within {self.p.lockstep_timeout} s at '
                                      f'step {self.k}: zero torque ({self.misses} missed)',
                                      throttle_duration_sec=1.0)
            self.advance((self.zero, 1))

    def tick(self):
        """
        Realtime: as many steps as periods have passed, under the latest command while it is
        younger than command_timeout, under zero torque after. A tick that comes late (the
        machine did not run the process) takes the steps of the periods it missed, as a real arm
        moves on under a held command, so the state published is that of its stamp's time.

        Until the first command the arm is held where it is (brakes on) and its state
        published: a plant restarted under a running controller gets that controller's
        commands only some time after its first state (DDS took 1.3-1.8 s to deliver them to a
        plant started again after a SIGKILL), and it would fall under zero torque meanwhile.
        """
        self.report()
        if self.command_ns is None:
            self.publish_state()
            return
        now = time.monotonic_ns()
        if self.origin_ns is None:
            self.origin_ns = now - self.dt_ns * (self.k + 1)     # this tick takes one step
        steps = max(1, (now - self.origin_ns + self.dt_ns // 2) // self.dt_ns - self.k)
        if steps > 1:
            self.counts['late ticks'] += 1
            self.counts['missed periods'] += steps - 1
        if steps > LATE:
            self.get_logger().warning(f'tick {steps - 1} periods late: took their steps',
                                      throttle_duration_sec=1.0)
        # step j of 1..steps stands for the tick at now - (steps - j) dt, and holds the command
        # if it had not expired by then
        expires = self.command_ns + int(self.p.command_timeout * 1e9)
        held = min(steps, max(0, (expires - now) // self.dt_ns + steps))
        if held < steps:
            self.counts['zero torque steps'] += steps - held
            self.get_logger().warning(f'last command {(now - self.command_ns) * 1e-9:.3f} s '
                                      f'old: zero torque', throttle_duration_sec=1.0)
        self.advance((self.command, held), (self.zero, steps - held))

    def report(self):
        """/diagnostics, when due: the plant's counts over the window (`diagnostics.plant`)."""
        now = time.monotonic_ns()
        if not self.reporter.due(now):
            return
        counts = {**self.counts, 'steps': self.k, 'misses': self.misses, 'refused': self.refused}
        seconds, grown = self.reporter.take(now, counts)
        started = self.started if self.lockstep else self.command_ns is not None
        self.reporter.publish(diagnostics.plant(self.p, seconds, grown, counts, started,
                                                self.diverged))

    def on_reset(self, request, response):
        self.plant.reset()
        self.diverged = False
        if not self.lockstep:
            self.origin_ns = None   # the next tick takes one step, not those of the time held
        response.success, response.message = True, f'state reset to {self.p.initial_position}'
        return response


def main(args=None):
    sys.exit(run.main(PlantNode, args))

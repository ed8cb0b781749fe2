"""
Reference node: publishes the `kind` reference (step, sine, waypoints or a trajectory file) as
a JointTrajectory.

Published again to each subscriber that joins, so that a controller started later gets it
too: controllers subscribe volatile (to take any publisher, as joint_trajectory_controller
does), and a volatile subscription gets no history. The publisher is transient local as well,
for subscribers that ask for the latched sample. Republished when a parameter changes. A zero
header stamp: the controller starts it at the next state it receives. The joints are those of
the arm its parameters name, or with `robot: topic` of the robot_description topic's.
"""

import sys

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from trajectory_msgs.msg import JointTrajectory

from . import convert, ros_params, run
from .. import param_table, references


class ReferenceNode(Node):

    def __init__(self, **kwargs):
        super().__init__('reference', **kwargs)
        qos = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pub = self.create_publisher(JointTrajectory, 'joint_trajectory', qos)
        self.msg, self.subscribers, self.joined = None, 0, False
        self.robot = ros_params.Robot(self, self.start)

    def start(self, description):
        """Declare the parameters on the arm (`ros_params.Robot`) and publish."""
        self.publish(ros_params.declare(self, param_table.REFERENCE, self.publish,
                                        description=description))
        # polled: the EventsExecutor (the demo's) does not deliver the publisher's matched event
        self.create_timer(0.05, self.watch_subscribers,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self, p):
        times, positions, velocities, accelerations, effort = references.trajectory_points(p)
        self.msg = convert.trajectory(p.joints, times, positions, velocities, accelerations,
                                      effort=effort)
        self.pub.publish(self.msg)
        self.get_logger().info(f'published {p.kind} reference: {len(times)} point(s), the '
                               f'last at time_from_start {times[-1]:g} s')

    def watch_subscribers(self):
        """
        A subscriber joined: send it the trajectory (the others take it as a repeat), and again
        at the next poll, since the graph may count a subscriber a moment before DDS delivers
        to it.
        """
        count = self.pub.get_subscription_count()
        if count > self.subscribers or self.joined:
            self.pub.publish(self.msg)
        self.joined, self.subscribers = count > self.subscribers, count


def main(args=None):
    sys.exit(run.main(ReferenceNode, args))

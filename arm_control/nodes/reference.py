"""
Reference node: publishes the `kind` reference (step, sine or waypoints) as a JointTrajectory.

Transient-local QoS, so a controller started later still gets it; republished when a parameter
changes. A zero header stamp: the controller starts it at the next state it receives.
"""

import sys

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from trajectory_msgs.msg import JointTrajectory

from . import convert, ros_params, run
from .. import config


class ReferenceNode(Node):

    def __init__(self, **kwargs):
        super().__init__('reference', **kwargs)
        qos = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pub = self.create_publisher(JointTrajectory, 'joint_trajectory', qos)
        self.publish(ros_params.declare(self, config.REFERENCE, self.publish))

    def publish(self, p):
        times, positions, velocities, accelerations = config.trajectory_points(p)
        self.pub.publish(convert.trajectory(p['joints'], times, positions, velocities,
                                            accelerations))
        self.get_logger().info(f'published {p["kind"]} reference: {len(times)} point(s), the '
                               f'last at time_from_start {times[-1]:g} s')


def main(args=None):
    sys.exit(run.main(ReferenceNode, args))

"""
Reference node: the `kind` reference (step, sine, waypoints, a file) as a JointTrajectory.

Published again to each subscriber that joins, so that a controller started later gets it
too, until another node publishes on the topic (`resend`: then it steps back, so that it never
replaces another node's newer trajectory). The publisher is transient local as well, for
subscribers that ask for the latched sample. Republished when a parameter changes. A zero
header stamp: the controller starts it at the next state it receives. The joints are those of
the arm its parameters name, or with `robot: topic` of the robot_description topic's.
"""

import sys

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from trajectory_msgs.msg import JointTrajectory

from . import convert, ros_params, spin
from ..params import declarations
from ..runtime import resend


class ReferenceNode(Node):
    """
    Publish the reference on joint_trajectory (module docstring).

    Parameters
    ----------
    **kwargs : dict
        Passed to rclpy.node.Node (context, parameter_overrides, ...).

    """

    def __init__(self, **kwargs):
        super().__init__('reference', **kwargs)
        self.qos = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pub = self.create_publisher(JointTrajectory, 'joint_trajectory', self.qos)
        self.msg, self.resend = None, resend.Resend()
        self.robot = ros_params.Robot(self, self.start)

    def start(self, description):
        """
        Declare the parameters on the arm (`ros_params.Robot`) and publish.

        Parameters
        ----------
        description : str or None
            The URDF text of the robot_description topic; None for the parameters' arm.

        """
        self.publish(ros_params.declare(self, declarations.REFERENCE, self.publish,
                                        description=description))
        # polled: the EventsExecutor (the demo's) does not deliver the publisher's matched event
        self.create_timer(0.05, self.watch_subscribers,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self, built):
        """
        Publish the reference the parameters give, its points as validation built them.

        Parameters
        ----------
        built : builders.Built
            Every parameter's value and the reference's points (`ros_params.declare`).

        """
        p = built.p
        times, positions, velocities, accelerations, effort = built.points
        self.msg = convert.trajectory(p.joints, times, positions, velocities, accelerations,
                                      effort=effort)
        self.pub.publish(self.msg)
        self.resend.published()
        self.get_logger().info(f'published {p.kind} reference: {len(times)} point(s), the '
                               f'last at time_from_start {times[-1]:g} s')

    def watch_subscribers(self):
        """Send the trajectory again to subscribers that join, or step back (`resend.Resend`)."""
        again, step_back = self.resend.poll(self.pub.get_subscription_count(),
                                            self.count_publishers(self.pub.topic_name))
        if step_back:               # a new publisher has no history: the latched copy goes
            self.destroy_publisher(self.pub)
            self.pub = self.create_publisher(JointTrajectory, 'joint_trajectory', self.qos)
            self.get_logger().info(f'another node publishes on {self.pub.topic_name}: not '
                                   f'sending the reference again to nodes that join, until '
                                   f'a parameter changes')
        elif again:
            self.pub.publish(self.msg)


def main(args=None):
    """
    Run the reference node as an executable (`spin.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    sys.exit(spin.main(ReferenceNode, args))

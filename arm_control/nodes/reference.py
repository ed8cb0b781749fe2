"""
Reference node: the `kind` reference (step, sine, waypoints, a file) as a JointTrajectory.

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
    """
    Publish the reference on joint_trajectory (module docstring).

    Parameters
    ----------
    **kwargs : dict
        Passed to rclpy.node.Node (context, parameter_overrides, ...).

    """

    def __init__(self, **kwargs):
        super().__init__('reference', **kwargs)
        qos = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pub = self.create_publisher(JointTrajectory, 'joint_trajectory', qos)
        self.msg, self.subscribers, self.joined = None, 0, False
        self.robot = ros_params.Robot(self, self.start)

    def start(self, description):
        """
        Declare the parameters on the arm (`ros_params.Robot`) and publish.

        Parameters
        ----------
        description : str or None
            The URDF text of the robot_description topic; None for the parameters' arm.

        """
        self.publish(ros_params.declare(self, param_table.REFERENCE, self.publish,
                                        description=description))
        # polled: the EventsExecutor (the demo's) does not deliver the publisher's matched event
        self.create_timer(0.05, self.watch_subscribers,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self, p):
        """
        Build the reference the parameters give and publish it.

        Parameters
        ----------
        p : param_schema.Params
            Every parameter's value.

        """
        times, positions, velocities, accelerations, effort = references.trajectory_points(p)
        self.msg = convert.trajectory(p.joints, times, positions, velocities, accelerations,
                                      effort=effort)
        self.pub.publish(self.msg)
        self.get_logger().info(f'published {p.kind} reference: {len(times)} point(s), the '
                               f'last at time_from_start {times[-1]:g} s')

    def watch_subscribers(self):
        """
        Send the trajectory again when a subscriber joined, and once more at the next poll.

        The others take it as a repeat; the second time because the graph may count a
        subscriber a moment before DDS delivers to it.
        """
        count = self.pub.get_subscription_count()
        if count > self.subscribers or self.joined:
            self.pub.publish(self.msg)
        self.joined, self.subscribers = count > self.subscribers, count


def main(args=None):
    """
    Run the reference node as an executable (`run.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    sys.exit(run.main(ReferenceNode, args))

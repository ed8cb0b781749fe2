"""
The reference node: its trajectory again for nodes that join, never over another node's.

When it sends it again: `test_resend`.
"""

import numpy as np
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.nodes.controller import ControllerNode
from arm_control.nodes.reference import ReferenceNode
from conftest import overrides


def latest(ctl):
    """Give the positions of the controller's newest trajectory (pending, or followed)."""
    return (ctl.tracker.pending or ctl.tracker.current)[1][1].tolist()


def test_a_trajectory_sent_by_hand_stays_when_a_subscriber_joins(ros):
    """
    What `ros2 topic pub --once` sends stays in force when `ros2 topic echo` starts after it.

    The reference node steps back once it sees another publisher: a volatile and a
    transient-local subscriber that join get nothing from it (its latched copy is gone), and
    the controller keeps the trajectory sent by hand. A change of its parameters publishes its
    reference again, and it sends that one to the nodes that join.
    """
    ref = ros.add(ReferenceNode(context=ros.context, parameter_overrides=overrides(
        {'step.target': [0.4, 0.2]})))
    ctl = ros.add(ControllerNode('pd', context=ros.context))
    ros.spin_until(lambda: ctl.tracker.pending is not None)
    cli = ros.node('cli')
    pub = cli.create_publisher(JointTrajectory, 'joint_trajectory', 10)        # volatile
    ros.spin_until(lambda: pub.get_subscription_count() >= 1)
    pub.publish(JointTrajectory(joint_names=['joint1', 'joint2'], points=[
        JointTrajectoryPoint(positions=[0.45, 0.45])]))
    ros.spin_until(lambda: latest(ctl) == [[0.45, 0.45]] and ref.resend.stepped_back)
    ros.nodes.remove(cli)
    ros.executor.remove_node(cli)
    cli.destroy_node()                                  # --once: gone after its message
    echo = ros.node('echo')
    heard = {'volatile': [], 'transient local': []}
    for durability, got in zip((DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL),
                               heard.values()):
        echo.create_subscription(JointTrajectory, 'joint_trajectory', got.append,
                                 QoSProfile(depth=10, durability=durability))
    ros.spin_until(lambda: ref.pub.get_subscription_count() >= 3)
    ros.spin_for(0.5)                                   # the polls that would send it again
    assert latest(ctl) == [[0.45, 0.45]]
    assert heard == {'volatile': [], 'transient local': []}

    ref.set_parameters([Parameter('step.target', value=[0.1, -0.1])])
    ros.spin_until(lambda: latest(ctl) == [[0.1, -0.1]] and heard['volatile'])
    joiner = []
    ros.node('late').create_subscription(JointTrajectory, 'joint_trajectory', joiner.append,
                                         QoSProfile(depth=10))
    ros.spin_until(lambda: joiner)
    assert np.array_equal(joiner[0].points[0].positions, [0.1, -0.1])

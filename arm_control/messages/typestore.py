"""The ROS 2 Jazzy message types of the `rosbags` library: bags and messages without rclpy."""

from rosbags.typesys import Stores, get_typestore

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
TRAJECTORY = 'trajectory_msgs/msg/JointTrajectory'

"""
ROS messages without rclpy: time stamps, a JointTrajectory's bytes, joint orders.

Layer 2: imports `model` and `reference`. `stamps` is builtin_interfaces' time as integer
nanoseconds, `cdr` a JointTrajectory read from its serialized form, `joint_messages` a
JointState's and a JointTrajectory's values in a controller's joint order, `typestore` the
message types of the rosbags library, `trajectory_file` a JointTrajectory from (and to) a YAML
file.
"""

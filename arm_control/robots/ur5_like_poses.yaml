# The 6-DOF demo's trajectory (arm-control demo; its table is in docs/results.md): from
# the arm's home pose (0, -1.2, 1.2, -1.5, -1.5, 0) through three poses and back, 2 s a move,
# each point at rest (velocities and accelerations 0: quintic moves). A JointTrajectory as
# `ros2 topic pub` takes it:
#   ros2 topic pub --once /joint_trajectory trajectory_msgs/msg/JointTrajectory "$(cat FILE)"
joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint,
              wrist_2_joint, wrist_3_joint]
points:
- positions: [0.8, -1.6, 1.6, -1.0, -1.2, 0.8]
  velocities: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  accelerations: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  time_from_start: {sec: 2, nanosec: 0}
- positions: [-0.6, -0.9, 0.6, -2.0, -1.8, -0.6]
  velocities: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  accelerations: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  time_from_start: {sec: 4, nanosec: 0}
- positions: [0.3, -1.4, 2.0, -1.2, -1.0, 1.2]
  velocities: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  accelerations: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  time_from_start: {sec: 6, nanosec: 0}
- positions: [0.0, -1.2, 1.2, -1.5, -1.5, 0.0]
  velocities: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  accelerations: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  time_from_start: {sec: 8, nanosec: 0}

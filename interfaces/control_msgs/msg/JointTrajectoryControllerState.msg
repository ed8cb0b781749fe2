# What a joint trajectory controller is doing, at its last update.

# Stamped with the time of that update.
std_msgs/Header header

string[] joint_names
# Where the trajectory wants the joints now (the setpoint).
trajectory_msgs/JointTrajectoryPoint reference
# Where they are: the last measurement.
trajectory_msgs/JointTrajectoryPoint feedback
# reference - feedback.
trajectory_msgs/JointTrajectoryPoint error
# What the controller commands (for an effort controller, the efforts).
trajectory_msgs/JointTrajectoryPoint output

# The same four for the joints of several degrees of freedom.
string[] multi_dof_joint_names
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_reference
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_feedback
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_error
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_output

# How fast the trajectory is being played: 1.0 is as written.
float64 speed_scaling_factor

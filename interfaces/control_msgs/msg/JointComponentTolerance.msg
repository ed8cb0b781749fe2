# JointTolerance for a joint of several degrees of freedom (planar or floating). The distance
# between two of its MultiDOFJointTrajectoryPoint values is no single number, so `component`
# says which one is meant; a joint may have one tolerance per component.
#
# X_AXIS, Y_AXIS, Z_AXIS: along that axis only (Z_AXIS for a floating joint, not a planar one);
# TRANSLATION: the Euclidean distance. These are in m, m/s, m/s^2.
# ROTATION: the angle between the two orientations, in rad, rad/s, rad/s^2.
# The values 0 and -1 mean what they mean in JointTolerance.

uint16 X_AXIS=1
uint16 Y_AXIS=2
uint16 Z_AXIS=3
uint16 TRANSLATION=4
uint16 ROTATION=5

string joint_name
uint16 component
float64 position
float64 velocity
float64 acceleration

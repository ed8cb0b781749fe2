<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>control_msgs</name>
  <version>0.1.0</version>
  <description>
    Four interfaces of control_msgs 5.x (ROS 2 Jazzy), field for field: FollowJointTrajectory,
    JointTolerance, JointComponentTolerance and JointTrajectoryControllerState. arm_control's
    make setup builds them into its venv, where no control_msgs wheel exists; a ROS install
    uses ros-jazzy-control-msgs instead.
  </description>
  <maintainer email="maintainers@arm-control.dev">arm_control maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>action_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>

"""
Plant, controller and reference with one params file.

    ros2 launch arm_control arm.launch.py controller:=ctc mode:=lockstep
    ros2 launch arm_control arm.launch.py robot:=ur5_like publish_robot_description:=true

`controller` picks the controller's `type` at start (it can still be changed with
`ros2 param set /controller type ...`); `mode` is the plant's. In lockstep every node runs on the
plant's /clock. `robot` (a shipped arm, a URDF file or topic) is every node's arm; the params
file is arm.yaml, the source's arm's, unless `robot` names another arm: then none (each
parameter at its default on that arm) unless `params_file` gives one. With
`publish_robot_description:=true` the plant publishes its URDF on robot_description.

Each Node has a namespace ('' is the launch's own, '/' by default): only then does launch_ros
write the arguments under the node's full name instead of `/**`. arm.yaml holds every value
under `/**`, but a `params_file` may have sections naming the nodes, which win over `/**`: under
the node's name the arguments come after them and win.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node


def nodes(context):
    """The three nodes, their params file chosen by the arm (see the module docstring)."""
    robot = LaunchConfiguration('robot').perform(context)
    params = LaunchConfiguration('params_file').perform(context) or (
        os.path.join(get_package_share_directory('arm_control'), 'config', 'arm.yaml')
        if robot in ('', 'source_2dof') else None)
    files, arm = [params] if params else [], {'robot': robot} if robot else {}
    sim_time = PythonExpression(["'", LaunchConfiguration('mode'), "' == 'lockstep'"])
    common = files + [{'use_sim_time': sim_time, **arm}]
    publish = PythonExpression(["'", LaunchConfiguration('publish_robot_description'),
                                "'.lower() == 'true'"])
    return [
        Node(package='arm_control', executable='reference', name='reference', namespace='',
             parameters=common),
        Node(package='arm_control', executable='controller', name='controller', namespace='',
             parameters=common + [{'type': LaunchConfiguration('controller')}]),
        Node(package='arm_control', executable='plant', name='plant', namespace='',
             parameters=files + [{'mode': LaunchConfiguration('mode'), **arm,
                                  'publish_robot_description': publish}]),
    ]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('controller', default_value='pd',
                              choices=['pd', 'pid', 'pdg', 'ctc']),
        DeclareLaunchArgument('mode', default_value='lockstep', choices=['lockstep', 'realtime']),
        DeclareLaunchArgument('robot', default_value='',
                              description="the arm: a shipped arm, a URDF file or topic; '': "
                                          "the params file's (arm.yaml: the source's)"),
        DeclareLaunchArgument('params_file', default_value='',
                              description="'': arm.yaml for the source's arm, none for another"),
        DeclareLaunchArgument('publish_robot_description', default_value='false',
                              choices=['true', 'false']),
        OpaqueFunction(function=nodes),
    ])

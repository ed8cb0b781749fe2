"""
Plant, controller and reference with one params file.

    ros2 launch arm_control arm.launch.py controller:=ctc mode:=lockstep

`controller` picks the controller's `type` at start (it can still be changed with
`ros2 param set /controller type ...`); `mode` is the plant's. In lockstep every node runs on the
plant's /clock.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node


def generate_launch_description():
    params = LaunchConfiguration('params_file')
    sim_time = PythonExpression(["'", LaunchConfiguration('mode'), "' == 'lockstep'"])
    common = [params, {'use_sim_time': sim_time}]
    return LaunchDescription([
        DeclareLaunchArgument('controller', default_value='pd',
                              choices=['pd', 'pid', 'pdg', 'ctc']),
        DeclareLaunchArgument('mode', default_value='lockstep', choices=['lockstep', 'realtime']),
        DeclareLaunchArgument('params_file', default_value=os.path.join(
            get_package_share_directory('arm_control'), 'config', 'arm.yaml')),
        Node(package='arm_control', executable='reference', name='reference',
             parameters=common),
        Node(package='arm_control', executable='controller', name='controller',
             parameters=common + [{'type': LaunchConfiguration('controller')}]),
        Node(package='arm_control', executable='plant', name='plant',
             parameters=[params, {'mode': LaunchConfiguration('mode')}]),
    ])

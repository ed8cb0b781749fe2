from glob import glob

from setuptools import find_packages, setup

package_name = 'arm_control'
# Each executable goes to bin/ (the console script) and to lib/arm_control/, where `ros2 run`
# and `ros2 launch` look, as resource/ros2_run.sh: it starts the one of bin/ with the stop
# signals held until they are handled. So a colcon build and `pip install .` lay out the same.
executables = ['arm-control', 'plant', 'controller', 'pd_controller', 'pid_controller',
               'pdg_controller', 'ctc_controller', 'reference', 'recorder']

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={'arm_control.robots': ['*.urdf', '*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('lib/' + package_name, ['resource/lib/' + name for name in executables]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/robots', glob('arm_control/robots/*.urdf') +
         glob('arm_control/robots/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='arm_control maintainers',
    maintainer_email='maintainers@arm-control.dev',
    description='Simulation and control of a 2-DOF robot arm (PD, PID, PD+G, CTC) for ROS 2',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            f"{name} = arm_control.executables:{'cli' if name == 'arm-control' else name}"
            for name in executables],
    },
)

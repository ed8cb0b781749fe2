"""
The partial control_msgs of interfaces/: the real package's type hashes, over rclpy end to end.

make setup builds it into the venv (interfaces/build.sh), unless a complete control_msgs is
importable; colcon never sees it, so a workspace's real control_msgs is never shadowed.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from builtin_interfaces.msg import Duration
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import (JointComponentTolerance, JointTolerance,
                              JointTrajectoryControllerState)
from geometry_msgs.msg import Quaternion, Transform, Vector3
from rclpy.action import ActionClient, ActionServer
from rclpy.qos import QoSProfile
from trajectory_msgs.msg import (JointTrajectory, JointTrajectoryPoint, MultiDOFJointTrajectory,
                                 MultiDOFJointTrajectoryPoint)

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / 'interfaces' / 'build.sh'
# control_msgs 5.3 and later (Jazzy), as the real package's generated descriptions give them.
REAL_HASHES = {
    'action/FollowJointTrajectory':
        'RIHS01_738ebcb7a2d7cfa42f9f1001cc99ce3a4383d1cfe508015d9be8485e4b1c66f6',
    'msg/JointTrajectoryControllerState':
        'RIHS01_51d8dd89cc624cbe9daaeeb4d80d6de9b86168ffdc3be41fefc0953e3c26e480',
}


def type_hashes(interface):
    """Read the hashes of the installed type description of `interface` ('msg/Name')."""
    import control_msgs
    prefix = Path(control_msgs.__file__).parents[4]        # lib/python3.x/site-packages/...
    path = prefix / 'share' / 'control_msgs' / f'{interface}.json'
    return {h['type_name']: h['hash_string']
            for h in json.loads(path.read_text())['type_hashes']}


@pytest.mark.parametrize('interface', sorted(REAL_HASHES))
def test_type_hashes_are_the_real_packages(interface):
    """The generated description hashes to the real control_msgs': a peer built with it matches."""
    assert type_hashes(interface)[f'control_msgs/{interface}'] == REAL_HASHES[interface]


def goal():
    """Build a goal with every field set, one of several degrees of freedom too."""
    point = JointTrajectoryPoint(positions=[0.1, -0.2], velocities=[0.0, 0.5],
                                 time_from_start=Duration(sec=1, nanosec=250_000_000))
    pose = Transform(translation=Vector3(x=1.0), rotation=Quaternion(z=1.0, w=0.0))
    return FollowJointTrajectory.Goal(
        trajectory=JointTrajectory(joint_names=['joint1', 'joint2'], points=[point]),
        multi_dof_trajectory=MultiDOFJointTrajectory(joint_names=['base'], points=[
            MultiDOFJointTrajectoryPoint(transforms=[pose], time_from_start=Duration(sec=2))]),
        path_tolerance=[JointTolerance(name='joint1', position=0.05, velocity=-1.0)],
        component_path_tolerance=[JointComponentTolerance(
            joint_name='base', component=JointComponentTolerance.ROTATION, position=0.1)],
        goal_tolerance=[JointTolerance(name='joint2', position=0.01, acceleration=2.0)],
        component_goal_tolerance=[JointComponentTolerance(
            joint_name='base', component=JointComponentTolerance.TRANSLATION, velocity=0.2)],
        goal_time_tolerance=Duration(sec=0, nanosec=500_000_000))


def test_follow_joint_trajectory_round_trip(ros):
    """
    An rclpy ActionClient and ActionServer on FollowJointTrajectory: goal, feedback and result.

    Every field of the goal reaches the server as sent, the feedback and the result (a
    path-tolerance abort) reach the client; the action's topics carry the generated hashes.
    """
    received = []

    def execute(handle):
        received.append(handle.request)
        handle.publish_feedback(FollowJointTrajectory.Feedback(
            joint_names=['joint1', 'joint2'], desired=handle.request.trajectory.points[0],
            actual=JointTrajectoryPoint(positions=[0.0, -0.1]),
            error=JointTrajectoryPoint(positions=[0.1, -0.1])))
        handle.abort()
        return FollowJointTrajectory.Result(
            error_code=FollowJointTrajectory.Result.PATH_TOLERANCE_VIOLATED,
            error_string='joint1 left its path tolerance by 0.05 rad')

    server_node, client_node = ros.node('jtc'), ros.node('mover')
    ActionServer(server_node, FollowJointTrajectory, 'follow_joint_trajectory', execute)
    client = ActionClient(client_node, FollowJointTrajectory, 'follow_joint_trajectory')
    ros.spin_until(client.server_is_ready)
    feedback = []
    sent = client.send_goal_async(goal(), feedback_callback=lambda m: feedback.append(m.feedback))
    ros.spin_until(sent.done)
    assert sent.result().accepted
    result = sent.result().get_result_async()
    ros.spin_until(result.done)
    assert received == [goal()]
    assert [list(f.error.positions) for f in feedback] == [[0.1, -0.1]]
    assert feedback[0].desired == goal().trajectory.points[0]
    assert result.result().result == FollowJointTrajectory.Result(
        error_code=-4, error_string='joint1 left its path tolerance by 0.05 rad')

    hashes = type_hashes('action/FollowJointTrajectory')
    [info] = client_node.get_publishers_info_by_topic(
        '/follow_joint_trajectory/_action/feedback')
    assert info.topic_type == 'control_msgs/action/FollowJointTrajectory_FeedbackMessage'
    assert str(info.topic_type_hash) == hashes[info.topic_type]


def controller_state():
    """Build a JointTrajectoryControllerState with every field set."""
    def point(x):
        return JointTrajectoryPoint(positions=[x, -x], velocities=[2 * x, 0.0], effort=[3 * x],
                                    time_from_start=Duration(nanosec=1000))
    dof = MultiDOFJointTrajectoryPoint(transforms=[Transform(translation=Vector3(y=0.5))])
    msg = JointTrajectoryControllerState(
        joint_names=['joint1', 'joint2'], reference=point(0.3), feedback=point(0.2),
        error=point(0.1), output=point(4.0), multi_dof_joint_names=['base'],
        multi_dof_reference=dof, multi_dof_feedback=dof, multi_dof_error=dof,
        multi_dof_output=dof, speed_scaling_factor=0.75)
    msg.header.stamp.sec, msg.header.frame_id = 12, 'base_link'
    return msg


def test_controller_state_published_and_received(ros):
    """A JointTrajectoryControllerState arrives field for field, its topic of the real hash."""
    pub = ros.node('jtc').create_publisher(JointTrajectoryControllerState, 'controller_state',
                                           10)
    got, echo = [], ros.node('echo')
    echo.create_subscription(JointTrajectoryControllerState, 'controller_state', got.append,
                             QoSProfile(depth=10))
    ros.spin_until(lambda: pub.get_subscription_count() >= 1)
    pub.publish(controller_state())
    ros.spin_until(lambda: got)
    assert got == [controller_state()]
    [info] = echo.get_publishers_info_by_topic('/controller_state')
    assert str(info.topic_type_hash) == REAL_HASHES['msg/JointTrajectoryControllerState']


def colcon_list(base):
    """List the packages colcon finds under `base`, as `colcon build` in a workspace would."""
    done = subprocess.run([str(Path(sys.executable).with_name('colcon')), 'list', '--names-only',
                           '--base-paths', str(base)], capture_output=True, text=True,
                          check=True, timeout=120)
    return done.stdout.split()


def test_colcon_never_finds_the_partial_copy():
    """Cloned into a workspace's src/, the repository is arm_control alone, whatever the path."""
    assert colcon_list(ROOT) == ['arm_control']
    assert colcon_list(ROOT / 'interfaces') == []


def fake_venv(tmp_path, site=None):
    """Make a venv stand-in whose python is this one, with `site` on its PYTHONPATH."""
    (tmp_path / 'venv' / 'bin').mkdir(parents=True)
    python = tmp_path / 'venv' / 'bin' / 'python'
    path = f'PYTHONPATH={site} ' if site else ''
    python.write_text(f'#!/bin/sh\n{path}exec {sys.executable} "$@"\n')
    python.chmod(0o755)
    return tmp_path / 'venv'


def test_no_build_where_a_complete_control_msgs_is_importable(tmp_path):
    """
    Build nothing where a complete control_msgs is importable, and say so.

    A partial copy built before is removed.
    """
    site = tmp_path / 'ros'
    (site / 'control_msgs' / 'action').mkdir(parents=True)
    (site / 'control_msgs' / '__init__.py').write_text('')
    (site / 'control_msgs' / 'action' / '__init__.py').write_text('GripperCommand = None\n')
    venv = fake_venv(tmp_path, site)
    old = venv / 'lib' / 'libcontrol_msgs__rosidl_generator_c.so'
    old.parent.mkdir()
    old.write_text('')
    (venv / '.control_msgs').write_text(f'{old}\n')     # a partial copy built before
    done = subprocess.run(['bash', str(BUILD), str(venv)], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert ('control_msgs: a complete control_msgs is importable '
            f'({site}/control_msgs/action/__init__.py): using it') in done.stdout
    assert sorted(p.name for p in venv.rglob('*')) == ['bin', 'lib', 'python']


def path_without(tmp_path, missing):
    """Make a PATH of the tools build.sh uses, less those in `missing`."""
    tools = tmp_path / 'tools'
    tools.mkdir()
    for name in ('bash', 'sh', 'env', 'sed', 'sort', 'printf', 'dirname', 'rm', 'mkdir', 'cat',
                 'cmake', 'cc', 'gcc', 'clang', 'c++', 'g++', 'clang++'):
        where = shutil.which(name)
        if where and name not in missing:
            (tools / name).symlink_to(where)
    return str(tools)


@pytest.mark.parametrize('missing, says', [
    (('cmake',), 'no cmake on the PATH'),
    (('cc', 'gcc', 'clang'), 'no C compiler (cc, gcc or clang) on the PATH'),
    (('c++', 'g++', 'clang++'), 'no C++ compiler (c++, g++ or clang++) on the PATH')])
def test_a_missing_tool_is_named_in_one_line(tmp_path, missing, says):
    """Without cmake, or a C or C++ compiler, setup stops with one line naming it."""
    venv = fake_venv(tmp_path)
    env = {**os.environ, 'PATH': path_without(tmp_path, missing)}
    for name in ('CC', 'CXX', 'PYTHONPATH'):     # PYTHONPATH: a sourced ROS's control_msgs
        env.pop(name, None)
    done = subprocess.run([shutil.which('bash'), str(BUILD), str(venv)], capture_output=True,
                          text=True, timeout=60, env=env)
    assert done.returncode == 1
    assert done.stderr.startswith(f'control_msgs: cannot build the interfaces: {says} (')
    assert done.stderr.count('\n') == 1 and not (venv / 'build').exists()


INTERFACE_FILES = sorted(str(p.relative_to(ROOT)) for p in (ROOT / 'interfaces').rglob('*')
                         if p.is_file() and p.name != 'COLCON_IGNORE')


@pytest.mark.parametrize('changed, rebuilt', [
    *((name, True) for name in INTERFACE_FILES + ['requirements.txt']),
    ('setup.py', False), ('package.xml', False), (None, False)])
def test_rebuilt_only_when_its_files_change(tmp_path, changed, rebuilt):
    """
    Build the interfaces again when one of their files, or the pins, changed since the last build.

    Not when only arm_control's own setup files did, nor when nothing did.
    """
    repo = tmp_path / 'repo'
    for name in INTERFACE_FILES + ['Makefile', 'requirements.txt', 'setup.py', 'setup.cfg',
                                   'package.xml']:
        (repo / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, repo / name)
        os.utime(repo / name, (1000, 1000))
    venv = repo / '.venv'
    venv.mkdir()
    for stamp in ('.installed', '.control_msgs'):
        (venv / stamp).touch()
        os.utime(venv / stamp, (2000, 2000))
    if changed:
        os.utime(repo / changed, (3000, 3000))
    out = subprocess.run(['make', '-n', '--no-print-directory', 'setup'], cwd=repo,
                         capture_output=True, text=True, check=True, timeout=60).stdout
    assert ('bash interfaces/build.sh .venv' in out) == rebuilt, out
    assert ('pip install' in out) == (changed in ('requirements.txt', 'setup.py',
                                                  'package.xml')), out

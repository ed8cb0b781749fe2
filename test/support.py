"""What several test files use: messages, a URDF arm, helpers that run the command or a node."""

import collections
import functools
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from arm_control.cli import command_line, commands
from arm_control.configure import builders, validation
from arm_control.identify import regressor
from arm_control.identify.fourier import Fourier
from arm_control.model.closed_form import ArmModel
from arm_control.model.urdf import UrdfModel
from arm_control.params import declarations
from arm_control.reference.signals import Trajectory
from arm_control.sim import arm_plant, step_check
from arm_control.studies import offline
from conftest import subprocess_env


def run_main(argv, capsys):
    """cli.main(argv) as the command runs it: exit code, stdout, stderr."""
    try:
        code = command_line.main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def record_builds(monkeypatch):
    """
    Record from here on each validation and what is built, as lists by kind.

    'validated': the node of each set of values validated (`validation.build`); 'model': each
    model built; 'plant': each plant made; 'law': (type, law) of each law built; 'step checked':
    each plant whose step was checked.
    """
    made = collections.defaultdict(list)

    def record(owner, name, entry):
        real = getattr(owner, name)

        def recorded(*args, **kwargs):
            out = real(*args, **kwargs)
            made[entry[0]].append(entry[1](args, out))
            return out
        monkeypatch.setattr(owner, name, recorded)
    node = {id(specs): name for name, specs in declarations.NODES.items()}
    record(validation, 'build', ('validated', lambda args, out: node[id(args[0])]))
    record(builders, 'build_model', ('model', lambda args, out: out))
    record(builders, 'build_law', ('law', lambda args, out: (args[0].type, out)))
    record(step_check, 'check_step', ('step checked', lambda args, out: args[0]))
    record(arm_plant.Plant, '__init__', ('plant', lambda args, out: args[0]))
    return made


GRIPPER = '''<?xml version="1.0"?>
<robot name="arm_with_gripper">
  <link name="base_link"/>
  <link name="arm"><inertial><origin xyz="0.15 0 0"/><mass value="1.0"/>
    <inertia ixx="1e-3" ixy="0" ixz="0" iyy="8e-3" iyz="0" izz="8e-3"/></inertial></link>
  <link name="left_finger"><inertial><origin xyz="0.02 0 0"/><mass value="0.05"/>
    <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <link name="right_finger"><inertial><origin xyz="0.02 0 0"/><mass value="0.05"/>
    <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base_link"/><child link="arm"/>
    <axis xyz="0 -1 0"/><limit lower="-2" upper="2" effort="20" velocity="2"/>
    <dynamics damping="0.1"/></joint>
  <joint name="left" type="prismatic"><parent link="arm"/><child link="left_finger"/>
    <origin xyz="0.3 0.03 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.03" effort="5" velocity="0.1"/>
    <dynamics damping="0.3" friction="0.1"/></joint>
  <joint name="right" type="prismatic"><parent link="arm"/><child link="right_finger"/>
    <origin xyz="0.3 -0.03 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.03" effort="5" velocity="0.1"/>
    <dynamics damping="0.2" friction="0.05"/>MIMIC</joint>
</robot>
'''
# a link fixed to the gripper's arm (its inertial merged into the arm's body): GRIPPER with it is
# GRIPPER.replace('</robot>', PALM)
PALM = '''  <link name="palm"><inertial><origin xyz="0.01 0 0"/><mass value="0.2"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="wrist" type="fixed"><parent link="arm"/><child link="palm"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>'''


def random_model(seed, **override):
    """Make a valid ArmModel with random parameters (explicit lc, friction)."""
    rng = np.random.default_rng(seed)
    L = rng.uniform(0.05, 0.5, 2)
    p = dict(L=tuple(L.tolist()), m=tuple(rng.uniform(0.05, 2.0, 2).tolist()),
             I=tuple(rng.uniform(1e-4, 5e-2, 2).tolist()),
             b=tuple(rng.uniform(0.0, 0.5, 2).tolist()),
             lc=tuple((L * rng.uniform(0.1, 0.9, 2)).tolist()),
             fc=tuple(rng.uniform(0.0, 0.2, 2).tolist()), g=9.81)
    p.update(override)
    return ArmModel(**p)


def state(name, position, velocity, stamp):
    msg = JointState(name=name, position=position, velocity=velocity)
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    return msg


def raw_state(name, position, velocity, stamp):
    """Give a `state` as the controller's raw subscription gets it: serialized."""
    return serialize_message(state(name, position, velocity, stamp))


def set_parameters(ros, client, **values):
    """Call the node's SetParameters service as `ros2 param set` does; return the results."""
    request = SetParameters.Request(
        parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in values.items()])
    future = client.call_async(request)
    ros.spin_until(future.done)
    return future.result().results


def outputs(procs, timeout, after):
    """
    Give each process's output once it has ended; one still running after `timeout` s is ended.

    By SIGABRT, so that its faulthandler (`conftest.subprocess_env`) prints where it hung, and
    its output then says so: '[ended: still running <timeout> s after <after>]', followed by
    the C stack of each of its threads where the machine has gdb (a hang in the middleware
    shows only as the Python line that called it).
    """
    logs = []
    for p in procs:
        try:
            logs.append(p.communicate(timeout=timeout)[0])
        except subprocess.TimeoutExpired:
            stacks = _native_stacks(p.pid)
            p.send_signal(signal.SIGABRT)
            try:
                out = p.communicate(timeout=10)[0]
            except subprocess.TimeoutExpired:
                p.kill()
                out = p.communicate()[0]
            logs.append(f'{out}\n[ended: still running {timeout} s after {after}]\n{stacks}')
    return logs


def _native_stacks(pid):
    """Give the C stack of every thread of process `pid`, by gdb: '' where there is none."""
    gdb = shutil.which('gdb')
    if gdb is None:
        return ''
    try:
        done = subprocess.run([gdb, '-p', str(pid), '-batch', '-ex', 'thread apply all bt'],
                              capture_output=True, text=True, timeout=60)
        return done.stdout + done.stderr        # gdb's reason where it cannot attach
    except (OSError, subprocess.TimeoutExpired) as err:
        return f'[gdb: {err}]'


def signal_once_held(proc, sig, due, timeout=10.0):
    """
    Send `sig` to `proc` at the monotonic time `due`, or later once the process holds it.

    A process started as `ros2 run` starts it blocks SIGINT and SIGTERM as its first act
    (resource/ros2_run.sh: env blocks them, then the executable catches them). In the
    millisecond before, between exec and env's sigprocmask, a signal ends it by its default
    action, as it ends any command: a VM that stalls for 50 ms puts a signal due 0.05 s after
    exec there. Sent anyway after `timeout` s, so a process that never holds it fails its test.
    """
    time.sleep(max(0.0, due - time.monotonic()))
    end = time.monotonic() + timeout
    while not _holds(proc.pid, sig) and proc.poll() is None and time.monotonic() < end:
        time.sleep(0.001)
    proc.send_signal(sig)


def _holds(pid, sig):
    """Tell whether process `pid` blocks or catches signal `sig` (the masks of its status)."""
    try:
        lines = Path(f'/proc/{pid}/status').read_text().splitlines()
    except OSError:
        return False
    masks = [int(line.split()[1], 16) for line in lines if line.startswith(('SigBlk:', 'SigCgt:'))]
    return any(mask >> (sig - 1) & 1 for mask in masks)


def recorder_process(ros, tmp_path, bag_name):
    """Start the installed recorder executable writing tmp_path/bag_name, in the test's domain."""
    overlay = tmp_path / 'rec.yaml'
    overlay.write_text(f'recorder:\n  ros__parameters:\n    output_dir: {tmp_path}\n'
                       f'    bag_name: {bag_name}\n')
    exe = Path(sys.executable).with_name('recorder')
    return subprocess.Popen([str(exe), '--ros-args', '--params-file', str(overlay)],
                            env=subprocess_env(ros.domain_id), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def mcap_messages(path):
    with open(next(Path(path).glob('*.mcap')), 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(schema.name, channel.topic, message.log_time, decoded)
                for schema, channel, message, decoded in reader.iter_decoded_messages()]


TYPES = {'/joint_states': 'sensor_msgs/msg/JointState',
         '/effort_controller/commands': 'std_msgs/msg/Float64MultiArray',
         '/joint_trajectory': 'trajectory_msgs/msg/JointTrajectory',
         '/controller/reference': 'trajectory_msgs/msg/JointTrajectory',
         '/controller/error': 'sensor_msgs/msg/JointState'}


RATE, PERIOD, HARMONICS = 1000.0, 3.0, 3   # of identification_runs


def _series(q0, seed, amplitude):
    """Two series of random coefficients (the second held out), rest to rest at q0."""
    rng = np.random.default_rng(seed)
    return [Fourier.from_free(q0, rng.uniform(-amplitude, amplitude,
                                              2 * (HARMONICS - 1) * len(q0)), HARMONICS,
                              PERIOD) for _ in range(2)]


@functools.lru_cache(maxsize=None)
def identification_runs(robot, amplitude):
    """
    Simulate the arm through two Fourier series: (model of its URDF, theta, the two runs).

    Each series (random coefficients, from rest to rest) is tracked by CTC with a model
    without Coulomb friction (a command that flips with the sign of q' would chatter); the
    plant has viscous and Coulomb friction on every joint. A run is (t, q, effort) as
    joint_states carry them, at 1 kHz.
    """
    plant_p, ctrl_p, _ = commands.read_all(None, robot)
    n = len(plant_p.joints)
    b, fc = [0.05 + 0.02 * i for i in range(n)], [0.02 / (i + 1) for i in range(n)]
    plant_p = plant_p.replace({'arm.b': b, 'arm.fc': fc, 'rate_hz': RATE})
    ctrl_p = ctrl_p.replace({'type': 'ctc', 'arm.b': b, 'arm.fc': [0.0] * n})
    model = UrdfModel(builders.robot_urdf(plant_p)).with_friction(b, fc)
    q0 = np.array(plant_p.initial_position)
    t = np.arange(0.0, 2 * PERIOD + 1e-9, 0.01)
    first, second = _series(q0, 7, amplitude)
    points = [f.sample(t[t <= PERIOD]) for f in (first, second)]
    q, dq, ddq = (np.vstack([points[0][i], points[1][i][1:]]) for i in range(3))
    run = offline.run(validation.build(declarations.PLANT, plant_p),
                      validation.build(declarations.CONTROLLER, ctrl_p),
                      validation.build(declarations.REFERENCE, commands.read_all(None, robot)[2]),
                      duration=2 * PERIOD, ref=Trajectory(t, q, dq, ddq))
    # joint_states' effort: the torque over the step before each state (the first: none yet)
    effort = np.vstack([np.zeros(n), run.tau[:-1]])
    half = int(round(PERIOD * RATE))
    runs = [(run.t[:half + 1], run.q[:half + 1], effort[:half + 1]),
            (run.t[half:], run.q[half:], effort[half:])]
    return model, regressor.standard_parameters(model), runs

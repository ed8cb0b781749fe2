"""`colcon build` installs what `ros2 run` needs; installed nodes close the loop as processes."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState

from arm_control.studies import analysis, offline, scenarios
from arm_control.params import declarations, schema
from arm_control.configure import validation
from conftest import CONFIG, start, subprocess_env

EXECUTABLES = ('plant', 'controller', 'pd_controller', 'pid_controller', 'pdg_controller',
               'ctc_controller', 'reference', 'recorder', 'arm-control')


def assert_ros2_finds_the_package(prefix, env):
    """
    Check what `ros2 run` and `ros2 launch` use in `prefix`, with the environment `env`.

    ament_index finds the package there, lib/arm_control holds each executable once (ros2 run
    refuses a name found twice), share/arm_control its arm.yaml and launch file.
    """
    probe = ('from ament_index_python.packages import get_package_prefix, '
             'get_package_share_directory as share\n'
             'print(get_package_prefix("arm_control")); print(share("arm_control"))')
    out = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True, check=True,
                         env=env).stdout
    found, share = out.split()
    assert Path(found) == prefix
    lib = prefix / 'lib' / 'arm_control'
    assert sorted(p.name for p in lib.rglob('*')) == sorted(EXECUTABLES)
    for name in EXECUTABLES:
        assert os.access(lib / name, os.X_OK), name
    installed = validation.load(Path(share) / 'config' / 'arm.yaml', 'plant')
    assert installed == validation.load(CONFIG, 'plant')
    assert (Path(share) / 'launch' / 'arm.launch.py').is_file()


def test_colcon_install_layout_is_what_ros2_run_uses(colcon_install):
    """ament_index finds the package; every executable is in lib/arm_control; config in share."""
    assert_ros2_finds_the_package(colcon_install,
                                  {**os.environ, 'AMENT_PREFIX_PATH': str(colcon_install)})


def test_pip_install_lays_out_what_ros2_run_uses(tmp_path):
    """
    `pip install .` gives the layout of a colcon build: ros2 run and ros2 launch work there.

    With AMENT_PREFIX_PATH at the prefix (a venv's, here a --prefix); the node started from
    lib/arm_control runs and stops on Ctrl-C with 0.
    """
    from conftest import copy_package, new_domain_id, release_domain_id
    copy_package(tmp_path / 'src')
    prefix = tmp_path / 'prefix'
    subprocess.run([sys.executable, '-m', 'pip', 'install', '--quiet', '--no-deps', '--no-index',
                    '--no-build-isolation', '--no-compile', '--disable-pip-version-check',
                    '--ignore-installed',      # else pip uninstalls this venv's arm_control
                    '--prefix', str(prefix), '.'], cwd=tmp_path / 'src', check=True,
                   capture_output=True, timeout=300)
    site = next(prefix.glob('lib/python3*/site-packages'))
    env = {**os.environ, 'AMENT_PREFIX_PATH': str(prefix), 'PYTHONPATH': str(site)}
    assert_ros2_finds_the_package(prefix, env)
    domain, node = new_domain_id(), None
    try:
        node = subprocess.Popen(
            [str(prefix / 'lib' / 'arm_control' / 'reference'), '--ros-args', '--params-file',
             str(prefix / 'share' / 'arm_control' / 'config' / 'arm.yaml')],
            env={**subprocess_env(domain), **env}, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True)
        started = first_lines(node, 'published')
        node.send_signal(signal.SIGINT)
        log = started + node.communicate(timeout=30)[0]
    finally:
        if node is not None and node.poll() is None:
            node.kill()
        release_domain_id(domain)
    assert 'published step reference' in started and node.returncode == 0, log


def test_the_shipped_arms_are_installed(colcon_install):
    """The installed package loads its arms from its own files, which share/ holds too."""
    site = next(colcon_install.glob('lib/python3*/site-packages'))
    probe = ('from arm_control import robots; print(robots.__file__); '
             'print(*(robots.load(name).n for name in robots.ARMS))')
    out = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True,
                         check=True, env={**os.environ, 'PYTHONPATH': str(site)},
                         cwd=colcon_install).stdout
    where, counts = out.splitlines()
    assert Path(where).is_relative_to(site) and counts == '2 3 6'
    for name in ('source_2dof', 'planar_3dof', 'ur5_like'):
        assert (colcon_install / 'share' / 'arm_control' / 'robots' / f'{name}.urdf').is_file()


def test_installed_node_refuses_a_bad_params_file_in_one_line(colcon_install, tmp_path):
    """A params file with an unknown key stops the node at start with one line, exit code 2."""
    bad = tmp_path / 'bad.yaml'
    bad.write_text('controller:\n  ros__parameters:\n    pd:\n      wm: [12.0, 12.0]\n')
    exe = colcon_install / 'lib' / 'arm_control' / 'controller'
    done = subprocess.run([str(exe), '--ros-args', '--params-file', str(bad)], timeout=60,
                          env=subprocess_env(0), capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr.strip().count('\n') == 0 and "'pd.wm'" in done.stderr
    assert 'Traceback' not in done.stderr + done.stdout


@pytest.mark.realtime
def test_realtime_loop_as_separate_processes(ros, colcon_install, tmp_path):
    """Plant and controller processes at 500 Hz track the sine within twice the offline error."""
    # A second params file overrides the first node by node.
    overlay = tmp_path / 'realtime.yaml'
    overlay.write_text('plant:\n  ros__parameters:\n    mode: realtime\n    rate_hz: 500.0\n'
                       'reference:\n  ros__parameters:\n    kind: sine\n')
    more = ('--params-file', str(overlay))
    errors, states = [], []
    probe = ros.node('probe')
    probe.create_subscription(JointState, '/controller/error', errors.append,
                              QoSProfile(depth=1000))
    probe.create_subscription(JointState, 'joint_states',
                              lambda msg: states.append((msg, time.monotonic())),
                              QoSProfile(depth=1000))
    procs = [start(colcon_install, name, ros.domain_id, *more)
             for name in ('reference', 'pdg_controller', 'plant')]
    try:
        ros.spin_until(lambda: errors, timeout=30)
        first = len(states)
        ros.spin_until(lambda: len(states) - first >= 2500, timeout=30)   # 5 s at 500 Hz
    finally:
        for p in procs:
            p.send_signal(signal.SIGINT)
        logs = [p.communicate(timeout=20)[0] for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], "\n".join(logs)
    assert not any('Traceback' in log for log in logs), logs
    stamps = np.array([e.header.stamp.sec + e.header.stamp.nanosec * 1e-9 for e in errors])
    e = np.array([m.position for m in errors])
    late = stamps >= stamps[0] + 2.0                  # past the start-up transient
    realtime = np.max(np.abs(e[late]))

    base = [schema.defaults(s)
            for s in (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE)]
    scenario = next(s for s in scenarios.SECTION_7 if s.name == 'pdg_sine')
    run = offline.run(*scenarios.parameters(scenario, *base), rate=500.0, duration=8.0)
    simulated = max(analysis.metrics(run, start=2.0)['max_abs_error'])
    assert realtime < 2 * simulated, (realtime, simulated)

    # realtime: the plant's time keeps up with the wall clock (a late tick takes the steps it
    # missed), whatever the ticks a loaded machine delays. Each end of the window is the state
    # of its first or last 500 that the probe received soonest after its stamp: the probe's
    # own backlog (its queue filled while it waited for the first error) delays the others
    def stamp_s(msg):
        return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9

    def soonest(part):
        return min(part, key=lambda s: s[1] - stamp_s(s[0]))

    window = states[first:]
    (m0, w0), (m1, w1) = soonest(window[:500]), soonest(window[-500:])
    simulated_s = stamp_s(m1) - stamp_s(m0)
    assert abs(simulated_s / (w1 - w0) - 1.0) < 0.05, (simulated_s, w1 - w0)


def test_launch_file_names_each_node_so_its_arguments_are_not_under_the_wildcard():
    """
    Name each node in the launch file, so that its arguments are not under the wildcard.

    launch_ros keys a Node's dict parameters by its full name only when the Node has both a name
    and a namespace (`Node._create_params_file_from_dict`); else under /**, where the node's own
    section of a `params_file` would win over them.
    """
    import ast
    tree = ast.parse((Path(CONFIG).parents[1] / 'launch' / 'arm.launch.py').read_text())
    nodes = [c for c in ast.walk(tree) if isinstance(c, ast.Call) and getattr(
        c.func, 'id', None) == 'Node']
    assert len(nodes) == 3
    for call in nodes:
        assert {'name', 'namespace'} <= {k.arg for k in call.keywords}, ast.dump(call)


def first_lines(proc, marker, timeout=60):
    """Read the process's output up to the first line holding `marker`."""
    import selectors
    lines, sel = [], selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    end = time.monotonic() + timeout
    while time.monotonic() < end and sel.select(timeout=end - time.monotonic()):
        line = proc.stdout.readline()
        lines.append(line)
        if not line or marker in line:
            break
    return ''.join(lines)


def run_installed(colcon_install, name, *ros_args, marker):
    """Start an installed executable with the installed arm.yaml: its output up to `marker`."""
    from conftest import new_domain_id, release_domain_id
    share = colcon_install / 'share' / 'arm_control' / 'config' / 'arm.yaml'
    domain = new_domain_id()
    proc = subprocess.Popen([str(colcon_install / 'lib' / 'arm_control' / name), '--ros-args',
                             '--params-file', str(share), *ros_args],
                            env=subprocess_env(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        return first_lines(proc, marker)
    finally:
        proc.kill()
        proc.communicate()
        release_domain_id(domain)


@pytest.mark.parametrize('name, arg, marker, want', [
    ('plant', 'mode:=realtime', ' at ', 'realtime at 1000 Hz'),
    ('controller', 'type:=ctc', 'on joints', 'ctc on joints')])
def test_p_after_the_shipped_params_file_takes_effect(colcon_install, name, arg, marker, want):
    """`ros2 run arm_control plant --ros-args --params-file $P -p mode:=realtime` runs realtime."""
    out = run_installed(colcon_install, name, '-p', arg, marker=marker)
    assert want in out and 'WARN' not in out, out


def test_a_p_that_a_later_node_section_outranks_is_named(colcon_install, tmp_path):
    """A later file's plant: section wins over -p, as rcl has it: the plant warns, naming both."""
    mine = tmp_path / 'mine.yaml'
    mine.write_text('plant:\n  ros__parameters:\n    rate_hz: 500.0\n')
    out = run_installed(colcon_install, 'plant', '-p', 'rate_hz:=200.0', '-p', 'type:=ctc',
                        '--params-file', str(mine), marker=' at ')
    assert 'lockstep at 500 Hz' in out, out
    assert (f'-p rate_hz:=200.0 has no effect: {mine}, section plant gives rate_hz = 500.0, '
            "and rcl gives that section precedence over -p (a /** value); set it in a params "
            'file after that one\n') in out        # rate_hz is read-only: no ros2 param set
    assert '-p type:=ctc ignored: type is not a parameter of this node' in out


def test_launch_arguments_reach_the_nodes(colcon_install, tmp_path):
    """
    Start ctc and realtime from the launch arguments, over arm.yaml's pd and lockstep.

    The command lines and params files that `ros2 launch arm_control arm.launch.py
    controller:=ctc mode:=realtime` gives the nodes are read off the real ros2 launch.
    """
    import yaml
    from conftest import new_domain_id, release_domain_id
    share = colcon_install / 'share' / 'arm_control' / 'config' / 'arm.yaml'
    domain = new_domain_id()
    procs = {}
    try:
        for name, params in (('controller', [{'use_sim_time': False}, {'type': 'ctc'}]),
                             ('plant', [{'mode': 'realtime'}])):
            files = []
            for k, values in enumerate(params):        # as launch_ros writes a dict
                path = tmp_path / f'launch_params_{name}_{k}'
                path.write_text(yaml.dump({f'/{name}': {'ros__parameters': values}},
                                          default_flow_style=False))
                files += ['--params-file', str(path)]
            exe = colcon_install / 'lib' / 'arm_control' / name
            procs[name] = subprocess.Popen(
                [str(exe), '--ros-args', '-r', f'__node:={name}', '-r', '__ns:=/',
                 '--params-file', str(share), *files], env=subprocess_env(domain),
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        assert 'ctc on joints' in first_lines(procs['controller'], 'on joints')
        assert 'realtime at 1000 Hz' in first_lines(procs['plant'], ' at ')
    finally:
        for p in procs.values():
            p.kill()
            p.communicate()
        release_domain_id(domain)

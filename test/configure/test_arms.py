"""
Test the arm as a parameter (`robot`, `robot_description`).

Per-joint lists of the arm's length, the URDF as the one source of its figures and how one is
overridden, the joint limits option, and `arm-control` on any arm (every controller and
reference, CSV, JSON, plots, tune, refusals).
"""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from arm_control.studies import analysis, offline, plots, tune
from arm_control.configure import builders, validation
from arm_control.messages import cdr
from arm_control.params import declarations, schema
from arm_control import robots
from arm_control.runtime import tracking
from arm_control.params.schema import ConfigError
from support import run_main

ARMS = ('planar_3dof', 'ur5_like')
SPECS = (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE)
PER_JOINT = [(specs, p) for specs in SPECS for p in specs if p.per_joint]


def on(robot, specs=declarations.CONTROLLER, **given):
    """Give the parameters of `specs` on the arm `robot`, with `given`, validated."""
    return validation.validate(specs, validation.complete(specs, {'robot': robot, **given}))


@pytest.mark.parametrize('robot', ARMS)
def test_every_per_joint_list_has_the_arms_length_and_its_urdfs_figures(robot):
    """
    On a URDF arm every per-joint default has per_joint values per joint of it.

    The figures the URDF holds (joints, friction, limits) are the defaults.
    """
    model = robots.load(robot)
    for specs in SPECS:
        p = on(robot, specs)
        for param in specs:
            if param.per_joint and param.name in p:
                assert len(p.to_dict()[param.name]) == param.per_joint * model.n, param.name
        assert p.joints == list(model.joint_names)
        assert p.arm.tau_max == model.tau_max.tolist()
        assert p.arm.b == model.b.tolist() and p.arm.fc == model.fc.tolist()
        assert not any(param.closed_form for param in specs if param.name in p)


@pytest.mark.parametrize('specs, param', PER_JOINT, ids=[p.name for _, p in PER_JOINT])
def test_a_list_of_the_wrong_length_is_refused_naming_it_its_length_and_the_joints(specs,
                                                                                   param):
    """
    One value short on the 6-DOF arm is refused in one line.

    The line names the parameter, the count given and the arm's joints.
    """
    p = on('ur5_like', specs)
    if param.name == 'joints':
        return          # a URDF arm's joints are its own: test_joints_of_a_urdf_arm_are_its_own
    short = p.to_dict()[param.name][:-1]
    with pytest.raises(ConfigError) as err:
        validation.change(specs, p, {param.name: short})
    message = str(err.value)
    assert '\n' not in message and message.startswith(param.name)
    assert f'{len(short)} values' in message and 'wrist_3_joint' in message


# As the Panda's: a revolute joint whose range excludes 0 (its joint4), a prismatic finger of
# 4 cm closed at 0, and a mimic finger
LIMITED = '''<?xml version="1.0"?>
<robot name="limited">
  <link name="base_link"/>
  <link name="upper"><inertial><origin xyz="0.15 0 0"/><mass value="1.0"/>
    <inertia ixx="1e-3" ixy="0" ixz="0" iyy="8e-3" iyz="0" izz="8e-3"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.12 0 0"/><mass value="0.8"/>
    <inertia ixx="1e-3" ixy="0" ixz="0" iyy="4e-3" iyz="0" izz="4e-3"/></inertial></link>
  <link name="finger1"><inertial><origin xyz="0.02 0 0"/><mass value="0.05"/>
    <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <link name="finger2"><inertial><origin xyz="0.02 0 0"/><mass value="0.05"/>
    <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base_link"/><child link="upper"/>
    <axis xyz="0 -1 0"/><limit lower="-2.9" upper="2.9" effort="40" velocity="2"/>
    <dynamics damping="0.1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.07" upper="-0.07" effort="20" velocity="2"/>
    <dynamics damping="0.1"/></joint>
  <joint name="finger_joint1" type="prismatic"><parent link="fore"/><child link="finger1"/>
    <origin xyz="0.25 0.01 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <dynamics damping="0.3"/></joint>
  <joint name="finger_joint2" type="prismatic"><parent link="fore"/><child link="finger2"/>
    <origin xyz="0.25 -0.01 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="finger_joint1"/></joint>
</robot>
'''


@pytest.mark.parametrize('kind', ['step', 'sine', 'waypoints'])
def test_a_urdf_arm_s_defaults_keep_off_its_limits(tmp_path, kind):
    """
    Home and the default references stay a tenth of each range inside the limits.

    So the stops (joint_limits) never act on a run with the defaults, and the step moves every
    joint.
    """
    path = tmp_path / 'limited.urdf'
    path.write_text(LIMITED)
    plant_p = on(str(path), declarations.PLANT, joint_limits=True, substeps=2)
    ctrl_p, ref_p = on(str(path)), on(str(path), declarations.REFERENCE, kind=kind)
    lower, upper = robots.load(str(path)).position_limits
    inner = lower + 0.1 * (upper - lower) - 1e-12, upper - 0.1 * (upper - lower) + 1e-12
    home, target = np.array(plant_p.initial_position), np.array(ref_p.step.target)
    amplitude = np.array(ref_p.sine.amplitude)
    np.testing.assert_allclose(ref_p.waypoints.positions, np.concatenate([target, home]))
    for q in (home, target, home - amplitude, home + amplitude):
        assert np.all((inner[0] <= q) & (q <= inner[1])), q
    assert np.all(np.abs(target - home) >= 0.016) and np.all(amplitude > 0)
    run = offline.run(plant_p, ctrl_p, ref_p, duration=6.0)
    assert not np.any((run.q <= lower) | (run.q >= upper))


def test_a_prismatic_joint_s_effort_is_in_newtons(tmp_path):
    """The plant's log line and the refusals give the finger's limit and friction in N."""
    path = tmp_path / 'limited.urdf'
    path.write_text(LIMITED)
    assert '|tau| <= [40 N m, 20 N m, 20 N];' in builders.describe_plant(
        on(str(path), declarations.PLANT, substeps=2))
    with pytest.raises(ConfigError) as err:
        on(str(path), torque_limit=[40.0, 20.0, 30.0])
    assert str(err.value) == ("torque_limit: [40 N m, 20 N m, 30 N] is above the arm's actuator "
                              'limit arm.tau_max = [40 N m, 20 N m, 20 N] on finger_joint1')
    with pytest.raises(ConfigError, match=r'Coulomb friction \[0 N m, 0 N m, 25 N\] above what '
                                          r'the drive can give, \[40 N m, 20 N m, 20 N\]'):
        on(str(path), declarations.PLANT, substeps=2, **{'arm.fc': [0.0, 0.0, 25.0]})


def test_joints_of_a_urdf_arm_are_its_own():
    """Joints other than the URDF's (another order included) are refused, naming the URDF's."""
    p = on('planar_3dof')
    for joints in (['joint1', 'joint2'], ['joint2', 'joint1', 'joint3'], ['a', 'b', 'c']):
        with pytest.raises(ConfigError, match=r"^joints: .* which its URDF names \['joint1'"):
            validation.validate(declarations.CONTROLLER, p.replace({'joints': joints}))


@pytest.mark.parametrize('name, value', [('arm.L', [0.2, 0.3]), ('arm.m', [1.0, 1.0]),
                                         ('arm.I', [0.1, 0.1]), ('arm.lc', [0.1, 0.1]),
                                         ('arm.coulomb', 'smooth'), ('arm.fs', [0.1, 0.1])])
def test_the_closed_forms_own_figures_contradict_a_urdf_and_are_refused(name, value):
    """
    Link lengths, masses and inertias come from the URDF: given too, they are refused.

    The refusal names the parameter (neither is silently preferred).
    """
    with pytest.raises(ConfigError, match=rf'^{name}: planar_3dof is a URDF arm'):
        on('planar_3dof', **{name: value})


def test_urdf_figures_are_overridden_by_their_parameters():
    """
    Each of arm.tau_max, b, fc, g, mass_scale and payload changes the model the URDF gives.

    Left at their defaults the model is the URDF's.
    """
    urdf = robots.load('ur5_like')
    p = on('ur5_like', declarations.PLANT)
    q, dq = np.array(robots.DESIGNS['ur5_like']['home']), np.full(6, 0.3)
    same = builders.build_model(p)
    np.testing.assert_array_equal(same.D(q), urdf.D(q))
    np.testing.assert_array_equal(same.V(q, dq), urdf.V(q, dq))
    tau_max = [150.0, 150.0, 150.0, 28.0, 28.0, 10.0]
    model = builders.build_model(p.replace({'arm.tau_max': tau_max, 'arm.b': [1.0] * 6,
                                            'arm.fc': [0.5] * 6}))
    np.testing.assert_array_equal(model.tau_max, tau_max)
    np.testing.assert_allclose(model.F(dq), 1.0 * dq + 0.5 * np.sign(dq))
    half = builders.build_model(p.replace({'arm.g': 4.905}))
    np.testing.assert_allclose(half.G(q), urdf.G(q) / 2, rtol=1e-12)
    np.testing.assert_allclose(builders.build_model(p.replace({'arm.mass_scale': 1.1})).D(q),
                               1.1 * urdf.D(q), rtol=1e-12)
    heavier = builders.build_model(p.replace({'arm.payload': 2.0}))
    assert abs(heavier.G(q)[1]) > abs(urdf.G(q)[1]) + 1.0
    with pytest.raises(ConfigError, match=r'^torque_limit: .* above .*wrist_3_joint'):
        on('ur5_like', **{'arm.tau_max': tau_max})      # the controller's 28 N m default


def test_robot_description_is_the_arm_whatever_robot_says():
    """A non-empty robot_description is the arm; robot is not read then."""
    p = on('ur5_like', declarations.CONTROLLER, robot_description=robots.urdf('planar_3dof'))
    assert p.joints == ['joint1', 'joint2', 'joint3']
    assert builders.build_model(p).n == 3


@pytest.mark.parametrize('robot, words', [
    ('nowhere.urdf', 'neither a shipped arm'), ('topic', 'robot_description topic')])
def test_a_robot_that_is_not_an_arm_is_refused_naming_robot(robot, words):
    with pytest.raises(ConfigError, match=rf'^robot: .*{words}'):
        on(robot)


def test_the_source_arm_never_imports_pinocchio():
    """
    Parameters, the offline loop and the CLI on the source's arm leave Pinocchio unimported.

    The URDF model stays unimported too; a URDF arm imports them.
    """
    code = ('import sys; from arm_control.cli import command_line\n'
            'assert command_line.main(["simulate", "--controller", "ctc", "--duration", "0.1"])'
            ' == 0\n'
            'assert "pinocchio" not in sys.modules and "arm_control.model.urdf" not in '
            'sys.modules, "imported"\n'
            'assert command_line.main(["simulate", "--robot", "planar_3dof", "--duration", '
            '"0.1"]) == 0\n'
            'assert "pinocchio" in sys.modules')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr


def test_joint_limits_hold_a_joint_driven_past_its_urdf_limit():
    """
    With joint_limits, joint 2 of planar_3dof stops near its URDF limit, and it is reported.

    Without, it goes through; a start outside the limits is refused with it on; the source's
    arm, which has no limits, gets no stops.
    """
    plant_p = on('planar_3dof', declarations.PLANT, initial_position=[0.5, 2.3, 0.0])
    ctrl_p = on('planar_3dof', type='pdg')
    ref_p = on('planar_3dof', declarations.REFERENCE, **{'step.target': [0.5, 3.5, 0.0]})
    upper = robots.load('planar_3dof').position_limits[1][1]
    free = offline.run(plant_p, ctrl_p, ref_p, duration=2.0)
    held = offline.run(plant_p.replace({'joint_limits': True}), ctrl_p, ref_p, duration=2.0)
    assert free.q[-1, 1] > upper + 0.5
    assert upper < held.q[-1, 1] < upper + 0.01
    plant = builders.build_plant(plant_p.replace({'joint_limits': True,
                                                  'initial_position': [0.5, 2.4, 0.0]}))
    for _ in range(300):    # gravity held, joint 2 pushed up
        plant.step(plant.model.G(plant.q) + [0.0, 1.0, 0.0], 1e-3)
    assert plant.at_limit.tolist() == [False, True, False]
    with pytest.raises(ConfigError, match=r'^initial_position: joint2 starts at 2\.6'):
        validation.validate(declarations.PLANT, plant_p.replace(
            {'joint_limits': True, 'initial_position': [0.5, 2.6, 0.0]}))
    source = validation.validate(declarations.PLANT, schema.defaults(
        declarations.PLANT).replace({'joint_limits': True}))
    assert builders.build_plant(source).limits is None


def test_the_step_check_holds_on_a_urdf_arm():
    """
    The plant's RK4 step is checked on a URDF arm too.

    20 Hz on the 6-DOF arm is refused naming the substeps that would do, and those substeps are
    taken.
    """
    p = on('ur5_like', declarations.PLANT)
    with pytest.raises(ConfigError, match=r'substeps (\d+) would do') as err:
        validation.change(declarations.PLANT, p.replace({'rate_hz': 20.0}), {'substeps': 1})
    enough = int(str(err.value).split('substeps ')[-1].split()[0])
    validation.change(declarations.PLANT, p.replace({'rate_hz': 20.0}), {'substeps': enough})


# --- the command line on any arm -------------------------------------------------------------

TRAJECTORY = """
joint_names: [joint3, joint1, joint2]      # any order: joints are matched by name
points:
- positions: [0.2, 0.8, 0.3]
  velocities: [0.0, 0.0, 0.0]
  accelerations: [0.0, 0.0, 0.0]
  time_from_start: {sec: 1, nanosec: 0}
- positions: [0.6, 0.4, 0.9]
  velocities: [0.0, 0.0, 0.0]
  accelerations: [0.0, 0.0, 0.0]
  time_from_start: {sec: 2, nanosec: 500000000}
---
"""


@pytest.mark.parametrize('robot', ARMS)
@pytest.mark.parametrize('controller', declarations.TYPES)
def test_simulate_any_arm_with_every_controller_and_reference(tmp_path, capsys, robot,
                                                              controller):
    """
    Simulate --robot runs with each controller on a step, a sine and a trajectory file.

    It writes JSON with a value per joint, CSV with t and n columns each of q, dq, qd, tau.
    """
    n = robots.load(robot).n
    path = tmp_path / 'traj.yaml'
    names = robots.load(robot).joint_names
    path.write_text(f'joint_names: {list(names)}\npoints:\n- positions: '
                    f'{list(robots.DESIGNS[robot]["home"])}\n  time_from_start: {{sec: 1}}\n')
    for kind in ('step', 'sine', 'trajectory'):
        argv = ['simulate', '--robot', robot, '--controller', controller, '--reference', kind,
                '--duration', '0.3', '--json', '--csv', str(tmp_path / 'run.csv'),
                '--trajectory', str(path)]
        code, out, err = run_main(argv, capsys)
        assert code == 0, err
        metrics = json.loads(out)
        assert all(len(metrics[k]) == n for k in analysis.METRICS), kind
        with open(tmp_path / 'run.csv') as f:
            rows = list(csv.reader(f))
        assert rows[0] == ['t'] + [f'{x}{j + 1}' for x in ('q', 'dq', 'qd', 'tau')
                                   for j in range(n)]
        assert len(rows) == 301 and all(len(r) == 1 + 4 * n for r in rows)


def test_a_trajectory_file_is_followed_as_the_controller_follows_it(tmp_path, capsys):
    """
    The CSV of `simulate --reference trajectory` equals the controller's own loop offline.

    That loop is a `tracking.Tracker` given the trajectory, answering each state of the plant;
    every value agrees to 1e-12.
    """
    path = tmp_path / 'traj.yaml'
    path.write_text(TRAJECTORY)
    argv = ['simulate', '--robot', 'planar_3dof', '--controller', 'ctc', '--reference',
            'trajectory', '--trajectory', str(path), '--duration', '3', '--csv',
            str(tmp_path / 'run.csv')]
    code, _, err = run_main(argv, capsys)
    assert code == 0, err
    got = np.loadtxt(tmp_path / 'run.csv', delimiter=',', skiprows=1)
    plant_p, ctrl_p = on('planar_3dof', declarations.PLANT), on('planar_3dof', type='ctc')
    plant = builders.build_plant(plant_p)
    msg = cdr.JointTrajectory(0, ['joint3', 'joint1', 'joint2'], np.array([1.0, 2.5]),
                              np.array([[0.2, 0.8, 0.3], [0.6, 0.4, 0.9]]), np.zeros((2, 3)),
                              np.zeros((2, 3)), None)
    tracker = tracking.Tracker(ctrl_p.joints, builders.build_law(
        ctrl_p, builders.build_model(ctrl_p)), builders.command_limit(ctrl_p))
    tracker.trajectory(msg)
    rows = []
    for k in range(3000):
        step = tracker.state(k * 1_000_000, plant.q, plant.dq)
        rows.append([k * 1e-3, *plant.q, *plant.dq, *step.ref.q])
        rows[-1] += plant.step(step.command, 1e-3).tolist()
    np.testing.assert_allclose(got, rows, rtol=0, atol=1e-12)
    assert abs(got[-1, 1] - 0.4) < 1e-3 and abs(got[-1, 3] - 0.6) < 1e-3   # it did get there


def test_a_trajectory_file_may_name_a_mimic_joint_of_the_urdf(tmp_path):
    """The reference node's trajectory file names the gripper's mimic finger: left out."""
    from support import GRIPPER
    urdf = GRIPPER.replace('MIMIC', '<mimic joint="left" multiplier="1" offset="0"/>')
    path = tmp_path / 'traj.yaml'
    path.write_text('joint_names: [shoulder, right, left]\npoints:\n'
                    '- positions: [0.5, 0.02, 0.02]\n  time_from_start: {sec: 1}\n')
    p = validation.validate(declarations.REFERENCE, validation.complete(
        declarations.REFERENCE, {'robot_description': urdf, 'kind': 'trajectory',
                                 'trajectory.file': str(path)}))
    times, positions, *_ = builders.trajectory_points(p)
    assert times.tolist() == [1.0] and positions.tolist() == [[0.5, 0.02]]


@pytest.mark.parametrize('text, words', [
    ('<robot name="f"><link name="w"/><link name="a"/><joint name="free" type="floating">'
     '<parent link="w"/><child link="a"/></joint></robot>', "joint 'free' is floating"),
    ('<robot name="x"><link name="a">\n</robot>', 'not well-formed XML'),
    ('<robot name="x"><link name="a"/></robot>', 'no moving joint')],
    ids=['floating_base', 'malformed_xml', 'no_joint'])
def test_a_urdf_that_is_not_an_arm_exits_2_with_one_line(tmp_path, capsys, text, words):
    path = tmp_path / 'arm.urdf'
    path.write_text(text)
    code, out, err = run_main(['simulate', '--robot', str(path), '--duration', '0.1'], capsys)
    assert code == 2 and not out
    assert err.count('\n') == 1 and err.startswith('arm-control: error: robot: ')
    assert words in err and str(path) in err


@pytest.mark.parametrize('option', [['--step-target', '1', '2'], ['--initial-position', '0'],
                                    ['--coulomb', '0.1', '0.1', '0.1', '0.1']])
def test_a_wrong_length_option_exits_2_naming_the_parameter(capsys, option):
    code, _, err = run_main(['simulate', '--robot', 'planar_3dof', *option], capsys)
    assert code == 2 and err.count('\n') == 1
    assert "joints of planar_3dof ['joint1', 'joint2', 'joint3']" in err


def test_urdf_prints_the_robots_own_urdf(capsys):
    code, out, _ = run_main(['urdf', '--robot', 'ur5_like'], capsys)
    assert code == 0 and out == robots.urdf('ur5_like')


def test_tune_ki_finds_the_integrator_a_model_error_needs_on_a_urdf_arm():
    """
    Tune ki on planar_3dof, its plant 10 % heavier than the model, chooses a Ki past 0.

    The steady-state error falls from Ki = 0 as Ki grows (each candidate run alone, as a URDF
    arm needs).
    """
    plant_p = on('planar_3dof', declarations.PLANT, **{'arm.mass_scale': 1.1})
    ctrl_p, ref_p = on('planar_3dof'), on('planar_3dof', declarations.REFERENCE)
    sweep = tune.sweep_ki(plant_p, ctrl_p, ref_p, [0.0, 30.0, 100.0], duration=3.0)
    error = sweep.figures['steady-state |e| (rad)']
    assert error[0] > 1e-3 and error[2] < error[1] < error[0]
    assert sweep.value == 100.0


def test_plots_of_many_joints_have_a_row_per_joint(tmp_path):
    """Two or three joints: a column each (the source's figures); six: a row each."""
    from PIL import Image
    sizes = {}
    for robot in ('source_2dof', 'ur5_like'):
        p = [on(robot, s) for s in SPECS]
        run = offline.run(*p, duration=0.2)
        plots.plot({'run': run}, tmp_path / f'{robot}.png')
        sizes[robot] = Image.open(tmp_path / f'{robot}.png').size
    assert sizes['source_2dof'] == (1100, 800)
    width, height = sizes['ur5_like']
    assert height > width


def test_an_arm_with_a_two_finger_gripper_runs(tmp_path, capsys):
    """
    A branch (two prismatic fingers on the arm) is simulated as it is.

    simulate --robot takes its joints in Pinocchio's order, and PD+G holds the arm joint at its
    target.
    """
    from support import GRIPPER
    path = tmp_path / 'gripper.urdf'
    path.write_text(GRIPPER.replace('MIMIC', ''))
    code, out, err = run_main(['simulate', '--robot', str(path), '--controller', 'pdg',
                               '--step-target', '0.5', '0.02', '0.02', '--duration', '2',
                               '--json'], capsys)
    assert code == 0, err
    assert json.loads(out)['steady_state_error'][0] < 1e-6
    assert on(str(path)).joints == ['shoulder', 'left', 'right']


def test_the_step_check_includes_the_joint_limit_stops():
    """
    The stops are a fast mode of the arm, which the step check includes.

    planar_3dof at 100 Hz is accepted without them and refused with joint_limits, naming the
    substeps that would do; those are then taken.
    """
    p = on('planar_3dof', declarations.PLANT, rate_hz=100.0)
    with pytest.raises(ConfigError, match=r'substeps (\d+) would do') as err:
        validation.change(declarations.PLANT, p, {'joint_limits': True})
    enough = int(str(err.value).split('substeps ')[-1].split()[0])
    validation.change(declarations.PLANT, p, {'joint_limits': True, 'substeps': enough})

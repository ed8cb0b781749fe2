"""arm-control identify on bags of noise-free runs, and its refusals."""

import json
import re

import numpy as np
import pytest

from arm_control.identify import base as bases
from arm_control.identify import consistent, regressor
from arm_control.model.urdf import UrdfModel
from conftest import bag_joint_state, write_bag
from support import GRIPPER, PALM, identification_runs, run_main

NAMES = ['joint1', 'joint2']


def bag(path, t, q, effort):
    """Write (t, q, effort) as the plant's joint_states (velocity: zeros, never used)."""
    ns = (np.asarray(t) * 1e9).round().astype(int)
    write_bag(path, [('/joint_states', 'sensor_msgs/msg/JointState', int(k),
                      bag_joint_state(int(k), NAMES, qk, np.zeros(len(qk)), ek))
                     for k, qk, ek in zip(ns, q, effort)])
    return str(path)


def test_identify_reports_the_base_parameters_and_the_held_out_torque(tmp_path, capsys):
    """Two bags of the source's arm: the fit, the held-out RMS, the cut-off, the plot."""
    _, _, (fit, held_out) = identification_runs('source_2dof', 1.0)
    fit_bag, check_bag = bag(tmp_path / 'fit', *fit), bag(tmp_path / 'check', *held_out)
    code, out, err = run_main(['identify', fit_bag, '--validate', check_bag, '--json',
                               '--plot-dir', str(tmp_path / 'plots'), '--config',
                               str(tmp_path / 'arm.yaml')], capsys)
    assert code == 2 and 'arm.yaml' in err        # a missing params file named, then none
    (tmp_path / 'arm.yaml').write_text('/**:\n  ros__parameters:\n    arm.b: [0.05, 0.07]\n'
                                       '    arm.fc: [0.02, 0.01]\n')
    urdf = tmp_path / 'identified.urdf'
    code, out, err = run_main(['identify', fit_bag, '--validate', check_bag, '--json',
                               '--plot-dir', str(tmp_path / 'plots'), '--config',
                               str(tmp_path / 'arm.yaml'), '--write-urdf', str(urdf)], capsys)
    assert code == 0, err
    report = json.loads(out)
    assert len(report['base_parameters']) == 10 and report['cutoff_hz'] > 0
    assert max(report['validation']['rms']) < 3e-6
    assert all((tmp_path / 'plots' / name).stat().st_size > 0
               for name in ('torque.png', 'parameters.png'))
    assert report['consistent']['relative_rms_to_estimate'] < 1e-4
    code, out, err = run_main(['urdf', '--robot', str(urdf)], capsys)   # --robot FILE takes it
    damping = [float(x) for x in re.findall(r'damping="([^"]+)"', out)]
    assert code == 0 and np.allclose(damping, [0.05, 0.07], rtol=1e-6), err
    code, out, _ = run_main(['identify', fit_bag], capsys)
    assert code == 0 and 'zero-phase filter cut-off' in out and 'joint2.fc' in out


@pytest.mark.parametrize('mimic', ['', '<mimic joint="left" multiplier="-0.5" offset="0.03"/>'],
                         ids=['tree', 'mimic'])
def test_the_workflow_identifies_a_gripper_with_a_fixed_link_and_a_mimic_finger(
        tmp_path, capsys, mimic):
    """
    Run excite, simulate --bag, identify --validate --write-urdf, simulate --robot FILE.

    No code of the gripper's own.

    A tree (two fingers on the arm), a fixed link (the palm, merged into the arm's body), and
    with its right finger following the left: the base parameters to 1e-6 of their norm, the
    held-out torque to 1e-6 N m (and 1e-5 of each joint's), as the arms, the written URDF
    physically consistent, and the arm again. Measured 8.0e-10 and 1.2e-10 N m (1.7e-9 and
    3.3e-11 with the mimic). A finger's Coulomb friction is the size of its torque: with
    filtfilt's Butterworth on W and the torque, whose tails carried what the friction leaves
    where a finger sticks past the rows left out, 5.1e-5 and 3.5e-6 N m.
    """
    urdf = tmp_path / 'gripper.urdf'
    urdf.write_text(GRIPPER.replace('MIMIC', mimic).replace('</robot>', PALM))
    model = UrdfModel(urdf.read_text())
    n = model.n
    b, fc = [0.05 + 0.02 * i for i in range(n)], [0.02 / (i + 1) for i in range(n)]
    config = tmp_path / 'arm.yaml'      # friction as the other arms' tests have it
    config.write_text(f'/**:\n  ros__parameters:\n    arm.b: {b}\n    arm.fc: {fc}\n')
    arm = ['--robot', str(urdf), '--config', str(config)]
    for k in (1, 2):
        code, _, err = run_main(['excite', *arm, '--out', str(tmp_path / f'e{k}.yaml'),
                                 '--period', '3', '--harmonics', '3', '--iterations', '3',
                                 '--seed', str(k)], capsys)
        assert code == 0, err
        code, _, err = run_main(['simulate', *arm, '--trajectory', str(tmp_path / f'e{k}.yaml'),
                                 '--controller', 'ctc', '--duration', '3', '--bag',
                                 str(tmp_path / f'm{k}')], capsys)
        assert code == 0, err
    identified = tmp_path / 'identified.urdf'
    code, out, err = run_main(['identify', str(tmp_path / 'm1'), '--validate',
                               str(tmp_path / 'm2'), *arm, '--json', '--write-urdf',
                               str(identified)], capsys)
    assert code == 0, err
    report = json.loads(out)
    model = model.with_friction(b, fc)
    base = bases.base_parameters(model)
    truth = base.of(regressor.standard_parameters(model))
    beta = np.array([p['estimate'] for p in report['base_parameters']])
    assert [p['combination'] for p in report['base_parameters']] == base.labels()
    assert np.linalg.norm(beta - truth) <= 1e-6 * np.linalg.norm(truth), beta - truth
    held_out = report['validation']
    assert max(held_out['rms']) < 1e-6, held_out
    assert np.all(np.array(held_out['rms']) < 1e-5 * np.array(held_out['torque_rms']))
    assert report['consistent']['relative_rms_to_estimate'] < 1e-4
    written = UrdfModel(identified.read_text())
    assert written.mimic == model.mimic and written.link_names == model.link_names
    assert consistent.conditions(regressor.standard_parameters(written),
                                 written.link_names) == []
    np.testing.assert_allclose(written.b, b, rtol=1e-3)     # the mimic's share not counted twice
    code, out, err = run_main(['simulate', '--robot', str(identified), '--trajectory',
                               str(tmp_path / 'e2.yaml'), '--controller', 'ctc', '--duration',
                               '1'], capsys)
    assert code == 0 and 'ctc trajectory' in out, err


def test_identify_refuses_a_bag_without_effort_or_too_short_in_one_line(tmp_path, capsys):
    _, _, (fit, _) = identification_runs('source_2dof', 1.0)
    t, q, effort = fit
    cases = [(bag(tmp_path / 'no_effort', t, q, np.zeros((len(t), 0))), 'no effort'),
             (bag(tmp_path / 'short', t[:100], q[:100], effort[:100]), 'too short')]
    for path, says in cases:
        code, out, err = run_main(['identify', path], capsys)
        assert code == 2 and out == '' and says in err and len(err.splitlines()) == 1, err


def test_simulate_writes_the_run_as_the_plant_publishes_its_joint_states(tmp_path, capsys):
    """--bag: q and q' of each step, the effort of the step before it (none before the first)."""
    from arm_control.bags import bag_reader
    code, _, err = run_main(['simulate', '--duration', '0.2', '--csv', str(tmp_path / 'run.csv'),
                             '--bag', str(tmp_path / 'run')], capsys)
    assert code == 0, err
    run = np.loadtxt(tmp_path / 'run.csv', delimiter=',', skiprows=1)
    t, q, dq, effort = bag_reader.read_joint_states(tmp_path / 'run', NAMES)
    assert np.allclose(t, run[:, 0], atol=1e-9) and np.array_equal(q, run[:, 1:3])
    assert np.array_equal(dq, run[:, 3:5]) and np.array_equal(effort[1:], run[:-1, 7:9])
    assert np.array_equal(effort[0], [0.0, 0.0])


def test_identify_loop_refuses_bad_input_in_one_line_before_any_run(tmp_path, capsys):
    """An unknown arm, a negative payload, a zero scale or duration, an --out in use: exit 2."""
    (tmp_path / 'used').mkdir()
    (tmp_path / 'used' / 'loop.json').write_text('{}')
    cases = [(['--robot', 'no_such_arm'], 'no_such_arm'), (['--payload', '-0.1'], '--payload'),
             (['--mass-scale', '0'], '--mass-scale'), (['--duration', '0'], '--duration'),
             (['--payload', 'nan'], '--payload'), (['--out', str(tmp_path / 'used')], 'empty')]
    for options, says in cases:
        out = ['--out', str(tmp_path / 'new')] if '--out' not in options else []
        code, stdout, err = run_main(['identify-loop', *options, *out], capsys)
        assert code == 2 and stdout == '' and says in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / 'new').exists()

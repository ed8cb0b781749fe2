"""arm-control robustness as a user runs it: its report, its reproducibility, its refusals."""

import json
import shlex

import pytest

from support import run_main

FAST = '''
/**:
  ros__parameters:
    rate_hz: 250.0
reference:
  ros__parameters:
    step:
      target: [0.2, -0.2, 0.2]
'''
MASSES = '''
mass_scale: {uniform: [0.8, 1.4]}
coulomb: {uniform: [0.0, 0.01]}
constraints: {goal: 0.02, goal_time: 1.35}
'''


@pytest.fixture
def files(tmp_path):
    (tmp_path / 'fast.yaml').write_text(FAST)
    (tmp_path / 'masses.yaml').write_text(MASSES)
    return tmp_path


def _study(files, capsys, *more):
    return run_main(['robustness', '--controller', 'pdg', '--distributions',
                     str(files / 'masses.yaml'), '--duration', '1.5', '--samples', '10',
                     '--chunk', '5', '--seed', '3', *more], capsys)


def test_the_report_names_the_cause_and_each_worst_line_reproduces_it(files, capsys):
    code, out, err = _study(files, capsys, '--json', '--report', str(files / 'one'))
    assert code == 0, err
    assert 'robustness: 5/10' in err and 'robustness: 10/10' in err       # progress, in chunks
    result = json.loads(out)
    assert 0 < result['passed'] < 10 and result['failures']['goal'] == 10 - result['passed']
    low, high = result['pass_rate_ci95']
    assert low < result['pass_rate'] < high
    top = result['sensitivity'][0]
    assert top['component'] == 'mass_scale' and top['failures_lean'] == 'high'
    assert top['ks_distance'] > max(s['ks_distance'] for s in result['sensitivity'][1:])
    worst = result['worst'][0]
    assert worst['failure'] == 'goal'
    argv = shlex.split(worst['command'])
    assert argv[:2] == ['arm-control', 'simulate']
    code, out, err = run_main(argv[1:], capsys)
    assert code == 0, err
    assert max(json.loads(out)['max_abs_error']) == pytest.approx(worst['max_abs_error'],
                                                                  abs=1e-9)
    code, again, _ = _study(files, capsys, '--json')
    assert again == json.dumps(result) + '\n'                       # same seed, same report
    assert json.loads((files / 'one' / 'report.json').read_text()) == result
    assert (files / 'one' / 'max_error.png').stat().st_size > 0
    assert worst['command'] in (files / 'one' / 'report.md').read_text()


def test_a_diverging_plant_is_a_failed_scenario_with_its_parameters(files, capsys):
    (files / 'stiff.yaml').write_text('mass_scale: 0.001\nviscous: 50.0\n')
    code, out, err = run_main(['robustness', '--robot', 'planar_3dof', '--controller', 'pd',
                               '--config', str(files / 'fast.yaml'), '--distributions',
                               str(files / 'stiff.yaml'), '--duration', '0.2', '--samples',
                               '2', '--json'], capsys)
    assert code == 0, err
    result = json.loads(out)
    assert result['failures']['diverged'] == 2 and result['passed'] == 0
    assert result['worst'][0]['parameters']['arm.mass_scale'] == 0.001
    assert result['worst'][0]['max_abs_error'] is None


@pytest.mark.parametrize('doc, option, named', [
    ('payload: {uniform: [0.0, 1.0]}\nbacklsh: 0.01\n', [], 'backlsh'),
    ('mass_scale: {uniform: [-1.0, 1.0]}\n', [], 'mass_scale'),
    ('', ['--samples', '100001'], '--samples'),
    ('', ['--duration', '0'], '--duration'),        # was a ZeroDivisionError
    ('', ['--duration', '-1'], '--duration'),
])
def test_bad_input_is_refused_in_one_line_naming_it(files, capsys, doc, option, named):
    (files / 'bad.yaml').write_text(doc)
    code, out, err = run_main(['robustness', '--robot', 'planar_3dof', '--controller', 'pd',
                               '--distributions', str(files / 'bad.yaml'), *option], capsys)
    assert code == 2 and out == ''
    assert err.startswith(f'arm-control: error: {named}') and err.count('\n') == 1


def test_a_report_directory_it_cannot_make_is_refused_before_the_study_runs(files, capsys):
    """One line naming it, and no progress line: the study did not run to be lost."""
    (files / 'a_file').write_text('')
    code, out, err = run_main(['robustness', '--robot', 'planar_3dof', '--controller', 'pd',
                               '--samples', '4', '--report', str(files / 'a_file' / 'report')],
                              capsys)
    assert code == 2 and out == '' and '/4 scenarios' not in err, err     # no progress line
    assert err.endswith(f"\narm-control: error: {files / 'a_file' / 'report'}: Not a "
                        f"directory\n"), err


def test_simulate_sets_a_plant_parameter_as_ros_reads_it_and_refuses_an_unknown_one(capsys):
    code, out, err = run_main(['simulate', '--duration', '0.1', '--json',
                               '--set', 'sensor.position_noise=1e-4'], capsys)
    assert code == 0, err
    code, plain, _ = run_main(['simulate', '--duration', '0.1', '--json'], capsys)
    assert json.loads(out)['max_abs_error'] != json.loads(plain)['max_abs_error']
    code, out, err = run_main(['simulate', '--set', 'arm.bogus=1.0'], capsys)
    assert code == 2 and err.startswith('arm-control: error: --set arm.bogus=1.0')


def test_a_study_without_distributions_says_its_scenarios_are_all_the_nominal_plant(capsys):
    """Without --distributions nothing is drawn: it says so rather than pass N copies quietly."""
    code, out, err = run_main(['robustness', '--controller', 'pd', '--duration', '0.1',
                               '--samples', '2', '--json'], capsys)
    assert code == 0, err
    assert 'no --distributions: every scenario is the nominal plant' in err
    assert json.loads(out)['passed'] in (0, 2)

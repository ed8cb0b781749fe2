import argparse
import csv
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from arm_control.studies import analysis, scenarios
from arm_control.control import design
from arm_control.params import declarations, schema
from arm_control.sim import simulate
from conftest import bag_joint_state, bag_trajectory, write_bag
from support import run_main, signal_once_held

ROOT = Path(__file__).resolve().parents[2]
ARM_YAML = ROOT / 'config' / 'arm.yaml'
KEYS = ('max_abs_error', 'rms_error', 'steady_state_error', 'saturation_fraction',
        'max_abs_torque')
PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def executable():
    """Find the installed arm-control command of this interpreter's environment."""
    here = Path(sys.executable).parent / 'arm-control'
    return str(here) if here.exists() else shutil.which('arm-control')


SLOW_IMPORTS = ('control', 'scipy', 'matplotlib', 'rosbags', 'mcap', 'pinocchio', 'rclpy',
                'numba')


@pytest.mark.parametrize('argv', [['simulate', '--duration', '0.1', '--json'],
                                  ['simulate', '--controller', 'ctc', '--reference', 'sine',
                                   '--duration', '0.1', '--config', str(ARM_YAML)]])
def test_simulate_imports_only_what_it_needs(argv):
    """
    Import none of the slow packages in a simulation, unless it plots or reads a bag.

    The slow packages: python-control, scipy, matplotlib, rosbags, pinocchio, rclpy, numba,
    together over a second.
    """
    code = (f'import sys; from arm_control.cli import command_line; command_line.main({argv!r}); '
            f'print(*sorted({{m.split(".")[0] for m in sys.modules}} & {set(SLOW_IMPORTS)!r}))')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.splitlines()[-1] == ''


def assert_metrics(metrics):
    """Each metric a list of two finite numbers."""
    for key in KEYS:
        assert len(metrics[key]) == 2, key
        assert all(isinstance(v, (int, float)) and math.isfinite(v) for v in metrics[key]), key


def test_simulate_json_prints_only_metrics(capsys):
    """`simulate --json` prints one JSON object of the metrics, two numbers per metric."""
    code, out, err = run_main(['simulate', '--json', '--duration', '2'], capsys)
    assert code == 0
    metrics = json.loads(out)
    assert set(KEYS) <= set(metrics)
    assert_metrics(metrics)
    # the default run is PD on the 1 rad step: it starts 1 rad away and never beats the limit
    assert metrics['max_abs_error'][1] == pytest.approx(1.0, abs=1e-9)
    assert all(v <= 1.18 + 1e-12 for v in metrics['max_abs_torque'])


@pytest.mark.parametrize('controller', ['pd', 'pid', 'pdg', 'ctc'])
def test_simulate_each_controller(capsys, controller):
    """`simulate --controller X` runs X on a sine; CTC started on the reference tracks closest."""
    code, out, _ = run_main(['simulate', '--json', '--controller', controller, '--reference',
                             'sine', '--duration', '3', '--initial-velocity', '1', '1',
                             '--metrics-from', '1'], capsys)
    assert code == 0
    metrics = json.loads(out)
    assert_metrics(metrics)
    if controller == 'ctc':
        assert max(metrics['max_abs_error']) < 0.01
    else:
        assert max(metrics['max_abs_error']) > 0.01


def test_simulate_csv(tmp_path, capsys):
    """--csv writes the header t,q1,...,tau2 and one row per control step, |tau| <= 1.18."""
    path = tmp_path / 'run.csv'
    code, _, _ = run_main(['simulate', '--duration', '1.5', '--rate', '200', '--csv',
                           str(path)], capsys)
    assert code == 0
    with open(path) as f:
        rows = list(csv.reader(f))
    assert ','.join(rows[0]) == 't,q1,q2,dq1,dq2,qd1,qd2,tau1,tau2'
    data = np.array(rows[1:], float)
    assert data.shape == (round(1.5 * 200), 9)
    np.testing.assert_allclose(data[:, 0], np.arange(300) / 200, rtol=0, atol=1e-12)
    assert np.all(np.abs(data[:, 7:]) <= 1.18)
    assert np.max(np.abs(data[:, 7:])) == pytest.approx(1.18)     # the step saturates
    np.testing.assert_allclose(data[:, 5:7], 1.0)                  # the step target
    np.testing.assert_allclose(data[0, 1:5], 0.0)                  # starts at rest


def test_simulate_plot_writes_png(tmp_path, capsys):
    """--plot FILE.png writes a PNG image."""
    path = tmp_path / 'run.png'
    code, _, _ = run_main(['simulate', '--duration', '0.5', '--plot', str(path)], capsys)
    assert code == 0
    assert path.read_bytes()[:8] == PNG_SIGNATURE


def params_file(tmp_path, controller_body):
    """Write a params file with the given controller ros__parameters lines."""
    lines = ''.join(f'    {line}\n' for line in controller_body.splitlines())
    path = tmp_path / 'bad.yaml'
    path.write_text(f'controller:\n  ros__parameters:\n{lines}')
    return str(path)


def write(tmp_path, content):
    """Write a file bad.yaml with `content` (text or bytes)."""
    path = tmp_path / 'bad.yaml'
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return str(path)


BAD_INPUTS = {
    'missing_config': (lambda tmp: ['--config', str(tmp / 'missing.yaml')], ['missing.yaml']),
    'directory_config': (lambda tmp: ['--config', str(tmp)], [None]),
    'invalid_yaml': (lambda tmp: ['--config', write(tmp, 'controller: [1, 2\n')], ['YAML']),
    'not_a_map': (lambda tmp: ['--config', write(tmp, '- 1\n- 2\n')], ['map']),
    'not_utf8': (lambda tmp: ['--config', write(tmp, b'\x89PNG\r\n\x1a\n\x00')], ['bad.yaml']),
    'unknown_key': (lambda tmp: ['--config', params_file(tmp, 'pd:\n  wm: [1.0, 1.0]')],
                    ['pd.wm']),
    'wrong_length': (lambda tmp: ['--config', params_file(tmp, 'pd:\n  wn: [12.0]')],
                     ['pd.wn']),
    'integer_for_float': (lambda tmp: ['--config', params_file(tmp, 'arm:\n  g: 10')],
                          ['arm.g']),
    'non_positive_mass': (lambda tmp: ['--config', params_file(tmp, 'arm:\n  m: [0.0, 0.37]')],
                          ['arm.m']),
    'parameters_not_a_map': (lambda tmp: ['--config', write(
        tmp, 'controller:\n  ros__parameters: [1, 2]\n')], ['controller']),
    'unstable_ctc': (lambda tmp: ['--controller', 'ctc', '--config', params_file(
        tmp, 'ctc:\n  poles: [-4.0, -4.0, 2.0, -9.0]')], ['CTC']),
    'unknown_controller': (lambda tmp: ['--controller', 'lqr'], ['lqr']),
    'unknown_reference': (lambda tmp: ['--reference', 'square'], ['square']),
    'bad_number': (lambda tmp: ['--duration', 'ten'], ['ten']),
    'negative_duration': (lambda tmp: ['--duration', '-1'], ['duration']),
    'zero_rate': (lambda tmp: ['--rate', '0'], ['rate']),
    'duration_below_one_step': (lambda tmp: ['--duration', '0.0001'], ['duration']),
    'metrics_after_end': (lambda tmp: ['--duration', '1', '--metrics-from', '5'], ['5']),
    'plot_below_a_file': (lambda tmp: ['--plot', str(write(tmp, '') + '/run.png')],
                          ['bad.yaml/run.png', 'Not a directory']),
    'csv_below_a_file': (lambda tmp: ['--csv', str(write(tmp, '') + '/run.csv')],
                         ['bad.yaml/run.csv', 'Not a directory']),
    'bag_below_a_file': (lambda tmp: ['--bag', str(write(tmp, '') + '/run')],
                         ['bad.yaml', 'File exists']),
}


@pytest.mark.parametrize('case', BAD_INPUTS)
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, case):
    """Bad input ends with exit code 2 and one stderr line naming the problem, no traceback."""
    args, words = BAD_INPUTS[case]
    argv = ['simulate', '--json', '--duration', '0.5'] + args(tmp_path)
    code, out, err = run_main(argv, capsys)
    assert code == 2
    assert out == ''
    assert 'Traceback' not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert 'error' in lines[0]
    for word in words:
        assert (word or tmp_path.name) in lines[0]


def test_installed_command_simulates():
    """The installed arm-control executable runs simulate --json and exits 0."""
    exe = executable()
    assert exe, 'arm-control is not installed'
    result = subprocess.run([exe, 'simulate', '--json', '--duration', '1', '--controller',
                             'pdg'], capture_output=True, text=True, timeout=120,
                            env={**os.environ, 'MPLBACKEND': 'Agg'})
    assert result.returncode == 0, result.stderr
    assert_metrics(json.loads(result.stdout))


def test_installed_command_bad_config_exits_2(tmp_path):
    """The installed executable exits 2 with one line on stderr for a bad params file."""
    exe = executable()
    assert exe, 'arm-control is not installed'
    path = params_file(tmp_path, 'arm:\n  m: [-1.0, 0.37]')
    result = subprocess.run([exe, 'simulate', '--config', path], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 2
    assert result.stdout == ''
    assert len(result.stderr.splitlines()) == 1 and 'arm.m' in result.stderr
    assert 'Traceback' not in result.stderr


def test_urdf_prints_xml(capsys):
    """`urdf` prints a URDF robot with the two joints of the params file."""
    code, out, _ = run_main(['urdf', '--config', str(ARM_YAML)], capsys)
    assert code == 0
    root = ET.fromstring(out)
    assert root.tag == 'robot'
    assert [j.get('name') for j in root.findall('joint')] == ['joint1', 'joint2']
    for element in root.iter():
        for name, value in element.attrib.items():
            if name in ('xyz', 'value', 'ixx', 'iyy', 'izz', 'effort'):
                assert all(math.isfinite(float(v)) for v in value.split()), value


def test_urdf_joint_names_from_config(tmp_path, capsys):
    """`urdf` names the joints after the params file's joints parameter."""
    path = tmp_path / 'names.yaml'
    path.write_text('/**:\n  ros__parameters:\n    joints: [shoulder, elbow]\n')
    code, out, _ = run_main(['urdf', '--config', str(path)], capsys)
    assert code == 0
    assert [j.get('name') for j in ET.fromstring(out).findall('joint')] == ['shoulder', 'elbow']


def test_compare_json_runs_the_four_scenarios(tmp_path, capsys):
    """`compare --json` gives the source's four runs; CTC beats PD+G on the sine, PD+G the step."""
    code, out, err = run_main(['compare', '--json'], capsys)
    assert code == 0
    results = json.loads(out)
    assert list(results) == ['pd_step', 'pdg_step', 'pdg_sine', 'ctc_sine']
    for metrics in results.values():
        assert_metrics(metrics)
    assert max(results['ctc_sine']['max_abs_error']) <= 0.01
    assert 5 * max(results['ctc_sine']['max_abs_error']) <= max(
        results['pdg_sine']['max_abs_error'])
    assert max(results['pdg_step']['steady_state_error']) < 1e-6
    assert min(results['pd_step']['steady_state_error']) > 1e-3
    assert 'Traceback' not in err


def test_simulate_with_an_effect_on_the_plant_only(capsys):
    """--effect deadzone: PD+G keeps an error of about the dead-zone over Kp; ideal: none."""
    errors = {}
    for effect in ('ideal', 'deadzone'):
        code, out, _ = run_main(['simulate', '--controller', 'pdg', '--effect', effect,
                                 '--duration', '10', '--json'], capsys)
        assert code == 0
        errors[effect] = np.array(json.loads(out)['steady_state_error'])
    c = schema.defaults(declarations.CONTROLLER)
    Kp, _ = design.pd_gains(c.pd.zeta, c.pd.wn, c.pd.Jp, c.pd.B, c.pd.K)
    assert np.max(errors['ideal']) < 1e-9
    width = scenarios.EFFECTS['deadzone']['deadzone']
    assert np.allclose(errors['deadzone'], np.array(width) / Kp, rtol=0.1)


@pytest.mark.slow
def test_effects_prints_a_row_per_effect_and_law_and_plots(tmp_path, capsys):
    """`effects`: one table row per effect and law, and one figure per effect."""
    code, out, _ = run_main(['effects', '--duration', '1', '--plot-dir', str(tmp_path)], capsys)
    assert code == 0
    rows = [line.split(' | ') for line in out.splitlines() if line.startswith('| ')][2:]
    assert [(r[0].strip('| '), r[1]) for r in rows] == [
        (e, law) for e in scenarios.EFFECTS for law in scenarios.EFFECT_LAWS]
    for effect in scenarios.EFFECTS:
        assert (tmp_path / f'effect_{effect}.png').read_bytes().startswith(PNG_SIGNATURE)


JOINTS = ['joint1', 'joint2']


def reference_bag(path, t, q, q_d):
    """Write a bag of joint_states (q) and controller/reference (q_d), as the recorder does."""
    messages = []
    for tk, qk, qdk in zip(t, q, q_d):
        ns, zero = round(tk * 1e9), np.zeros(len(qk))
        messages += [('/joint_states', 'sensor_msgs/msg/JointState', ns,
                      bag_joint_state(ns, JOINTS, qk, zero, zero)),
                     ('/controller/reference', 'trajectory_msgs/msg/JointTrajectory', ns,
                      bag_trajectory(ns, JOINTS, [0.0], [qdk], [zero], [zero]))]
    write_bag(path, messages)


T = np.arange(3000) / 1000.0
HOLD = np.array([0.3, -0.2])


def held(offset=1e-16, wiggle=1e-4):
    """Give q of an arm holding HOLD: a first state off by `offset`, then a decaying wiggle."""
    q = HOLD + wiggle * (np.exp(-T) * np.sin(20 * T))[:, None] * np.ones(2)
    q[0] += offset
    return q


def second_order(size, zeta=0.5, wn=8.0):
    """Give a step of `size` from 0: the underdamped response and its overshoot (%)."""
    wd = wn * np.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * T) * (np.cos(wd * T) + zeta / np.sqrt(1 - zeta**2)
                                      * np.sin(wd * T))
    return size * y[:, None] * np.ones(2), 100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))


def run_of(q, q_d):
    zero = np.zeros_like(q)
    return simulate.Run(t=T, q=q, dq=zero, q_d=np.broadcast_to(q_d, q.shape), dq_d=zero,
                        tau_command=zero, tau=zero, tau_max=1.18)


def test_holding_position_has_no_overshoot_or_settling():
    """
    Give no settling time or overshoot for an arm holding its position.

    The 'step' is the first state's offset from the reference (1e-16 rad here), far below what
    an encoder resolves, so neither figure applies.
    """
    m = analysis.metrics(run_of(held(), HOLD))
    assert m['overshoot'] == [None, None] and m['settling_time'] == [None, None]
    assert m['min_step'] == pytest.approx([analysis.COUNT / analysis.BAND] * 2, rel=1e-12)
    assert m['max_abs_error'][0] == pytest.approx(1e-4 * np.max(np.exp(-T) * np.sin(20 * T)),
                                                  rel=1e-6)


@pytest.mark.parametrize('scale, applies', [(1.5, True), (0.5, False)])
def test_a_step_is_measured_from_min_step_on(scale, applies):
    """The same response scaled to 1.5 and 0.5 times min_step: measured, then not."""
    size = scale * analysis.COUNT / analysis.BAND
    q, overshoot = second_order(size)
    m = analysis.metrics(run_of(q, [size, size]))
    if applies:
        assert m['overshoot'] == pytest.approx([overshoot] * 2, abs=1e-3)
        assert all(0 < s < 3 for s in m['settling_time'])
    else:
        assert m['overshoot'] == [None, None] and m['settling_time'] == [None, None]


def test_a_step_lost_in_the_noise_is_not_measured():
    """
    Leave a 0.05 rad step under 1 mrad of noise unmeasured (a 2 % band of 1 mrad).

    min_step is then 200 sigma and the step too small; with 10 microrad of noise the encoder
    count decides and it is measured.
    """
    q, overshoot = second_order(0.05)
    noise = np.random.default_rng(1).normal(0.0, 1.0, q.shape)
    loud = analysis.metrics(run_of(q + 1e-3 * noise, [0.05, 0.05]))
    assert loud['overshoot'] == [None, None] and loud['settling_time'] == [None, None]
    assert loud['min_step'] == pytest.approx([0.2, 0.2], rel=0.1)
    quiet = analysis.metrics(run_of(q + 1e-5 * noise, [0.05, 0.05]))
    assert quiet['min_step'] == pytest.approx([analysis.COUNT / analysis.BAND] * 2, rel=1e-12)
    assert quiet['overshoot'] == pytest.approx([overshoot] * 2, abs=0.2)


def test_analyze_a_hold_prints_no_overshoot_and_states_min_step(tmp_path, capsys):
    """
    Print '-' for settling and overshoot in `analyze` of a bag that holds position.

    The threshold is under the table and in the JSON; --min-step sets it (and must be
    positive).
    """
    reference_bag(tmp_path / 'hold', T, held(), np.broadcast_to(HOLD, (len(T), 2)))
    code, out, err = run_main(['analyze', str(tmp_path / 'hold')], capsys)
    assert code == 0, err
    rows = {line.split('|')[0].strip(): line.split('|')[1:] for line in out.splitlines()}
    assert [c.strip() for c in rows['overshoot (%)']] == ['-', '-']
    assert [c.strip() for c in rows['2% settling (s)']] == ['-', '-']
    assert 'min_step' in out and 'hold q1 0.0048' in out
    code, out, _ = run_main(['analyze', str(tmp_path / 'hold'), '--json'], capsys)
    assert json.loads(out)['min_step'] == pytest.approx([analysis.COUNT / analysis.BAND] * 2)
    code, out, _ = run_main(['analyze', str(tmp_path / 'hold'), '--json', '--min-step', '1e-20'],
                            capsys)
    assert json.loads(out)['overshoot'][0] > 1e10        # the absurd figure, when asked for
    code, out, err = run_main(['analyze', str(tmp_path / 'hold'), '--min-step', '0'], capsys)
    assert code == 2 and err.count('\n') == 1 and 'smallest step' in err


def test_switch_prints_a_row_per_switch_as_its_json_gives_them(capsys):
    """The table of `arm-control switch` holds each row of its --json output."""
    argv = ['switch', '--at', '0.2', '--after', '0.2']
    code, out, _ = run_main(argv + ['--json'], capsys)
    rows = json.loads(out)
    assert code == 0 and rows and any(r['bumpless'] for r in rows)
    code, out, _ = run_main(argv, capsys)
    assert code == 0
    lines = [line for line in out.splitlines() if line.startswith('| ') and '---' not in line]
    assert [line.split(' | ')[:3] for line in lines[1:]] == [
        [f'| {r["old"]}', r['new'], 'yes' if r['bumpless'] else 'no'] for r in rows]


def test_a_reader_that_goes_early_ends_the_command_quietly():
    """`arm-control simulate --json | head` when head has gone: exit 1, no traceback."""
    exe = Path(sys.executable).with_name('arm-control')
    proc = subprocess.Popen([str(exe), 'simulate', '--duration', '0.5', '--json'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()     # the reader goes before the command writes
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 1 and err == '', err


def test_ctrl_c_ends_the_command_with_130_and_one_line(colcon_install):
    """
    Ctrl-C ends `arm-control` with 130 and one line on stderr, as a command line does.

    As `ros2 run` starts it, during its start-up and while it simulates; the venv's own
    executable while it simulates. In parallel, so the run is short.
    """
    import signal
    import time
    wrapper = str(colcon_install / 'lib' / 'arm_control' / 'arm-control')
    cases = [(wrapper, 0.05), (wrapper, 0.5), (wrapper, 3.0), (executable(), 3.0)]
    procs = [(subprocess.Popen([exe, 'simulate', '--duration', '3600', '--json'], text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE),
              time.monotonic() + delay) for exe, delay in cases]
    try:
        for p, due in procs:
            signal_once_held(p, signal.SIGINT, due)
        outputs = [p.communicate(timeout=60) for p, _ in procs]
    finally:
        for p, _ in procs:
            if p.poll() is None:
                p.kill()
    for case, (p, _), (out, err) in zip(cases, procs, outputs):
        assert (p.returncode, out, err) == (130, '', 'arm-control: interrupted\n'), case


@pytest.mark.parametrize('terminal', [True, False])
def test_simulate_shows_its_progress_on_a_terminal_and_erases_it_at_the_end(
        capsys, monkeypatch, terminal):
    """On a terminal, stderr's last line says how far the run has got; elsewhere nothing."""
    from arm_control.cli import progress

    class Stderr(io.StringIO):
        def isatty(self):
            return terminal
    err = Stderr()
    monkeypatch.setattr(progress, 'AFTER', 0.0)
    monkeypatch.setattr(progress, 'EVERY', 0.0)
    monkeypatch.setattr(sys, 'stderr', err)
    code, out, _ = run_main(['simulate', '--duration', '2.5', '--json'], capsys)
    assert code == 0 and 'rms_error' in json.loads(out)
    line = r'\rsimulate: (\d\.\d) / 2\.5 s simulated \(\d+ s\)\x1b\[K'
    if terminal:        # every 1000 steps of 1 ms, then erased
        assert re.fullmatch(f'({line})+\r\x1b\\[K', err.getvalue()), err.getvalue()
        assert re.findall(line, err.getvalue()) == ['0.0', '1.0', '2.0']
    else:
        assert err.getvalue() == ''


def test_a_run_too_long_for_the_memory_is_refused_in_one_line(capsys):
    """
    `simulate --duration 1e12`: exit 2 naming the memory, no traceback.

    Its 10^15 steps need 16 PB an array, beyond any address space: no overcommit lets it by.
    """
    code, out, err = run_main(['simulate', '--duration', '1e12'], capsys)
    assert code == 2 and out == ''
    assert err.startswith('arm-control: error: out of memory: ') and len(err.splitlines()) == 1


@pytest.mark.parametrize('argv, says', [
    (['simulate', '--rate', '1e9', '--duration', '1'], 'rate_hz: 1000000000.0 is above'),
    (['simulate', '--rate', '0.5'], 'rate_hz: 0.5 is below'),
    (['tune', 'wn', '--step', '0'], '--step 0.0'),
    (['tune', 'wn', '--step', '-1'], '--step -1.0'),
    (['tune', 'wn', '--from', '5', '--to', '1'], '--from 5.0 --to 1.0'),
    (['tune', 'wn', '--to', '1e7'], '100000000 values, more than the 100000'),
    (['switch', '--at', '-5'], '--at -5.0'), (['switch', '--after', '0'], '--after 0.0')])
def test_a_rate_or_sweep_out_of_range_is_refused_in_one_line(capsys, argv, says):
    """--rate within rate_hz's range (it ran 10^9 steps), a sweep with steps forward."""
    code, out, err = run_main(argv, capsys)
    assert code == 2 and says in err and len(err.splitlines()) == 1, err


def number_options():
    """Every (subcommand, option) of the parser that takes numbers."""
    from arm_control.cli.command_line import parser
    subparsers, = [a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return [(name, action.option_strings[0]) for name, sub in subparsers.choices.items()
            for action in sub._actions if action.option_strings and action.type is not None
            and action.type not in (str,)]


def test_the_walk_of_the_parser_finds_its_number_options():
    """The options of the test below: one per joint, or one number, of each subcommand."""
    found = number_options()
    for option in [('switch', '--at'), ('simulate', '--initial-velocity'), ('tune', '--from'),
                   ('effects', '--duration'), ('analyze', '--min-step')]:
        assert option in found, found


@pytest.mark.parametrize('command, option', number_options())
@pytest.mark.parametrize('value', ['nan', '-inf', '1e999'])
def test_a_number_that_is_not_finite_is_refused_naming_its_option(capsys, command, option,
                                                                  value):
    """`switch --at nan` ended in numpy's "cannot convert float NaN to integer"; any option."""
    argv = [command, 'wn'] if command == 'tune' else [command]
    code, out, err = run_main(argv + [f'{option}={value}'], capsys)
    assert code == 2 and out == ''
    assert err == (f"arm-control {command}: error: argument {option}: not a finite number: "
                   f"'{value}'\n"), err


def whole_options():
    """Every (subcommand, option) of the parser that takes a whole number."""
    from arm_control.cli.command_line import parser, whole
    subparsers, = [a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return [(name, action.option_strings[0]) for name, sub in subparsers.choices.items()
            for action in sub._actions if action.option_strings and action.type is whole]


@pytest.mark.parametrize('command, option', whole_options())
def test_a_negative_count_or_seed_is_refused_naming_its_option(capsys, command, option):
    """`robustness --seed -1` ended in numpy's "expected non-negative integer", unnamed."""
    assert ('robustness', '--seed') in whole_options()
    code, out, err = run_main([command, f'{option}=-1'], capsys)
    assert code == 2 and out == ''
    assert err == (f"arm-control {command}: error: argument {option}: not a whole number >= 0: "
                   f"'-1'\n"), err


def test_a_trajectory_file_is_followed_without_naming_the_reference(capsys):
    """--trajectory alone follows the file (it was ignored for the default step)."""
    path = str(Path(__file__).parents[2] / 'arm_control' / 'robots' / 'ur5_like_poses.yaml')
    code, out, _ = run_main(['simulate', '--robot', 'ur5_like', '--trajectory', path,
                             '--duration', '0.5'], capsys)
    assert code == 0 and 'pd trajectory q6' in out
    code, out, _ = run_main(['simulate', '--robot', 'ur5_like', '--trajectory', path,
                             '--reference', 'sine', '--duration', '0.5'], capsys)
    assert code == 0 and 'pd sine q6' in out       # named: the file is only trajectory.file


def test_tune_runs_of_zero_seconds_are_refused_not_taken_for_the_default(capsys):
    """`tune ki --duration 0` ran the default 30 s runs."""
    code, _, err = run_main(['tune', 'ki', '--duration', '0'], capsys)
    assert code == 2 and 'duration=0.0' in err


def test_tune_wn_runs_on_the_plant_with_the_model_errors_given(capsys):
    """`tune wn --payload 0.5` was the sweep without it: the options applied to `tune ki` only."""
    sweep = ['tune', 'wn', '--from', '11', '--to', '12', '--step', '0.5']
    code, out, _ = run_main(sweep, capsys)
    assert code == 0 and 'chosen pd.wn = 11.5' in out
    code, out, err = run_main(sweep + ['--payload', '0.5'], capsys)
    assert code == 2 and 'no wn in 11 .. 12 settles' in err, (out, err)

"""`arm-control demo`: the section 7 runs over ROS, recorded, analysed and reported."""

import dataclasses
import os
import re
import time

import pytest

from arm_control import robots
from arm_control.studies import analysis, identify_loop, offline, scenarios
from arm_control.bags import bag_reader
from arm_control.cli import command_line, commands
from conftest import new_domain_id


@pytest.mark.slow
def test_demo_records_every_run_and_reports_figures_that_match_simulate(tmp_path, monkeypatch,
                                                                        capfd):
    """Short runs: a bag and a plot each, report.md, offline agreement; the loop."""
    short = tuple(dataclasses.replace(s, duration=0.6 if 'step' in s.name else 1.5,
                                      metrics_from=0.3) for s in scenarios.SECTION_7)
    six = tuple(dataclasses.replace(s, duration=0.6, metrics_from=0.3)
                for s in scenarios.SIX_DOF)
    monkeypatch.setattr(scenarios, 'SECTION_7', short)
    monkeypatch.setattr(scenarios, 'SIX_DOF', six)
    monkeypatch.setattr(identify_loop, 'DEMO', dataclasses.replace(
        identify_loop.DEMO, duration=0.5, settle=0.5, iterations=1))
    monkeypatch.setenv('ARM_CONTROL_DEMO_DOMAIN', str(new_domain_id()))
    assert command_line.main(['demo', '--out', str(tmp_path)]) == 0
    out, err = capfd.readouterr()
    assert '100 %' in err                                    # progress was shown
    run_dir, = tmp_path.iterdir()
    report = (run_dir / 'report.md').read_text()
    bases = {robots.SOURCE: commands.load_all(None),
             'ur5_like': commands.load_all(None, 'ur5_like')}
    for s in short + six:
        params = scenarios.parameters(s, *bases[s.robot])
        run = bag_reader.read_run(run_dir / s.name, params[0].arm.tau_max, params[1].joints)
        assert len(run.t) >= s.duration * 1000 - 1
        assert (run_dir / f'{s.name}.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
        assert f'| {s.name} | q1 |' in report
        same = offline.run(*params, duration=len(run.t) / 1000)
        got, want = (analysis.metrics(r, s.metrics_from)['max_abs_error'] for r in (run, same))
        assert max(abs(a - b) for a, b in zip(got, want)) < 1e-9
    gap = float(re.search(r'scenarios: ([0-9.e+-]+) rad', report).group(1))
    assert gap < 1e-9
    assert (run_dir / 'pdg_vs_ctc.png').exists() and 'times smaller' in report
    assert 'ctc_sine q2' in out                              # the table on stdout

    # the loop: excited and tracked again over ROS, identified from the bag in between
    for name in ('loop_fit', 'loop_identified', 'loop_true'):
        assert (run_dir / name / 'metadata.yaml').exists()
    assert (run_dir / 'identified.urdf').exists() and (run_dir / 'loop_tracking.png').exists()
    rms = {m: [float(x) for x in re.search(rf'\| {identify_loop.LABELS[m]} \| (.*) \|',
                                           report).group(1).split(' | ')]
           for m in identify_loop.MODELS}
    assert len(rms['nominal']) == 2
    assert all(a > 5 * b for a, b in zip(rms['nominal'], rms['identified']))
    assert max(rms['identified']) < 1.5 * max(rms['true'])
    gain = float(re.search(r'Nominal over identified \(worst joint\): ([0-9.e+]+)',
                           report).group(1))
    assert gain == pytest.approx(max(rms['nominal']) / max(rms['identified']), rel=0.01)
    assert 'nominal / identified (worst joint)' in out

    plots = tmp_path / 'plots'
    assert command_line.main(['analyze', str(run_dir / 'pdg_sine'), str(run_dir / 'ctc_sine'),
                              '--plot-dir', str(plots)]) == 0
    assert sorted(os.listdir(plots)) == ['ctc_sine.png', 'pdg_sine.png', 'runs.png']
    assert 'pdg_sine q1' in capfd.readouterr().out


def test_a_run_slower_than_its_timeout_in_all_finishes_while_it_steps(tmp_path, monkeypatch):
    """
    A loaded machine makes a lockstep run longer, never a failure: only a stalled loop times out.

    The plant is slowed to 4 ms of wall time a step, so that 1 s of the run takes over 4 s of
    wall time against a timeout of 3 s; it fails only if no step comes for 3 s.
    """
    from arm_control.nodes import demo, plant as plant_node
    step = plant_node.PlantNode.on_command

    def slow(self, msg):
        time.sleep(0.004)
        return step(self, msg)
    monkeypatch.setattr(plant_node.PlantNode, 'on_command', slow)
    monkeypatch.setenv('ARM_CONTROL_DEMO_DOMAIN', str(new_domain_id()))
    s = dataclasses.replace(next(s for s in scenarios.SECTION_7 if s.name == 'pd_step'),
                            duration=1.0)
    params = scenarios.parameters(s, *commands.load_all(None))
    start = time.monotonic()
    path = demo.run_scenario(s, *params, tmp_path, timeout=3.0)
    assert time.monotonic() - start > 4.0                   # longer than the timeout in all
    run = bag_reader.read_run(path, params[0].arm.tau_max, params[1].joints)
    assert len(run.t) >= 999

"""
Run the subcommands of `arm-control` that study the laws: demo, tune, switch, effects.

`command_line` parses the command line and calls one of these functions with the options; the
parameters load as `commands` loads them.
"""

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ..studies import (analysis, cluster, offline, plots, report, robustness as study,
                       robustness_report, scenarios, uncertainty)
from ..params import declarations
from ..configure import arms, validation
from .. import robots
from .commands import load_all, mismatch, read_all, validate_all


def _over_ros():
    """
    Build a function that runs a scenario over ROS in this process and reads its bag back.

    The function, run(scenario, params, out, realtime=False), records to out/<name> and
    returns the bag's `simulate.Run`. `nodes.demo.run_scenario` is the nodes' in-process entry
    point: reference, controller, recorder and plant on one executor (a process each would run
    the lockstep loop several times slower). From here on a Ctrl-C waits for the bag write in
    progress.
    """
    from ..bags import bag_reader, bag_writer
    from ..nodes.demo import run_scenario
    bag_writer.hold_sigint()       # before rclpy.init, whose handler then calls this one

    def run(scenario, params, out, realtime=False):
        path = run_scenario(scenario, *params, out, realtime=realtime)
        return bag_reader.read_run(path, params[0].arm.tau_max, params[1].joints)
    return run


def demo(args):
    """
    Run the source's section 7 over ROS, PD+G against CTC on the 6-DOF arm, the identified loop.

    Each run is recorded under args.out/<timestamp>, its bag analysed against the same run
    offline, and a report written there (`report.demo`). Last, the loop closed on an identified
    arm (`identify_loop.DEMO`), its runs over ROS in lockstep whatever args.realtime says
    (identification wants evenly spaced states).

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control demo` (`command_line.parser`).

    """
    over_ros = _over_ros()
    bases = {robots.SOURCE: load_all(args.config), 'ur5_like': load_all(None, 'ur5_like')}
    out = Path(args.out) / time.strftime('%Y%m%d_%H%M%S')
    print(f'recording to {out}', file=sys.stderr)
    results, offline_results, runs = {}, {}, {}
    for s in scenarios.SECTION_7 + scenarios.SIX_DOF:
        params = scenarios.parameters(s, *bases[s.robot])
        runs[s.name] = over_ros(s, params, out, args.realtime)
        results[s.name] = analysis.metrics(runs[s.name], s.metrics_from)
        same = offline.run(*params, duration=len(runs[s.name].t) / params[0].rate_hz)
        offline_results[s.name] = analysis.metrics(same, s.metrics_from)
        figures = f'the source\'s {s.figures}' if s.robot == robots.SOURCE else s.robot
        plots.plot({s.name: runs[s.name]}, out / f'{s.name}.png',
                   title=f'{s.name} over ROS: {figures}')
    plots.plot({k: runs[k] for k in ('pdg_sine', 'ctc_sine')}, out / 'pdg_vs_ctc.png',
               title='PD+G against CTC, q_d = sin t (the source\'s section 7.3)')
    six = [s.name for s in scenarios.SIX_DOF]
    plots.plot({k: runs[k] for k in six}, out / 'ur5_like_pdg_vs_ctc.png',
               title='PD+G against CTC on ur5_like, through three poses and back')
    loop = _identified_loop(over_ros, args.config, out)
    (out / 'report.md').write_text(report.demo(
        out.name, args.realtime, results, report.largest_gap(results, offline_results),
        params[1].joints, loop))
    print(analysis.table({k: v for k, v in results.items() if k not in six}))
    print()
    print(analysis.table({k: results[k] for k in six}))
    print()
    print(loop.text())
    print(f'\nreport: {out / "report.md"}')


def _identified_loop(over_ros, config, out):
    """
    Run the demo's identified loop (`identify_loop.DEMO`) over ROS in lockstep, into `out`.

    Its figure is out/loop_tracking.png.
    """
    from ..studies import identify_loop
    case = identify_loop.DEMO

    def record(name, params, duration):
        scenario = scenarios.Scenario(name, 'ctc', 'trajectory', duration, robot=case.robot)
        return over_ros(scenario, params, out), out / name

    print(f'the loop on an identified arm: {case.robot} carrying {case.payload:g} kg',
          file=sys.stderr)
    loop = identify_loop.study(case, read_all(config, case.robot), out, record,
                               progress=lambda text: print(f'  {text}', file=sys.stderr))
    loop.plot(out / 'loop_tracking.png')
    return loop


def tune(args):
    """
    Tune wn (section 7.2) or the CTC Ki (section 7.3) by the source's rule, on a batch.

    Prints the sweep's table and the chosen value; optionally plots the sweep and writes the
    value as a params file.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control tune` (`command_line.parser`).

    """
    from ..studies.tune import sweep_ki, sweep_wn
    plant_p, ctrl_p, ref_p = read_all(args.config, args.robot)
    given = not (args.payload is None and args.coulomb is None and args.mass_scale is None
                 and args.effect in (None, 'ideal'))
    if args.what == 'ki' and not given:
        args.payload = 0.05     # an integrator needs a model error to act on
    if args.what == 'ki' or given:      # wn: on the plant as the config has it, unless given
        plant_p = mismatch(plant_p, args)
    plant_p, ctrl_p, ref_p = validate_all(plant_p, ctrl_p, ref_p)
    n = len(ctrl_p.joints)
    if not (args.step > 0 and args.start <= args.stop):
        raise ValueError(f'need --from <= --to and --step > 0, got --from {args.start} '
                         f'--to {args.stop} --step {args.step}')
    count = math.floor((args.stop - args.start) / args.step + 0.5) + 1
    if count > uncertainty.MAX_SAMPLES:     # one scenario a value, as a robustness study's
        raise ValueError(f'--from {args.start} --to {args.stop} --step {args.step}: {count} '
                         f'values, more than the {uncertainty.MAX_SAMPLES} a sweep may have')
    values = np.arange(args.start, args.stop + args.step / 2, args.step)
    batched = arms.arm_of(plant_p).closed_form and arms.arm_of(ctrl_p).closed_form
    how = 'in one batch' if batched else 'one after the other'
    print(f'simulating {len(values)} candidates {how} ...', file=sys.stderr)
    if args.what == 'wn':
        sweep = sweep_wn(plant_p, ctrl_p, ref_p, values, args.settle, args.max_saturation,
                         args.duration, args.controller)
        limits = {'settling (s)': args.settle, 'saturated': args.max_saturation}
        key, tree = 'pd.wn', {'pd': {'wn': [sweep.value] * n}}
    else:
        sweep = sweep_ki(plant_p, ctrl_p, ref_p, values, args.duration, args.reference)
        limits = None
        key, tree = 'ctc.ki', {'ctc': {'ki': [sweep.value] * n}}
    print(sweep.table())
    print(f'\nchosen {key} = {sweep.value:.4g}')
    if args.what == 'ki' and sweep.chosen == len(values) - 1:
        print('the steady-state error still fell at the last value: raise --to', file=sys.stderr)
    if args.plot:
        sweep.plot(args.plot, limits)
    if args.write:
        import yaml
        Path(args.write).write_text(
            f'# arm-control tune {args.what}: {key} = {sweep.value:.6g}; give it after arm.yaml:\n'
            f'#   --ros-args --params-file config/arm.yaml --params-file {args.write}\n' +
            yaml.safe_dump({'controller': {'ros__parameters': tree}}, default_flow_style=None))


LAST = 0.25   # effects: the window of the residual figures, long enough for a slow limit cycle


def switch(args):
    """
    Print every switch of law on the sine run, without and with bumpless transfer.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control switch` (`command_line.parser`).

    """
    from ..studies import switching
    plant_p, ctrl_p, ref_p = load_all(args.config, args.robot)
    rows = switching.compare(plant_p, ctrl_p, ref_p.replace({'kind': 'sine'}), args.at, args.after,
                             progress=lambda what: print(f'simulating {what} ...',
                                                         file=sys.stderr))
    print(json.dumps(rows) if args.json else report.switch(rows, args.at, args.after))


def effects(args):
    """
    Print each plant effect under PD+G, PID and CTC: residual error and limit cycle.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control effects` (`command_line.parser`).

    """
    out = Path(args.out) / time.strftime('effects_%Y%m%d_%H%M%S') if args.ros else None
    over_ros = _over_ros() if args.ros else None
    rows, runs = [], {}
    for effect, label, s, params in scenarios.effect_runs(*load_all(args.config), args.duration,
                                                          args.tune_ki):
        print(f'simulating {s.name} ...', file=sys.stderr)
        run = runs[s.name] = offline.run(*params, duration=s.duration)
        row = [effect, label, *analysis.residual(run.e, LAST)]
        if args.ros:
            row += analysis.residual(over_ros(s, params, out).e, LAST)
        rows.append(row)
    print(report.effects(rows, args.duration, LAST, args.ros))
    if args.plot_dir:
        Path(args.plot_dir).mkdir(parents=True, exist_ok=True)
        for effect in scenarios.EFFECTS:
            seconds = LAST * args.duration
            tail = {law: runs[f'{effect}_{law}'].last(seconds) for law in scenarios.EFFECT_LAWS}
            plots.plot(tail, Path(args.plot_dir) / f'effect_{effect}.png',
                       title=f'{effect}: the last {seconds:g} s of a step to the upright')


def robustness(args):
    """
    Run a Monte-Carlo robustness study and print (or write) its report.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control robustness` (`command_line.parser`).

    """
    kind = args.reference or ('trajectory' if args.trajectory else 'step')
    if args.chunk is not None and args.chunk < 1:
        raise ValueError(f'--chunk: need at least 1 scenario per batch, got {args.chunk}')
    plant_p, ctrl_p, ref_p = read_all(args.config, args.robot)
    plant = validation.build(declarations.PLANT, plant_p).p
    n = len(plant.joints)
    if not round(args.duration * plant.rate_hz) >= 1:
        raise ValueError(f'--duration: {args.duration} s is less than one control step at '
                         f'{plant.rate_hz:g} Hz')
    distributions = uncertainty.Study.read(args.distributions, n)
    if args.distributions is None:
        print('robustness: no --distributions: every scenario is the nominal plant (see '
              'config/robustness.yaml for a file)', file=sys.stderr)
    draws = distributions.sample(plant, args.samples, args.seed)
    controller = validation.build(declarations.CONTROLLER, ctrl_p.replace(
        {'type': args.controller, **distributions.controller_changes(n)}))
    reference = validation.build(declarations.REFERENCE, ref_p.replace(
        {'kind': kind, **({'trajectory.file': args.trajectory} if args.trajectory else {})}))
    options = ['--controller', args.controller, '--reference', kind,
               '--duration', repr(args.duration)]
    for name in ('robot', 'config', 'trajectory'):
        if getattr(args, name):
            options += [f'--{name}', getattr(args, name)]
    plants = [plant.replace(draws.of(i)) for i in range(draws.count)]
    chunk = args.chunk or study.default_chunk(round(args.duration * plant.rate_hz), n)
    if args.report:     # once the input is checked, and before the study: not lost to a path
        Path(args.report).mkdir(parents=True, exist_ok=True)
    if args.scheduler:
        scores, again = cluster.run_chunks(args.scheduler, plants, controller, reference,
                                           args.duration, chunk, study.stderr_progress())
        print(f'robustness: {math.ceil(len(plants) / chunk)} chunks on {args.scheduler}, '
              f'{again} run again (a worker lost, or a chunk that raised)', file=sys.stderr)
    else:
        scores = study.run_chunks(plants, controller, reference, args.duration, chunk,
                                  study.stderr_progress())
    c = controller.p.constraints
    header = {'robot': plant.robot, 'controller': args.controller, 'reference': kind,
              'samples': draws.count, 'seed': args.seed, 'duration': args.duration,
              'rate_hz': plant.rate_hz, 'distributions': args.distributions,
              'tolerances': {'trajectory': c.trajectory, 'goal': c.goal,
                             'stopped_velocity_tolerance': c.stopped_velocity_tolerance,
                             'goal_time': c.goal_time}}
    result = study.summary(scores, draws, options, header)
    if args.report:
        robustness_report.write(result, scores, args.report)
    if args.json:
        print(json.dumps(result))
        return
    low, high = result['pass_rate_ci95']
    print(f"pass rate {result['pass_rate']:.1%} ({result['passed']}/{draws.count}, 95 % "
          f"interval {low:.1%} to {high:.1%}); failures: " + ', '.join(
              f'{k} {v}' for k, v in result['failures'].items()))
    m = result['metrics']['max_abs_error']
    if m:
        print(f"max |e| (rad): p50 {m['p50']:.4g}, p95 {m['p95']:.4g}, max {m['max']:.4g}")
    top = [s for s in result['sensitivity'] if s['ks_distance'] is not None][:3]
    if top:
        print('failures depend most on: ' + ', '.join(
            f"{s['component']} (KS {s['ks_distance']:.2f}, at {s['failures_lean']} values)"
            for s in top))
    worst = result['worst'][0]
    print(f"worst scenario {worst['index']} ({worst['failure'] or 'passed'}):\n  "
          f"{worst['command']}")
    if args.report:
        print(f'report: {Path(args.report) / "report.md"}')

"""
The `arm-control` command: simulate, compare, demo, analyze, tune, effects, switch, urdf.

Bad input (config, options) ends with one line naming the problem and exit code 2.
"""

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from . import analysis, arms, param_schema, param_table, param_values, plants, robots, scenarios


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f'{self.prog}: error: {message}\n')


def _per_joint(name):
    """An option of one value per joint of the arm (its length is checked with the arm's)."""
    return dict(nargs='+', type=float, metavar=name)


def _load_all(path, robot=None):
    """The plant, controller and reference parameters of a params file (or the defaults), on
    the arm `robot` if given (a shipped arm or a URDF file, for every node)."""
    given = {} if robot is None else {'robot': robot}
    specs = (param_table.PLANT, param_table.CONTROLLER, param_table.REFERENCE)
    if path is None:
        return tuple(param_values.validate(s, param_values.complete(s, given)) for s in specs)
    return tuple(param_values.load(path, node, given)
                 for node in ('plant', 'controller', 'reference'))


def _given(options):
    """{parameter: value} of the (parameter, option value) pairs whose option was given."""
    return {name: value for name, value in options if value is not None}


def _mismatch(plant_p, args):
    """`plant_p` with the plant-only values the controller's model does not know (--payload,
    --coulomb, --mass-scale, --effect), checked."""
    given = _given((('arm.payload', args.payload), ('arm.fc', args.coulomb),
                    ('arm.mass_scale', args.mass_scale)))
    return param_values.validate(param_table.PLANT, plant_p.replace(
        {**scenarios.effect(args.effect or 'ideal', len(plant_p.joints)), **given}))


def _mismatch_options(p):
    p.add_argument('--payload', type=float, metavar='KG',
                   help="point mass at the last link's tip, on the plant only (a model error)")
    p.add_argument('--coulomb', **_per_joint('FC'),
                   help='Coulomb friction (N m) of the plant only, one per joint')
    p.add_argument('--mass-scale', type=float, metavar='F',
                   help="the plant's link masses and inertias times F (the controller's model "
                        "keeps the arm's)")
    p.add_argument('--effect', choices=list(scenarios.EFFECTS),
                   help='a non-ideal plant of `arm-control effects` (plant only)')


def _print_metrics(results, as_json):
    if as_json:
        print(json.dumps(results if len(results) > 1 else next(iter(results.values()))))
    else:
        print(analysis.table(results))


def cmd_simulate(args):
    plant_p, ctrl_p, ref_p = _load_all(args.config, args.robot)
    ctrl_p = ctrl_p.replace({'type': args.controller or ctrl_p.type})
    plant_p = _mismatch(plant_p.replace(_given((('initial_position', args.initial_position),
                                                ('initial_velocity', args.initial_velocity)))),
                        args)
    param_values.validate(param_table.CONTROLLER, ctrl_p)
    ref_p = param_values.validate(param_table.REFERENCE, ref_p.replace(
        {'kind': args.reference, **_given((('step.target', args.step_target),
                                           ('trajectory.file', args.trajectory)))}))
    run = scenarios.run_offline(plant_p, ctrl_p, ref_p, args.rate, args.duration)
    name = f'{ctrl_p.type} {args.reference}'
    _print_metrics({name: analysis.metrics(run, args.metrics_from)}, args.json)
    if args.csv:
        n = run.q.shape[1]
        head = ','.join(['t'] + [f'{x}{j + 1}' for x in ('q', 'dq', 'qd', 'tau')
                                 for j in range(n)])
        np.savetxt(args.csv, np.column_stack([run.t, run.q, run.dq, run.q_d, run.tau]),
                   delimiter=',', header=head, comments='', fmt='%.17g')
    if args.plot:
        analysis.plot({name: run}, args.plot, title=name)


def cmd_compare(args):
    """The source's section 7 offline: the four runs, their metrics and plots."""
    base = _load_all(args.config)
    results, runs = {}, {}
    for s in scenarios.SECTION_7:
        print(f'simulating {s.name} ({s.duration:g} s, {s.figures}) ...', file=sys.stderr)
        run = scenarios.run_offline(*scenarios.parameters(s, *base), duration=s.duration)
        runs[s.name], results[s.name] = run, analysis.metrics(run, s.metrics_from)
        if args.plot_dir:
            Path(args.plot_dir).mkdir(parents=True, exist_ok=True)
            analysis.plot({s.name: run}, Path(args.plot_dir) / f'{s.name}.png',
                          title=f'{s.name}: the source\'s {s.figures}')
    _print_metrics(results, args.json)
    if not args.json:
        pdg, ctc = (max(results[k]['max_abs_error']) for k in ('pdg_sine', 'ctc_sine'))
        print(f'\nsine tracking after 2 s: max |e| PD+G {pdg:.4f} rad, CTC {ctc:.2e} rad '
              f'({pdg / ctc:.0f} times smaller; the source: 0.05 against 0.01 rad)')
    if args.plot_dir:
        analysis.plot({k: runs[k] for k in ('pdg_sine', 'ctc_sine')},
                      Path(args.plot_dir) / 'pdg_vs_ctc.png',
                      title='PD+G against CTC, q_d = sin t')


def _metrics_markdown(results):
    keys = list(analysis.METRICS)
    head = '| run | joint | ' + ' | '.join(
        f'{h} ({u})'.replace('|', '\\|') for h, u in analysis.METRICS.values()) + ' |'
    lines = [head, '|' + ' --- |' * (len(keys) + 2)]
    for name, m in results.items():
        for j in range(len(m[keys[0]])):
            lines.append(f'| {name} | q{j + 1} | ' + ' | '.join(
                analysis._fmt(m[k][j]) for k in keys) + ' |')
    return '\n'.join(lines)


def cmd_analyze(args):
    """Metrics and plots of recorded runs, several side by side."""
    from . import bag       # imported here, as the other commands' own needs: rosbags is slow
    plant_p, ctrl_p, _ = _load_all(args.config, args.robot)
    for path in args.bags if args.reindex else ():
        if bag.unfinished(path):
            count, dropped = bag.reindex(path)
            print(f'reindexed {path}: {count} messages' + (
                f', {dropped} bytes of an unfinished chunk dropped' if dropped else ''),
                file=sys.stderr)
    runs = {Path(b).name: bag.read_run(b, plant_p.arm.tau_max, ctrl_p.joints,
                                       ctrl_p.max_stamp_jump) for b in args.bags}
    results = {k: analysis.metrics(r, args.metrics_from, args.min_step) for k, r in runs.items()}
    _print_metrics(results, args.json)
    if not args.json:
        floors = ', '.join(f'{name} q{j + 1} {v:.2g}' for name, m in results.items()
                           for j, v in enumerate(m['min_step']))
        print(f'\nsettling, overshoot: "-" unless the reference is one value over the run, a '
              f'step of at least\nmin_step (rad): {floors}')
    if args.plot_dir:
        Path(args.plot_dir).mkdir(parents=True, exist_ok=True)
        for name, run in runs.items():
            analysis.plot({name: run}, Path(args.plot_dir) / f'{name}.png', title=name)
        if len(runs) > 1:
            analysis.plot(runs, Path(args.plot_dir) / 'runs.png', title=' vs '.join(runs))


def cmd_demo(args):
    """
    The source's section 7 over ROS, then PD+G against CTC on the 6-DOF arm: record each run,
    analyse the bags, write a report.
    """
    from . import bag
    from .nodes import demo
    bag.hold_sigint()       # a Ctrl-C waits for the bag write in progress (before rclpy.init)
    bases = {robots.SOURCE: _load_all(args.config), 'ur5_like': _load_all(None, 'ur5_like')}
    out = Path(args.out) / time.strftime('%Y%m%d_%H%M%S')
    print(f'recording to {out}', file=sys.stderr)
    results, offline, runs = {}, {}, {}
    for s in scenarios.SECTION_7 + scenarios.SIX_DOF:
        params = scenarios.parameters(s, *bases[s.robot])
        path = demo.run_scenario(s, *params, out, realtime=args.realtime)
        runs[s.name] = bag.read_run(path, params[0].arm.tau_max, params[1].joints)
        results[s.name] = analysis.metrics(runs[s.name], s.metrics_from)
        same = scenarios.run_offline(*params, duration=len(runs[s.name].t) / params[0].rate_hz)
        offline[s.name] = analysis.metrics(same, s.metrics_from)
        figures = f'the source\'s {s.figures}' if s.robot == robots.SOURCE else s.robot
        analysis.plot({s.name: runs[s.name]}, out / f'{s.name}.png',
                      title=f'{s.name} over ROS: {figures}')
    analysis.plot({k: runs[k] for k in ('pdg_sine', 'ctc_sine')}, out / 'pdg_vs_ctc.png',
                  title='PD+G against CTC, q_d = sin t (the source\'s section 7.3)')
    six = [s.name for s in scenarios.SIX_DOF]
    analysis.plot({k: runs[k] for k in six}, out / 'ur5_like_pdg_vs_ctc.png',
                  title='PD+G against CTC on ur5_like, through three poses and back')
    gap = max(abs(a - b) for name in results for key in ('max_abs_error', 'rms_error')
              for a, b in zip(results[name][key], offline[name][key]))
    pdg, ctc = (max(results[k]['max_abs_error']) for k in ('pdg_sine', 'ctc_sine'))
    source = {k: v for k, v in results.items() if k not in six}
    arm6 = {k: results[k] for k in six}
    report = [f'# arm_control demo, {out.name}', '',
              f'{"Realtime" if args.realtime else "Lockstep"} runs over ROS, one bag each '
              f'in this directory (`arm-control analyze {out}/<run>`).', '',
              _metrics_markdown(source), '',
              f'Largest difference in max |e| or RMS e from `arm-control simulate` of the same '
              f'scenarios: {gap:.3g} rad (the 6-DOF arm\'s below included).', '']
    for s in scenarios.SECTION_7:
        report += [f'## {s.name} ({s.figures})', '', f'![{s.name}]({s.name}.png)', '']
    report += ['## PD+G against CTC (section 7.3)', '',
               f'Sine tracking after 2 s: max |e| {pdg:.4f} rad with PD+G, {ctc:.2e} rad with '
               f'CTC, {pdg / ctc:.0f} times smaller (the source: about 0.05 against 0.01 rad).',
               '', '![PD+G against CTC](pdg_vs_ctc.png)', '']
    ratio = [a / b for a, b in zip(*(arm6[k]['max_abs_error'] for k in six))]
    report += ['## The 6-DOF arm (ur5_like): PD+G against CTC', '',
               f'From home through three poses and back (`{scenarios.SIX_DOF[0].trajectory}`, '
               f'2 s a quintic move), {scenarios.SIX_DOF[0].duration:g} s; q1 to q6 are '
               f'{", ".join(params[1].joints)}.', '', _metrics_markdown(arm6), '',
               f'CTC\'s max |e| is {min(ratio):.0f} to {max(ratio):.0f} times smaller than '
               f'PD+G\'s, joint by joint.', '']
    for name in six:
        report += [f'### {name}', '', f'![{name}]({name}.png)', '']
    report += ['![PD+G against CTC on ur5_like](ur5_like_pdg_vs_ctc.png)', '']
    (out / 'report.md').write_text('\n'.join(report))
    print(analysis.table(source))
    print()
    print(analysis.table(arm6))
    print(f'\nreport: {out / "report.md"}')


def cmd_tune(args):
    """wn (section 7.2) or the CTC Ki (section 7.3) by the source's rule, on a batch."""
    from . import tune
    plant_p, ctrl_p, ref_p = _load_all(args.config, args.robot)
    n = len(ctrl_p.joints)
    if args.what == 'ki':
        if args.payload is None and args.coulomb is None and args.mass_scale is None and \
                args.effect in (None, 'ideal'):
            args.payload = 0.05     # an integrator needs a model error to act on
        _mismatch(plant_p, args)
    values = np.arange(args.start, args.stop + args.step / 2, args.step)
    batched = arms.arm_of(plant_p).closed_form and arms.arm_of(ctrl_p).closed_form
    how = 'in one batch' if batched else 'one after the other'
    print(f'simulating {len(values)} candidates {how} ...', file=sys.stderr)
    if args.what == 'wn':
        sweep = tune.sweep_wn(plant_p, ctrl_p, ref_p, values, args.settle, args.max_saturation,
                              args.duration, args.controller)
        limits = {'settling (s)': args.settle, 'saturated': args.max_saturation}
        key, tree = 'pd.wn', {'pd': {'wn': [sweep.value] * n}}
    else:
        sweep = tune.sweep_ki(plant_p, ctrl_p, ref_p, values, args.duration, args.reference)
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


def cmd_switch(args):
    """Every switch of law on the sine run, without and with bumpless transfer."""
    from . import switching
    plant_p, ctrl_p, ref_p = _load_all(args.config, args.robot)
    rows = switching.compare(plant_p, ctrl_p, ref_p.replace({'kind': 'sine'}), args.at, args.after,
                             progress=lambda what: print(f'simulating {what} ...',
                                                         file=sys.stderr))
    if args.json:
        print(json.dumps(rows))
        return
    print(f'q_d = sine (reference parameters), switched at {args.at:g} s; errors over the '
          f'{args.after:g} s after, "late": their last quarter\n')
    print('| from | to | bumpless | jump (N m) | max \\|e\\| (rad) | RMS e (rad) | late max '
          '\\|e\\| (rad) |\n|' + ' --- |' * 7)
    for r in rows:
        print(f'| {r["old"]} | {r["new"]} | {"yes" if r.bumpless else "no"} | '
              f'{r["jump"]:.2g} | {r["max_abs_error"]:.3g} | {r["rms_error"]:.3g} | '
              f'{r["late_max_abs_error"]:.2g} |')


def cmd_effects(args):
    """Each plant effect under PD+G, PID and CTC: residual error and limit cycle (issue 7)."""
    from . import bag
    out = Path(args.out) / time.strftime('effects_%Y%m%d_%H%M%S') if args.ros else None
    if args.ros:
        bag.hold_sigint()   # a Ctrl-C waits for the bag write in progress (before rclpy.init)
    rows, runs = [], {}
    for effect, label, s, params in scenarios.effect_runs(*_load_all(args.config), args.duration,
                                                          args.tune_ki):
        print(f'simulating {s.name} ...', file=sys.stderr)
        run = runs[s.name] = scenarios.run_offline(*params, duration=s.duration)
        row = [effect, label, *analysis.residual(run.e, LAST)]
        if args.ros:
            from .nodes import demo
            recorded = bag.read_run(demo.run_scenario(s, *params, out), run.tau_max)
            row += analysis.residual(recorded.e, LAST)
        rows.append(row)
    heads = ['effect', 'law', 'steady-state \\|e\\| q1, q2 (rad)', 'oscillation q1, q2 (rad)']
    if args.ros:
        heads += ['over ROS: steady-state', 'over ROS: oscillation']
    print(f'step from rest to q_d = ({scenarios.UPRIGHT[0]:.4f}, 0) rad, {args.duration:g} s; '
          f'figures over the last {LAST:.0%}\n')
    print('| ' + ' | '.join(heads) + ' |\n|' + ' --- |' * len(heads))
    for effect, law, *pairs in rows:
        print(f'| {effect} | {law} | ' + ' | '.join(
            ', '.join(f'{x:.2g}' for x in pair) for pair in pairs) + ' |')
    if args.plot_dir:
        Path(args.plot_dir).mkdir(parents=True, exist_ok=True)
        for effect in scenarios.EFFECTS:
            seconds = LAST * args.duration
            tail = {law: _last(runs[f'{effect}_{law}'], seconds)
                    for law in scenarios.EFFECT_LAWS}
            analysis.plot(tail, Path(args.plot_dir) / f'effect_{effect}.png',
                          title=f'{effect}: the last {seconds:g} s of a step to the upright')


def _last(run, seconds):
    """The last `seconds` of a run, where a residual error or a limit cycle shows."""
    keep = run.t >= run.t[-1] - seconds
    return dataclasses.replace(run, **{k: getattr(run, k)[keep] for k in (
        't', 'q', 'dq', 'q_d', 'dq_d', 'tau_command', 'tau')})


def cmd_urdf(args):
    """The arm's URDF (`plants.robot_urdf`), as the plant publishes it."""
    print(plants.robot_urdf(_load_all(args.config, args.robot)[0]), end='')


def parser():
    p = _Parser(prog='arm-control', description=__doc__.splitlines()[1])
    sub = p.add_subparsers(dest='command', required=True, parser_class=_Parser)
    conf = dict(metavar='FILE', help='ROS 2 params file (default: the built-in values, '
                                     'those of config/arm.yaml)')
    robot = dict(metavar='NAME_OR_URDF', help='the arm: a shipped arm (' + ', '.join(
        robots.ARMS) + ') or a URDF file, for every node (default: the params file\'s, or the '
        "source's arm)")

    s = sub.add_parser('simulate', help='offline closed loop, prints metrics')
    s.add_argument('--controller', choices=param_table.TYPES)
    s.add_argument('--reference', choices=('step', 'sine', 'trajectory'), default='step',
                   help='step or sine (the reference parameters), or trajectory '
                        '(trajectory.file, --trajectory)')
    s.add_argument('--trajectory', metavar='FILE.yaml',
                   help='a JointTrajectory as `ros2 topic pub` takes it, followed as the '
                        'controller follows one that arrives before its first state')
    s.add_argument('--config', **conf)
    s.add_argument('--robot', **robot)
    s.add_argument('--duration', type=float, default=10.0, help='seconds (default 10)')
    s.add_argument('--rate', type=float, help='control rate in Hz (default: plant rate_hz)')
    s.add_argument('--step-target', **_per_joint('Q'))
    s.add_argument('--initial-position', **_per_joint('Q'))
    s.add_argument('--initial-velocity', **_per_joint('V'))
    s.add_argument('--metrics-from', type=float, default=0.0, metavar='S',
                   help='take metrics over t >= S (default 0)')
    s.add_argument('--csv', metavar='FILE')
    s.add_argument('--json', action='store_true', help='print the metrics as JSON only')
    s.add_argument('--plot', metavar='FILE.png')
    _mismatch_options(s)
    s.set_defaults(func=cmd_simulate)

    c = sub.add_parser('compare', help="the source's section 7 runs, offline")
    c.add_argument('--config', **conf)
    c.add_argument('--plot-dir', metavar='DIR')
    c.add_argument('--json', action='store_true')
    c.set_defaults(func=cmd_compare)

    d = sub.add_parser('demo', help="the section 7 runs over ROS, recorded, with a report")
    d.add_argument('--config', **conf)
    d.add_argument('--out', default='runs', metavar='DIR', help='where runs/<timestamp> goes')
    d.add_argument('--realtime', action='store_true', help='wall-clock time, not lockstep')
    d.set_defaults(func=cmd_demo)

    a = sub.add_parser('analyze', help='metrics and plots of recorded bags')
    a.add_argument('bags', nargs='+', metavar='BAG')
    a.add_argument('--config', **conf)
    a.add_argument('--robot', **robot)
    a.add_argument('--plot-dir', metavar='DIR')
    a.add_argument('--metrics-from', type=float, default=0.0, metavar='S')
    a.add_argument('--min-step', type=float, metavar='RAD',
                   help='the smallest step given a settling time and overshoot (default: '
                        '50 counts of a 16-bit encoder, 4.8e-3 rad, or 200 times the noise of '
                        'q if larger)')
    a.add_argument('--json', action='store_true')
    a.add_argument('--reindex', action='store_true',
                   help='first rebuild the metadata.yaml and MCAP footer of a bag left without '
                        'them (a recorder killed by SIGKILL), as `ros2 bag reindex` does')
    a.set_defaults(func=cmd_analyze)

    t = sub.add_parser('tune', help="the source's tuning of wn or the CTC Ki, automated")
    t.add_argument('what', choices=('wn', 'ki'))
    t.add_argument('--config', **conf)
    t.add_argument('--robot', **robot)
    t.add_argument('--from', dest='start', type=float, default=0.1, help='first value (0.1)')
    t.add_argument('--to', dest='stop', type=float, help='last value (wn: 30, ki: 3)')
    t.add_argument('--step', type=float, default=0.1, help='increment (0.1)')
    t.add_argument('--duration', type=float, help='seconds per run (wn: 5, ki: 30)')
    t.add_argument('--settle', type=float, default=1.0,
                   help='wn: settle within this many seconds, 2 %% of its final value (1.0)')
    t.add_argument('--max-saturation', type=float, default=0.1,
                   help='wn: the largest share of the run a torque may saturate (0.1)')
    t.add_argument('--controller', choices=('pd', 'pdg'), default='pd', help='wn: the law (pd)')
    t.add_argument('--reference', choices=('step', 'sine'), default='step',
                   help='ki: the reference of the runs (step)')
    _mismatch_options(t)
    t.add_argument('--plot', metavar='FILE.png', help='the sweep as a plot')
    t.add_argument('--write', metavar='FILE.yaml', help='the result as a params file')
    t.set_defaults(func=cmd_tune)

    e = sub.add_parser('effects', help='dead-zone, backlash, stiction under PD+G, PID, CTC')
    e.add_argument('--config', **conf)
    e.add_argument('--duration', type=float, default=40.0, help='seconds per run (40)')
    e.add_argument('--ros', action='store_true',
                   help='run each over ROS in lockstep too, recorded under --out')
    e.add_argument('--out', default='runs', metavar='DIR', help='where the bags go (runs)')
    e.add_argument('--tune-ki', action='store_true',
                   help='add CTC with ctc.ki from `tune ki` on each effect')
    e.add_argument('--plot-dir', metavar='DIR', help='one figure per effect')
    e.set_defaults(func=cmd_effects)

    w = sub.add_parser('switch', help='the torque jump of each switch of law, and what '
                       'bumpless transfer costs after it')
    w.add_argument('--config', **conf)
    w.add_argument('--robot', **robot)
    w.add_argument('--at', type=float, default=10.0, help='switch at this time (10 s)')
    w.add_argument('--after', type=float, default=20.0, help='seconds run after it (20)')
    w.add_argument('--json', action='store_true', help='the rows as JSON')
    w.set_defaults(func=cmd_switch)

    u = sub.add_parser('urdf', help='print the arm as URDF')
    u.add_argument('--config', **conf)
    u.add_argument('--robot', **robot)
    u.set_defaults(func=cmd_urdf)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    if args.command == 'tune':
        args.stop = args.stop if args.stop is not None else (30.0 if args.what == 'wn' else 3.0)
        args.duration = args.duration or (5.0 if args.what == 'wn' else 30.0)
    try:
        args.func(args)
    except (param_schema.ConfigError, ValueError) as err:
        print(f'arm-control: error: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())

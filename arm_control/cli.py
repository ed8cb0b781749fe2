"""
The `arm-control` command: simulate, compare, urdf.

Bad input (config, options) ends with one line naming the problem and exit code 2.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import analysis, config, scenarios


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f'{self.prog}: error: {message}\n')


def _pair(name):
    return dict(nargs=2, type=float, metavar=(f'{name}1', f'{name}2'))


def _load_all(path):
    """The plant, controller and reference parameters of a params file (or the defaults)."""
    if path is None:
        return tuple(config.validate(s, config.defaults(s)) for s in
                     (config.PLANT, config.CONTROLLER, config.REFERENCE))
    return tuple(config.load(path, node) for node in ('plant', 'controller', 'reference'))


def _print_metrics(results, as_json):
    if as_json:
        print(json.dumps(results if len(results) > 1 else next(iter(results.values()))))
    else:
        print(analysis.table(results))


def cmd_simulate(args):
    plant_p, ctrl_p, ref_p = _load_all(args.config)
    ctrl_p['type'] = args.controller or ctrl_p['type']
    ref_p['kind'] = args.reference
    for key, value in (('initial_position', args.initial_position),
                       ('initial_velocity', args.initial_velocity)):
        if value is not None:
            plant_p[key] = value
    if args.step_target is not None:
        ref_p['step.target'] = args.step_target
    config.validate(config.CONTROLLER, ctrl_p)
    run = scenarios.run_offline(plant_p, ctrl_p, ref_p, args.rate, args.duration)
    name = f'{ctrl_p["type"]} {args.reference}'
    _print_metrics({name: analysis.metrics(run, args.metrics_from)}, args.json)
    if args.csv:
        data = np.column_stack([run.t, run.q, run.dq, run.q_d, run.tau])
        np.savetxt(args.csv, data, delimiter=',', header='t,q1,q2,dq1,dq2,qd1,qd2,tau1,tau2',
                   comments='', fmt='%.17g')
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
                      Path(args.plot_dir) / 'pdg_vs_ctc.png', title='PD+G against CTC, q_d = sin t')


def cmd_urdf(args):
    plant_p = _load_all(args.config)[0]
    print(config.build_model(plant_p).urdf(joints=plant_p['joints']), end='')


def parser():
    p = _Parser(prog='arm-control', description=__doc__.splitlines()[1])
    sub = p.add_subparsers(dest='command', required=True, parser_class=_Parser)
    conf = dict(metavar='FILE', help='ROS 2 params file (default: the built-in values, '
                                     'those of config/arm.yaml)')

    s = sub.add_parser('simulate', help='offline closed loop, prints metrics')
    s.add_argument('--controller', choices=config.TYPES)
    s.add_argument('--reference', choices=('step', 'sine'), default='step')
    s.add_argument('--config', **conf)
    s.add_argument('--duration', type=float, default=10.0, help='seconds (default 10)')
    s.add_argument('--rate', type=float, help='control rate in Hz (default: plant rate_hz)')
    s.add_argument('--step-target', **_pair('Q'))
    s.add_argument('--initial-position', **_pair('Q'))
    s.add_argument('--initial-velocity', **_pair('V'))
    s.add_argument('--metrics-from', type=float, default=0.0, metavar='S',
                   help='take metrics over t >= S (default 0)')
    s.add_argument('--csv', metavar='FILE')
    s.add_argument('--json', action='store_true', help='print the metrics as JSON only')
    s.add_argument('--plot', metavar='FILE.png')
    s.set_defaults(func=cmd_simulate)

    c = sub.add_parser('compare', help="the source's section 7 runs, offline")
    c.add_argument('--config', **conf)
    c.add_argument('--plot-dir', metavar='DIR')
    c.add_argument('--json', action='store_true')
    c.set_defaults(func=cmd_compare)

    u = sub.add_parser('urdf', help='print the arm as URDF')
    u.add_argument('--config', **conf)
    u.set_defaults(func=cmd_urdf)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        args.func(args)
    except (config.ConfigError, ValueError) as err:
        print(f'arm-control: error: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())

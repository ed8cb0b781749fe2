"""
The `arm-control` command: simulate, compare, demo, analyze, tune, effects, switch, identify.

Its options, and the function of `commands` each subcommand calls. Bad input (config, options)
ends with one line naming the problem and exit code 2.
"""

import argparse
import math
import os
import sys

from . import commands, identify_commands, study_commands
from ..params import declarations, schema
from .. import robots
from ..studies import scenarios, uncertainty


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f'{self.prog}: error: {message}\n')


def number(text):
    """
    Read a finite float: the type of every number on the command line.

    argparse names the option in its error; nan and inf are refused here, before they reach a
    run (`switch --at nan` ended in numpy's "cannot convert float NaN to integer").

    Parameters
    ----------
    text : str
        The option's value as typed.

    Returns
    -------
    float
        The value.

    Raises
    ------
    argparse.ArgumentTypeError
        For nan, inf or -inf (ValueError, which argparse also reports, for what is no float).

    """
    value = float(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'not a finite number: {text!r}')
    return value


def whole(text):
    """
    Read a whole number >= 0 (a count, a seed) as `number` reads a float.

    Parameters
    ----------
    text : str
        The option's value.

    Returns
    -------
    int
        The number.

    Raises
    ------
    argparse.ArgumentTypeError
        A value that is not finite, not whole or negative (a seed of numpy's must be >= 0).

    """
    value = number(text)
    if not value.is_integer() or value < 0:
        raise argparse.ArgumentTypeError(f'not a whole number >= 0: {text!r}')
    return int(value)


def _per_joint(name):
    """Give an option's keywords: one value per joint (its length is checked with the arm's)."""
    return dict(nargs='+', type=number, metavar=name)


def _mismatch_options(p):
    p.add_argument('--payload', type=number, metavar='KG',
                   help="point mass at the last link's tip, on the plant only (a model error)")
    p.add_argument('--coulomb', **_per_joint('FC'),
                   help='Coulomb friction (N m) of the plant only, one per joint')
    p.add_argument('--mass-scale', type=number, metavar='F',
                   help="the plant's link masses and inertias times F (the controller's model "
                        "keeps the arm's)")
    p.add_argument('--effect', choices=list(scenarios.EFFECTS),
                   help='a non-ideal plant of `arm-control effects` (plant only)')


def parser():
    """
    Build the parser of the `arm-control` command line, each subcommand's `func` set.

    Returns
    -------
    argparse.ArgumentParser
        The parser; `parse_args` gives a namespace whose `func` is the `commands` function of
        the subcommand, to be called with that namespace. A usage error exits with code 2.

    """
    p = _Parser(prog='arm-control', description=__doc__.splitlines()[1])
    sub = p.add_subparsers(dest='command', required=True, parser_class=_Parser)
    conf = dict(metavar='FILE', help='ROS 2 params file (default: the built-in values, '
                                     'those of config/arm.yaml)')
    robot = dict(metavar='NAME_OR_URDF', help='the arm: a shipped arm (' + ', '.join(
        robots.ARMS) + ') or a URDF file, for every node (default: the params file\'s, or the '
        "source's arm)")

    s = sub.add_parser('simulate', help='offline closed loop, prints metrics')
    s.add_argument('--controller', choices=declarations.TYPES)
    s.add_argument('--reference', choices=('step', 'sine', 'trajectory'),
                   help='step or sine (the reference parameters), or trajectory '
                        '(trajectory.file, --trajectory); default: trajectory with '
                        '--trajectory, else step')
    s.add_argument('--trajectory', metavar='FILE.yaml',
                   help='a JointTrajectory as `ros2 topic pub` takes it, followed as the '
                        'controller follows one that arrives before its first state')
    s.add_argument('--config', **conf)
    s.add_argument('--robot', **robot)
    s.add_argument('--duration', type=number, default=10.0, help='seconds (default 10)')
    s.add_argument('--rate', type=number, help='control rate in Hz (default: plant rate_hz)')
    s.add_argument('--step-target', **_per_joint('Q'))
    s.add_argument('--initial-position', **_per_joint('Q'))
    s.add_argument('--initial-velocity', **_per_joint('V'))
    s.add_argument('--metrics-from', type=number, default=0.0, metavar='S',
                   help='take metrics over t >= S (default 0)')
    s.add_argument('--csv', metavar='FILE')
    s.add_argument('--bag', metavar='DIR', help="write the run's joint_states as a bag, as the "
                   "plant publishes them (for `arm-control identify`)")
    s.add_argument('--json', action='store_true', help='print the metrics as JSON only')
    s.add_argument('--plot', metavar='FILE.png')
    _mismatch_options(s)
    s.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                   help="set a plant parameter (its dotted name, a YAML value: --set "
                        "'arm.b=[0.2,0.1]'), after the options above; repeatable")
    s.set_defaults(func=commands.simulate)

    r = sub.add_parser('robustness', help='Monte-Carlo: the controller on N plants drawn '
                       'around the arm, scored with the action\'s tolerances')
    r.add_argument('--controller', choices=declarations.TYPES, required=True)
    r.add_argument('--reference', choices=('step', 'sine', 'trajectory'),
                   help='as for simulate (default: trajectory with --trajectory, else step)')
    r.add_argument('--trajectory', metavar='FILE.yaml', help='as for simulate')
    r.add_argument('--config', **conf)
    r.add_argument('--robot', **robot)
    r.add_argument('--distributions', metavar='FILE.yaml',
                   help='the uncertain parameters and tolerances (docs/robustness-study.md); '
                        'default: none, the nominal plant N times')
    r.add_argument('--samples', type=whole, default=100,
                   help=f'scenarios, at most {uncertainty.MAX_SAMPLES} (100)')
    r.add_argument('--seed', type=whole, default=0, help='seed of the draws (0)')
    r.add_argument('--duration', type=number, default=5.0, help='seconds per run (5)')
    r.add_argument('--chunk', type=whole,
                   help='scenarios per batch (default: 256, fewer if their run needs more '
                        'than 256 MB)')
    r.add_argument('--scheduler', metavar='ADDRESS',
                   help='run the chunks on the Dask cluster of this scheduler '
                        '(tcp://HOST:8786; default: in this process)')
    r.add_argument('--json', action='store_true', help='print the result as JSON only')
    r.add_argument('--report', metavar='DIR', help='write report.md, report.json and figures')
    r.set_defaults(func=study_commands.robustness)

    c = sub.add_parser('compare', help="the source's section 7 runs, offline")
    c.add_argument('--config', **conf)
    c.add_argument('--plot-dir', metavar='DIR')
    c.add_argument('--json', action='store_true')
    c.set_defaults(func=commands.compare)

    d = sub.add_parser('demo', help="the section 7 runs over ROS, recorded, with a report")
    d.add_argument('--config', **conf)
    d.add_argument('--out', default='runs', metavar='DIR', help='where runs/<timestamp> goes')
    d.add_argument('--realtime', action='store_true', help='wall-clock time, not lockstep')
    d.set_defaults(func=study_commands.demo)

    a = sub.add_parser('analyze', help='metrics and plots of recorded bags')
    a.add_argument('bags', nargs='+', metavar='BAG')
    a.add_argument('--config', **conf)
    a.add_argument('--robot', **robot)
    a.add_argument('--plot-dir', metavar='DIR')
    a.add_argument('--metrics-from', type=number, default=0.0, metavar='S')
    a.add_argument('--min-step', type=number, metavar='RAD',
                   help='the smallest step given a settling time and overshoot (default: '
                        '50 counts of a 16-bit encoder, 4.8e-3 rad, or 200 times the noise of '
                        'q if larger)')
    a.add_argument('--json', action='store_true')
    a.add_argument('--reindex', action='store_true',
                   help='first rebuild the metadata.yaml and MCAP footer of a bag left without '
                        'them (a recorder killed by SIGKILL), as `ros2 bag reindex` does')
    a.set_defaults(func=commands.analyze)

    t = sub.add_parser('tune', help="the source's tuning of wn or the CTC Ki, automated")
    t.add_argument('what', choices=('wn', 'ki'))
    t.add_argument('--config', **conf)
    t.add_argument('--robot', **robot)
    t.add_argument('--from', dest='start', type=number, default=0.1, help='first value (0.1)')
    t.add_argument('--to', dest='stop', type=number, help='last value (wn: 30, ki: 3)')
    t.add_argument('--step', type=number, default=0.1, help='increment (0.1)')
    t.add_argument('--duration', type=number, help='seconds per run (wn: 5, ki: 30)')
    t.add_argument('--settle', type=number, default=1.0,
                   help='wn: settle within this many seconds, 2 %% of its final value (1.0)')
    t.add_argument('--max-saturation', type=number, default=0.1,
                   help='wn: the largest share of the run a torque may saturate (0.1)')
    t.add_argument('--controller', choices=('pd', 'pdg'), default='pd', help='wn: the law (pd)')
    t.add_argument('--reference', choices=('step', 'sine'), default='step',
                   help='ki: the reference of the runs (step)')
    _mismatch_options(t)
    t.add_argument('--plot', metavar='FILE.png', help='the sweep as a plot')
    t.add_argument('--write', metavar='FILE.yaml', help='the result as a params file')
    t.set_defaults(func=study_commands.tune)

    e = sub.add_parser('effects', help='dead-zone, backlash, stiction under PD+G, PID, CTC')
    e.add_argument('--config', **conf)
    e.add_argument('--duration', type=number, default=40.0, help='seconds per run (40)')
    e.add_argument('--ros', action='store_true',
                   help='run each over ROS in lockstep too, recorded under --out')
    e.add_argument('--out', default='runs', metavar='DIR', help='where the bags go (runs)')
    e.add_argument('--tune-ki', action='store_true',
                   help='add CTC with ctc.ki from `tune ki` on each effect')
    e.add_argument('--plot-dir', metavar='DIR', help='one figure per effect')
    e.set_defaults(func=study_commands.effects)

    w = sub.add_parser('switch', help='the torque jump of each switch of law, and what '
                       'bumpless transfer costs after it')
    w.add_argument('--config', **conf)
    w.add_argument('--robot', **robot)
    w.add_argument('--at', type=number, default=10.0, help='switch at this time (10 s)')
    w.add_argument('--after', type=number, default=20.0, help='seconds run after it (20)')
    w.add_argument('--json', action='store_true', help='the rows as JSON')
    w.set_defaults(func=study_commands.switch)

    x = sub.add_parser('excite', help='an excitation trajectory for identifying the arm, '
                       'written as a trajectory file')
    x.add_argument('--config', **conf)
    x.add_argument('--robot', **robot)
    x.add_argument('--out', default='excitation.yaml', metavar='FILE.yaml',
                   help='the trajectory file (excitation.yaml)')
    x.add_argument('--period', type=number, default=10.0, help="the series' period (10 s)")
    x.add_argument('--periods', type=whole, default=1, help='periods in the file (1)')
    x.add_argument('--harmonics', type=whole, default=5, help='harmonics per joint (5)')
    x.add_argument('--seed', type=whole, default=0, help="the optimiser's start (0)")
    x.add_argument('--iterations', type=whole, default=10,
                   help="the optimiser's iterations at most (10)")
    x.set_defaults(func=identify_commands.excite)

    i = sub.add_parser('identify', help="the arm's base parameters from recorded bags")
    i.add_argument('bags', nargs='+', metavar='BAG',
                   help='bags of joint_states with position and effort (the plant\'s)')
    i.add_argument('--config', **conf)
    i.add_argument('--robot', **robot)
    i.add_argument('--validate', metavar='BAG', help='a held-out bag: the torque predicted '
                   'against the recorded one')
    i.add_argument('--cutoff', type=number, metavar='HZ',
                   help="the zero-phase filter's cut-off (default 20 times the positions' "
                        "bandwidth)")
    i.add_argument('--write-urdf', metavar='FILE', help='the URDF with the physically '
                   'consistent parameters closest to the estimate (for --robot FILE)')
    i.add_argument('--json', action='store_true', help='the report as JSON only')
    i.add_argument('--plot-dir', metavar='DIR', help='measured against predicted torque')
    i.set_defaults(func=identify_commands.identify)

    lp = sub.add_parser('identify-loop', help='CTC with the nominal, the identified and the '
                        'true model of an arm carrying a load its URDF lacks (offline)')
    lp.add_argument('--config', **conf)
    lp.add_argument('--robot', **robot)
    lp.add_argument('--payload', type=number, default=0.1, metavar='KG',
                    help="the plant's payload at its last link, unknown to the URDF (0.1)")
    lp.add_argument('--mass-scale', type=number, default=1.0, metavar='F',
                    help="the plant's link masses and inertias times F (1)")
    lp.add_argument('--duration', type=number, default=10.0,
                    help='seconds of each excitation series (10)')
    lp.add_argument('--seed', type=whole, default=1, help='the first series\' seed; the '
                    'held-out and the tracked series take the next two (1)')
    lp.add_argument('--iterations', type=whole, default=10,
                    help="the excitation design's iterations at most (10)")
    lp.add_argument('--out', default='identify_loop', metavar='DIR',
                    help='a new directory for the series, bags, identified URDF and plot '
                         '(identify_loop)')
    lp.add_argument('--json', action='store_true', help='the figures as JSON only')
    lp.set_defaults(func=identify_commands.identify_loop)

    u = sub.add_parser('urdf', help='print the arm as URDF')
    u.add_argument('--config', **conf)
    u.add_argument('--robot', **robot)
    u.set_defaults(func=commands.urdf)
    return p


def main(argv=None):
    """
    Run `arm-control` with the arguments argv.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program's name; default sys.argv[1:].

    Returns
    -------
    int
        The exit code: 0, or 2 after one line on stderr naming the problem when the config or
        an option is bad (`schema.ConfigError` or ValueError), asks for more memory than
        there is, or names a file that cannot be written (OSError, naming the path); 1 without
        a word when the reader of stdout has gone. A usage error exits with 2 in the parser.

    """
    args = parser().parse_args(argv)
    if args.command == 'tune':
        args.stop = args.stop if args.stop is not None else (30.0 if args.what == 'wn' else 3.0)
        args.duration = args.duration if args.duration is not None else (
            5.0 if args.what == 'wn' else 30.0)
    try:
        args.func(args)
    except (schema.ConfigError, ValueError) as err:
        print(f'arm-control: error: {err}', file=sys.stderr)
        return 2
    except MemoryError as err:      # numpy's, naming the array: e.g. --duration 1e9
        print(f'arm-control: error: out of memory: {err} (a shorter --duration or a lower '
              f'rate needs less)', file=sys.stderr)
        return 2
    except BrokenPipeError:     # the reader of stdout has gone (`| head`): end as cat does
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as err:      # an output that cannot be written: --plot, --csv, --bag, ...
        print(f'arm-control: error: {err.filename}: {err.strerror}' if err.filename else
              f'arm-control: error: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())

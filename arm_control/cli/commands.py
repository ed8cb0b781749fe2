"""
Run the subcommands of `arm-control` that run the arm: simulate, compare, analyze, urdf.

`command_line` parses the command line and calls one of these functions with the options. The
parameters load here for every subcommand (`load_all`); `study_commands` runs the others.

Bad input raises `schema.ConfigError` or ValueError, which `command_line.main` prints as one line.
"""

import json
import sys
from pathlib import Path

import numpy as np

from .progress import Progress
from ..studies import analysis, offline, plots, scenarios
from ..configure import arms, builders, validation
from ..params import declarations, files


NODES = ('plant', 'controller', 'reference')     # the nodes whose parameters a run reads


def read_all(path, robot=None):
    """
    Read the plant, controller and reference parameters of a params file, or the defaults.

    Completed (`validation.read`), not validated: for a command that sets its options over
    them before it validates them once (`validation.build`).

    Parameters
    ----------
    path : str or None
        The ROS 2 params file; None for the built-in values (those of config/arm.yaml).
    robot : str, optional
        The arm for every node: a shipped arm's name or a URDF file; default the params file's,
        or the source's arm.

    Returns
    -------
    tuple of schema.Params
        The parameters of the plant, the controller and the reference nodes.

    Raises
    ------
    schema.ConfigError
        A missing or unreadable file, or an unknown parameter, naming it.

    """
    given = {} if robot is None else {'robot': robot}
    return tuple(validation.read(path, node, given) for node in NODES)


def validate_all(*values):
    """
    Validate the parameters of the plant, the controller and the reference, once each.

    Parameters
    ----------
    *values : schema.Params
        The plant's, the controller's and the reference's (`read_all`, options set over them).

    Returns
    -------
    tuple of schema.Params
        The same, validated (`validation.validate`).

    Raises
    ------
    schema.ConfigError
        A bad value, naming it.

    """
    return tuple(validation.validate(declarations.NODES[node], p)
                 for node, p in zip(NODES, values))


def load_all(path, robot=None):
    """
    Load the plant, controller and reference parameters of a params file, or the defaults.

    Parameters
    ----------
    path : str or None
        The ROS 2 params file; None for the built-in values (those of config/arm.yaml).
    robot : str, optional
        The arm for every node, as `read_all` takes it.

    Returns
    -------
    tuple of schema.Params
        The validated parameters of the plant, the controller and the reference nodes.

    Raises
    ------
    schema.ConfigError
        A missing or unreadable file, an unknown parameter or a bad value, naming it.

    """
    return validate_all(*read_all(path, robot))


def _given(options):
    """Give {parameter: value} of the (parameter, option value) pairs whose option was given."""
    return {name: value for name, value in options if value is not None}


def mismatch(plant_p, args):
    """
    Add to the plant's parameters the model errors the controller's model does not know.

    Parameters
    ----------
    plant_p : schema.Params
        The plant's parameters.
    args : argparse.Namespace
        Options with the attributes payload (kg), coulomb (N m, one per joint), mass_scale and
        effect (a name of `scenarios.EFFECTS`), each None when not given.

    Returns
    -------
    schema.Params
        `plant_p` with those given and the effect's parameters replaced, not validated.

    """
    given = _given((('arm.payload', args.payload), ('arm.fc', args.coulomb),
                    ('arm.mass_scale', args.mass_scale)))
    return plant_p.replace({**scenarios.effect(args.effect or 'ideal', len(plant_p.joints)),
                            **given})


def plant_settings(settings):
    """
    Read --set NAME=VALUE options: plant parameters by dotted name, values as `-p` reads them.

    Parameters
    ----------
    settings : list of str
        The options' values.

    Returns
    -------
    dict
        {dotted name: value}, to be validated with the plant's other parameters.

    Raises
    ------
    ValueError
        A setting without '=' or a name that is not the plant's, naming it (a bad value is
        refused when the plant's parameters are validated, naming it).

    """
    known, out = {p.name for p in declarations.PLANT}, {}
    for setting in settings:
        name, equals, text = setting.partition('=')
        if not equals or name not in known:
            raise ValueError(f'--set {setting}: need NAME=VALUE with NAME a plant parameter '
                             f'(docs/parameters.md)')
        out[name] = files.value_of(text)
    return out


def _print_metrics(results, as_json):
    if as_json:
        print(json.dumps(results if len(results) > 1 else next(iter(results.values()))))
    else:
        print(analysis.table(results))


def simulate(args):
    """
    Run one offline closed loop and print its metrics; optionally write a CSV and a plot.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control simulate` (`command_line.parser`).

    """
    kind = args.reference or ('trajectory' if args.trajectory else 'step')
    plant_p, ctrl_p, ref_p = read_all(args.config, args.robot)
    plant = validation.build(declarations.PLANT, mismatch(plant_p.replace(_given((
        ('initial_position', args.initial_position),
        ('initial_velocity', args.initial_velocity), ('rate_hz', args.rate)))), args).replace(
            plant_settings(args.set)))
    ctrl = validation.build(declarations.CONTROLLER,
                            ctrl_p.replace({'type': args.controller or ctrl_p.type}))
    ref = validation.build(declarations.REFERENCE, ref_p.replace(
        {'kind': kind, **_given((('step.target', args.step_target),
                                 ('trajectory.file', args.trajectory)))}))
    with Progress('simulate', args.duration) as progress:
        run = offline.run(plant, ctrl, ref, duration=args.duration, progress=progress)
    name = f'{ctrl.p.type} {kind}'
    metrics = analysis.metrics(run, args.metrics_from)
    # the files first: one that cannot be written ends the command before anything is printed
    if args.csv:
        n = run.q.shape[1]
        head = ','.join(['t'] + [f'{x}{j + 1}' for x in ('q', 'dq', 'qd', 'tau')
                                 for j in range(n)])
        np.savetxt(args.csv, np.column_stack([run.t, run.q, run.dq, run.q_d, run.tau]),
                   delimiter=',', header=head, comments='', fmt='%.17g')
    if args.plot:
        plots.plot({name: run}, args.plot, title=name)
    if args.bag:
        from ..bags import bag_writer
        bag_writer.write_run(args.bag, run, plant.p.joints)
    _print_metrics({name: metrics}, args.json)


def compare(args):
    """
    Run the source's section 7 offline: the four runs, their metrics and plots.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control compare` (`command_line.parser`).

    """
    base = load_all(args.config)
    results, runs = {}, {}
    for s in scenarios.SECTION_7:
        print(f'simulating {s.name} ({s.duration:g} s, {s.figures}) ...', file=sys.stderr)
        run = offline.run(*scenarios.parameters(s, *base), duration=s.duration)
        runs[s.name], results[s.name] = run, analysis.metrics(run, s.metrics_from)
        if args.plot_dir:
            Path(args.plot_dir).mkdir(parents=True, exist_ok=True)
            plots.plot({s.name: run}, Path(args.plot_dir) / f'{s.name}.png',
                       title=f'{s.name}: the source\'s {s.figures}')
    _print_metrics(results, args.json)
    if not args.json:
        pdg, ctc = (max(results[k]['max_abs_error']) for k in ('pdg_sine', 'ctc_sine'))
        print(f'\nsine tracking after 2 s: max |e| PD+G {pdg:.4f} rad, CTC {ctc:.2e} rad '
              f'({pdg / ctc:.0f} times smaller; the source: 0.05 against 0.01 rad)')
    if args.plot_dir:
        plots.plot({k: runs[k] for k in ('pdg_sine', 'ctc_sine')},
                   Path(args.plot_dir) / 'pdg_vs_ctc.png',
                   title='PD+G against CTC, q_d = sin t')


def analyze(args):
    """
    Print the metrics of recorded runs and plot them, several side by side.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control analyze` (`command_line.parser`).

    Raises
    ------
    bag.BagError
        A bag that is missing, unfinished (without --reindex) or holds no run.

    """
    from ..bags import bag_reader, reindex
    plant_p, ctrl_p, _ = load_all(args.config, args.robot)
    for path in args.bags if args.reindex else ():
        if reindex.unfinished(path):
            count, dropped = reindex.reindex(path)
            print(f'reindexed {path}: {count} messages' + (
                f', {dropped} bytes of an unfinished chunk dropped' if dropped else ''),
                file=sys.stderr)
    runs = {Path(b).name: bag_reader.read_run(b, plant_p.arm.tau_max, ctrl_p.joints,
                                              ctrl_p.max_stamp_jump, arms.arm_of(ctrl_p).mimic)
            for b in args.bags}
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
            plots.plot({name: run}, Path(args.plot_dir) / f'{name}.png', title=name)
        if len(runs) > 1:
            plots.plot(runs, Path(args.plot_dir) / 'runs.png', title=' vs '.join(runs))


def urdf(args):
    """
    Print the arm's URDF (`builders.robot_urdf`), as the plant publishes it.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control urdf` (`command_line.parser`).

    """
    print(builders.robot_urdf(load_all(args.config, args.robot)[0]), end='')

"""
Run the subcommands of `arm-control` that identify the arm: excite, identify, identify-loop.

`command_line` parses the command line and calls one of these functions with the options; the
parameters load as `commands` loads them. The arm's model is Pinocchio's of its URDF (the
source's arm through the URDF its closed form prints), whichever arm the parameters name.
Pinocchio, scipy, rosbags and matplotlib are imported where they are used: `arm-control
simulate` imports this module and none of them.
"""

import json
import sys
from pathlib import Path

from ..studies import identification
from .commands import load_all, read_all


def excite(args):
    """
    Design an excitation trajectory for the arm and write it as a trajectory file.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control excite` (`command_line.parser`).

    """
    plant_p = load_all(args.config, args.robot)[0]
    done = identification.write_excitation(
        plant_p, args.out, args.robot or plant_p.robot, seed=args.seed, period=args.period,
        periods=args.periods, harmonics=args.harmonics, iterations=args.iterations)
    print(f'wrote {args.out}: {done.points} points over {done.duration:g} s, '
          f'{done.base_count} base parameters, condition number {done.condition:.4g}, top '
          f'frequency {done.top_frequency:.3g} Hz')


def identify(args):
    """
    Identify the arm's base parameters from recorded bags; check them on a held-out one.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control identify` (`command_line.parser`).

    Raises
    ------
    estimate.IdentifyError
        A bag without effort, too short, or runs that do not excite every base parameter.

    """
    from ..identify import regressor
    from ..studies import plots
    plant_p = load_all(args.config, args.robot)[0]
    found = identification.identify(plant_p, args.bags, args.validate, args.cutoff)
    result, base = found.estimate, found.estimate.base
    report = {'arm': plant_p.robot, 'bags': list(args.bags), 'samples': result.count,
              'bandwidth_hz': result.bandwidth, 'cutoff_hz': result.cutoff,
              'base_parameters': [
                  {'combination': label, 'estimate': float(value), 'relative_std':
                   float(rel)} for label, value, rel in zip(
                      base.labels(), result.beta, result.relative_std)],
              'fit_rms': result.rms.tolist()}
    if found.check is not None:
        report['validation'] = {'bag': args.validate, 'rms': found.validation.tolist(),
                                'torque_rms': found.torque_rms.tolist()}
    if args.write_urdf:
        report['consistent'] = {'urdf': str(args.write_urdf), 'relative_rms_to_estimate':
                                identification.write_urdf(args.write_urdf, plant_p, found)}
    if args.json:
        print(json.dumps(report))
    else:
        _print_report(report, plant_p.joints)
    if args.plot_dir:
        shown = found.check if found.check is not None else identification.samples_of(
            found.model, plant_p, args.bags[0], args.cutoff)
        Path(args.plot_dir).mkdir(parents=True, exist_ok=True)
        path = Path(args.plot_dir) / 'torque.png'
        plots.plot_torques(shown.t, shown.tau, result.predict(shown), plant_p.joints, path,
                           title=f'measured and predicted torque, '
                                 f'{Path(args.validate or args.bags[0]).name}')
        estimates = Path(args.plot_dir) / 'parameters.png'
        plots.plot_parameters(base.labels(), result.beta, result.std,
                              base.of(regressor.standard_parameters(found.model)), estimates,
                              title=f'{plant_p.robot}: base parameters from '
                                    f'{", ".join(Path(b).name for b in args.bags)}')
        print(f'wrote {path} and {estimates}', file=sys.stderr)


def identify_loop(args):
    """
    Close the loop offline: CTC with the nominal, the identified and the true model of the arm.

    Prints the three RMS tracking errors per joint and the two ratios against their targets
    (`identify_loop.Loop.text`, or JSON); writes the series, the bags, the identified URDF,
    loop.json and tracking.png in args.out; progress on stderr.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control identify-loop` (`command_line.parser`).

    Raises
    ------
    ValueError
        A payload below 0, a mass scale or a duration not above 0, or an --out that holds
        files; estimate.IdentifyError from the bags.

    """
    from ..studies import identify_loop as loop_study
    for option, value, good, need in (
            ('--payload', args.payload, args.payload >= 0, '>= 0 kg'),
            ('--mass-scale', args.mass_scale, args.mass_scale > 0, '> 0'),
            ('--duration', args.duration, args.duration > 0, '> 0 s')):
        if not good:
            raise ValueError(f'{option} {value:g}: need {need}')
    out = Path(args.out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ValueError(f'--out {out}: not an empty directory (a study of before?); give a '
                         f'new one')
    base = read_all(args.config, args.robot)
    case = loop_study.Case(args.robot or base[0].robot, args.payload, args.mass_scale,
                           args.duration, args.seed, iterations=args.iterations)
    loop = loop_study.study(case, base, out, loop_study.offline_recorder(out),
                            progress=lambda text: print(text, file=sys.stderr))
    loop_study.write(loop, out)
    print(json.dumps(loop.to_dict()) if args.json else loop.text())
    print(f'wrote {loop.urdf}, {out / "tracking.png"} and {out / "loop.json"}', file=sys.stderr)


def _print_report(report, joints):
    """Print `identify`'s report as text."""
    print(f"{report['arm']}: {len(report['base_parameters'])} base parameters from "
          f"{report['samples']} torque samples of {', '.join(report['bags'])}\n"
          f"positions' bandwidth {report['bandwidth_hz']:.3g} Hz, zero-phase filter cut-off "
          f"{report['cutoff_hz']:.3g} Hz\n")
    width = max(len(p['combination']) for p in report['base_parameters'])
    print(f"{'base parameter':<{width}}  {'estimate':>12}  {'rel. std':>9}")
    for p in report['base_parameters']:
        print(f"{p['combination']:<{width}}  {p['estimate']:>12.6g}  "
              f"{100 * p['relative_std']:>8.3g}%")
    print('\nfit residual RMS (N m): ' + ', '.join(
        f'{j} {v:.3g}' for j, v in zip(joints, report['fit_rms'])))
    if 'validation' in report:
        v = report['validation']
        print(f"held-out {v['bag']}: torque RMS error (N m) " + ', '.join(
            f'{j} {e:.3g} of {s:.3g}' for j, e, s in zip(joints, v['rms'], v['torque_rms'])))
    if 'consistent' in report:
        c = report['consistent']
        print(f"wrote {c['urdf']}: the physically consistent parameters closest to the "
              f"estimate, their torque within {c['relative_rms_to_estimate']:.2g} of its "
              f"(RMS, relative)")

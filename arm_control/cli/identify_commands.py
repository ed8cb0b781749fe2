"""
Run the subcommands of `arm-control` that identify the arm: excite, identify.

`command_line` parses the command line and calls one of these functions with the options; the
parameters load as `commands` loads them. The arm's model is Pinocchio's of its URDF (the
source's arm through the URDF its closed form prints), whichever arm the parameters name.
Pinocchio, scipy, rosbags and matplotlib are imported where they are used: `arm-control
simulate` imports this module and none of them.
"""

import json
import sys
from pathlib import Path

import numpy as np

from .. import robots
from ..configure import builders
from .commands import load_all

POINT_STEP = 0.01       # s between the trajectory file's points (quintic between them)


def identification_model(plant_p):
    """
    Build the Pinocchio model of the arm the plant's parameters name, friction and limits theirs.

    Parameters
    ----------
    plant_p : schema.Params
        The plant's parameters.

    Returns
    -------
    urdf.UrdfModel
        The arm, with arm.b, arm.fc, arm.tau_max and arm.g of the parameters.

    """
    from ..model.urdf import UrdfModel
    model = UrdfModel(builders.robot_urdf(plant_p), g=plant_p.arm.g)
    return model.with_friction(plant_p.arm.b, plant_p.arm.fc).with_torque_limits(
        plant_p.arm.tau_max)


def excite(args):
    """
    Design an excitation trajectory for the arm and write it as a trajectory file.

    Parameters
    ----------
    args : argparse.Namespace
        The options of `arm-control excite` (`command_line.parser`).

    """
    from ..identify import base as bases
    from ..identify import excitation
    from ..messages.trajectory_file import write_trajectory_file
    plant_p = load_all(args.config, args.robot)[0]
    model = identification_model(plant_p)
    if args.harmonics < 2 or not args.period > 0 or args.periods < 1:
        raise ValueError(f'need --harmonics >= 2, --period > 0 and --periods >= 1, got '
                         f'{args.harmonics}, {args.period:g}, {args.periods}')
    base = bases.base_parameters(model)
    q0 = np.array(plant_p.initial_position, float)
    series, cond = excitation.design(model, base, q0, *robots.inner_limits(model),
                                     period=args.period, harmonics=args.harmonics,
                                     seed=args.seed, iterations=args.iterations)
    duration = args.period * args.periods
    times = np.arange(1, int(round(duration / POINT_STEP)) + 1) * POINT_STEP
    q, dq, ddq = series.sample(times)
    robot = args.robot or plant_p.robot
    comment = (f'arm-control excite --robot {robot} --seed {args.seed}: a Fourier series of\n'
               f'{args.harmonics} harmonics, period {args.period:g} s, {args.periods} '
               f'period(s), from and back to rest at\n{q0.tolist()}; condition number of the '
               f'base regressor {cond:.4g}, top frequency {series.top_frequency:.3g} Hz.\n'
               f'Follow it with arm-control simulate --trajectory FILE, or\n'
               f'ros2 topic pub --once /joint_trajectory trajectory_msgs/msg/JointTrajectory '
               f'"$(cat FILE)"')
    write_trajectory_file(args.out, plant_p.joints, times, q, dq, ddq, comment)
    print(f'wrote {args.out}: {len(times)} points over {duration:g} s, {base.count} base '
          f'parameters, condition number {cond:.4g}, top frequency '
          f'{series.top_frequency:.3g} Hz')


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
    from ..bags import bag_reader
    from ..identify import base as bases
    from ..identify import estimate
    from ..studies import plots
    plant_p = load_all(args.config, args.robot)[0]
    model = identification_model(plant_p)
    base = bases.base_parameters(model)

    def prepared(path):
        t, q, _, effort = bag_reader.read_joint_states(path, plant_p.joints)
        return estimate.samples(model, t, q, effort, args.cutoff, name=str(path))

    result = estimate.identify(model, [prepared(b) for b in args.bags], base)
    check = prepared(args.validate) if args.validate else None
    report = {'arm': plant_p.robot, 'bags': list(args.bags), 'samples': result.count,
              'bandwidth_hz': result.bandwidth, 'cutoff_hz': result.cutoff,
              'base_parameters': [
                  {'combination': label, 'estimate': float(value), 'relative_std':
                   float(rel)} for label, value, rel in zip(
                      base.labels(), result.beta, result.relative_std)],
              'fit_rms': result.rms.tolist()}
    if check is not None:
        error = result.predict(check) - check.tau
        report['validation'] = {'bag': args.validate,
                                'rms': check.rms(error).tolist(),
                                'torque_rms': check.rms(check.tau).tolist()}
    if args.write_urdf:
        report['consistent'] = _write_urdf(args.write_urdf, plant_p, model, result)
    if args.json:
        print(json.dumps(report))
    else:
        _print_report(report, plant_p.joints)
    if args.plot_dir:
        shown = check if check is not None else prepared(args.bags[0])
        Path(args.plot_dir).mkdir(parents=True, exist_ok=True)
        path = Path(args.plot_dir) / 'torque.png'
        plots.plot_torques(shown.t, shown.tau, result.predict(shown), plant_p.joints, path,
                           title=f'measured and predicted torque, '
                                 f'{Path(args.validate or args.bags[0]).name}')
        print(f'wrote {path}', file=sys.stderr)


def _write_urdf(path, plant_p, model, result):
    """
    Write the URDF of the consistent standard parameters closest to the estimate.

    Returns what `identify` reports of it: the file, and the RMS of the torque between its
    prediction and the estimate's over the fit's samples, relative to the torque's.
    """
    from ..identify import consistent, regressor, urdf_out
    theta = consistent.consistent(result, regressor.standard_parameters(model), model.n)
    broken = consistent.conditions(theta, model.link_names)
    if broken:      # the parametrisation cannot leave the set: a bug if it ever does
        raise ValueError(f'the consistent set is not: {"; ".join(broken)}')
    Path(path).write_text(urdf_out.identified_urdf(builders.robot_urdf(plant_p), model, theta),
                          encoding='utf-8')
    beta = result.base.of(theta)
    difference = np.sqrt((result.information @ (beta - result.beta)) @ (beta - result.beta)) \
        / np.sqrt((result.information @ result.beta) @ result.beta)
    return {'urdf': str(path), 'relative_rms_to_estimate': float(difference)}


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

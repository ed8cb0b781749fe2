"""
The loop closed on an identified arm: CTC with the nominal URDF, the identified one, the true one.

    python benchmarks/bench_identify_loop.py [--robot planar_3dof] [--payload 0.5]

The plant carries a payload at its tip that the nominal URDF does not know (`--payload`, the
plant's only). As docs/identification.md does it by hand, through the `arm-control` commands
in this process: two excitation series (seeds 1, 2) run under CTC with the nominal model and
recorded offline (`simulate --bag`), `identify` of the first checked on the second and its
consistent URDF written, then a third series (seed 3) tracked by CTC with each model. It
prints the RMS tracking error per joint of each and the issue's two ratios: nominal over
identified (target at least 5) and identified over true (target at most 1.5). rclpy is not
imported.
"""

import argparse
import contextlib
import io
import json
import os
import sys
import tempfile

from arm_control.cli import command_line
from bench_simulation import machine


def arm_control(*argv):
    """Run `arm-control argv` in this process; give its stdout, fail on a non-zero exit."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = command_line.main([str(a) for a in argv])
    if code:
        sys.exit(f'arm-control {" ".join(map(str, argv))}: exit {code}')
    return out.getvalue()


def tracking(d, robot, payload, controller_robot, controller_payload, series):
    """RMS error per joint of CTC on `series`, the plant and the controller each as given."""
    config = os.path.join(d, 'loop.yaml')
    with open(config, 'w', encoding='utf-8') as f:
        f.write(f'/**:\n  ros__parameters:\n    robot: {robot}\n'
                f'plant:\n  ros__parameters:\n    arm:\n      payload: {payload}\n'
                f'controller:\n  ros__parameters:\n    robot: {controller_robot}\n'
                f'    arm:\n      payload: {controller_payload}\n')
    out = arm_control('simulate', '--config', config, '--trajectory', series, '--controller',
                      'ctc', '--duration', 10, '--json')
    return json.loads(out)['rms_error']


def main():
    """Run the study and print its figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--robot', default='planar_3dof')
    ap.add_argument('--payload', type=float, default=0.5)
    args = ap.parse_args()
    print(machine())
    with tempfile.TemporaryDirectory() as d:
        series = [os.path.join(d, f'e{seed}.yaml') for seed in (1, 2, 3)]
        for seed, path in zip((1, 2, 3), series):
            arm_control('excite', '--robot', args.robot, '--out', path, '--seed', seed)
        for name, path in zip(('m1', 'm2'), series):
            arm_control('simulate', '--robot', args.robot, '--payload', args.payload,
                        '--trajectory', path, '--controller', 'ctc', '--duration', 10,
                        '--bag', os.path.join(d, name))
        urdf = os.path.join(d, 'identified.urdf')
        report = arm_control('identify', os.path.join(d, 'm1'), '--validate',
                             os.path.join(d, 'm2'), '--robot', args.robot, '--write-urdf', urdf)
        print(report.strip().splitlines()[-1])
        rows = {'nominal URDF': tracking(d, args.robot, args.payload, args.robot, 0.0,
                                         series[2]),
                'identified URDF': tracking(d, args.robot, args.payload, urdf, 0.0, series[2]),
                'true model': tracking(d, args.robot, args.payload, args.robot, args.payload,
                                       series[2])}
    print(f'\nRMS tracking error (rad) of CTC on a third series, {args.robot} carrying '
          f'{args.payload:g} kg its nominal URDF lacks:')
    for name, rms in rows.items():
        print(f'  {name:16s} ' + '  '.join(f'{x:.3g}' for x in rms))
    nominal, identified, true = (max(r) for r in rows.values())
    print(f'nominal / identified (worst joint): {nominal / identified:.3g} (target >= 5)')
    print(f'identified / true (worst joint): {identified / true:.3g} (target <= 1.5)')


if __name__ == '__main__':
    main()

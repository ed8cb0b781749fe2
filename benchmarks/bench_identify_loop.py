"""
The loop closed on an identified arm: CTC with the nominal URDF, the identified one, the true one.

    python benchmarks/bench_identify_loop.py [--robot planar_3dof] [--payload 0.5]
        [--mass-scale 1] [--duration 10]

`arm-control identify-loop`'s study (`identify_loop.study`, offline) on a case too long for
a test: the plant carries a payload at its tip that the nominal URDF does not know
(`--payload`, the plant's only). Two excitation series (seeds 1, 2) run under CTC with the
nominal model, recorded; the arm is identified from the first, checked on the second, its
consistent URDF written, then a third series (seed 3) is tracked by CTC with each model. It
prints the RMS tracking error per joint of each, the issue's two ratios against their
targets (nominal over identified at least 5, identified over true at most 1.5) and the wall
time of each step. rclpy is not imported.
"""

import argparse
import sys
import tempfile
import time

from arm_control.cli import commands
from arm_control.studies import identify_loop
from bench_simulation import machine


def main():
    """Run the study and print its figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--robot', default='planar_3dof')
    ap.add_argument('--payload', type=float, default=0.5)
    ap.add_argument('--mass-scale', type=float, default=1.0)
    ap.add_argument('--duration', type=float, default=10.0)
    args = ap.parse_args()
    print(machine())
    case = identify_loop.Case(args.robot, args.payload, args.mass_scale, args.duration)
    start = time.monotonic()

    def progress(text):
        print(f'{time.monotonic() - start:6.1f} s  {text}', file=sys.stderr)

    with tempfile.TemporaryDirectory() as d:
        loop = identify_loop.study(case, commands.read_all(None, args.robot), d,
                                   identify_loop.offline_recorder(d), progress)
        found = loop.identified
    print(f'held-out torque RMS error (N m): {found.validation.tolist()} (of '
          f'{found.torque_rms.tolist()}); consistent set within {loop.consistent:.2g} of the '
          f'estimate; cut-off {found.estimate.cutoff:.3g} Hz')
    print(loop.text())
    print(f'wall time {time.monotonic() - start:.1f} s')


if __name__ == '__main__':
    main()

"""
Identification of the 6-DOF arm (ur5_like) from 60 s at 1 kHz.

    python benchmarks/bench_identify.py [--duration 60] [--robot ur5_like]

1. `excite`'s design (seed 1, 5 harmonics, period 10 s): its wall time and condition number.
2. The data: CTC following the series for --duration s at 1 kHz offline (not timed as a
   target), the plant with Coulomb friction of 0.2 % of each joint's effort limit, CTC's model
   without.
3. Identification (`estimate.samples` and `estimate.identify`) of the run: wall time, target
   under 10 s, and the regressor's build rate (states per second) against the arm's inverse
   dynamics (RNEA plus friction) on the same states in the same process, the baseline.

It also prints the identified viscous frictions and the fit's residual. rclpy is not imported.
"""

import argparse
import time

import numpy as np

from arm_control import robots
from arm_control.cli import commands
from arm_control.configure import validation
from arm_control.identify import base as bases
from arm_control.identify import estimate, excitation, regressor
from arm_control.params import declarations
from arm_control.reference.signals import Trajectory
from arm_control.studies import offline
from arm_control.studies.identification import identification_model
from bench_simulation import machine


def main():
    """Run the benchmark and print its figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--duration', type=float, default=60.0)
    ap.add_argument('--robot', default='ur5_like')
    args = ap.parse_args()
    print(machine())
    plant_p, ctrl_p, ref_p = commands.read_all(None, args.robot)
    n = len(plant_p.joints)
    plant_p = plant_p.replace({'arm.fc': [0.002 * x for x in plant_p.arm.tau_max]})
    ctrl_p = ctrl_p.replace({'type': 'ctc', 'arm.fc': [0.0] * n})
    model = identification_model(validation.validate(declarations.PLANT, plant_p))
    base = bases.base_parameters(model)

    start = time.perf_counter()
    series, cond = excitation.design(model, base, np.array(plant_p.initial_position),
                                     *robots.inner_limits(model), seed=1)
    print(f'excite: {time.perf_counter() - start:.1f} s, condition number {cond:.4g}')

    t = np.arange(0.0, args.duration + 1e-9, 0.01)
    start = time.perf_counter()
    run = offline.run(validation.build(declarations.PLANT, plant_p),
                      validation.build(declarations.CONTROLLER, ctrl_p),
                      validation.build(declarations.REFERENCE, ref_p), duration=args.duration,
                      ref=Trajectory(t, *series.sample(t)))
    print(f'data: {len(run.t)} states simulated in {time.perf_counter() - start:.1f} s')
    effort = np.vstack([np.zeros(n), run.tau[:-1]])

    start = time.perf_counter()
    samples = estimate.samples(model, run.t, run.q, effort)
    result = estimate.identify(model, [samples], base)
    wall = time.perf_counter() - start
    print(f'identify: {wall:.2f} s for {len(run.t)} states ({result.count} torque samples '
          f'kept, cut-off {result.cutoff:.3g} Hz), target < 10 s: '
          f'{"met" if wall < 10 else "MISSED"}')

    q, dq, ddq = bases.random_states(model, 5000, seed=4)
    start = time.perf_counter()
    regressor.regressor(model, q, dq, ddq)
    build = time.perf_counter() - start
    start = time.perf_counter()
    for state in zip(q, dq, ddq):
        model.inverse_dynamics(*state)
    rnea = time.perf_counter() - start
    print(f'regressor: {len(q) / build:.0f} states/s; inverse dynamics {len(q) / rnea:.0f} '
          f'states/s; ratio {rnea / build:.2f}')
    friction = 10 * len(model.link_names)       # theta: the links', then b per joint
    b = [result.beta[list(base.independent).index(friction + j)] for j in range(n)]
    print('viscous friction identified:', ', '.join(f'{v:.6g}' for v in b), '(URDF:',
          ', '.join(f'{v:g}' for v in model.b) + ')')
    print('fit residual RMS (N m):', ', '.join(f'{v:.2g}' for v in result.rms))


if __name__ == '__main__':
    main()

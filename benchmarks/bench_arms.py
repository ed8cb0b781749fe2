"""
Speed of arms from a URDF, and of the source's arm against a baseline revision of the package.

    python benchmarks/bench_arms.py [--baseline HEAD~1] [--repeats 5] [--repeats-one 15]

1. CTC on ur5_like (its default design, `robots.default_design`; Pinocchio's model as plant and
   as the controller's model) for 10 s at 1 kHz offline, on a quintic JointTrajectory of
   0.5 rad on every joint out and back from home: the real-time factor, simulated seconds per
   wall second, of this checkout and of the baseline revision (as in case 2), the two
   interleaved, and their ratio. Target: a real-time factor of at least 30 (issue 24).
2. The source's arm as bench_simulation.py runs it, by this checkout and by the baseline
   revision's arm_control in the same process (its files from `git archive`, imported as
   `arm_control_baseline`: the package imports itself relatively), the two interleaved: one
   PD+G run on q_d = sin t for 10 s at 1 kHz (default gains), and a batch of `--batch` random
   scenarios (bench_simulation's, seeded) for 2 s. Target: this checkout at most 10 % slower,
   single and batched (ratio baseline / this >= 1 / 1.1).

Timing as in bench_simulation.py: each job runs once to warm up, then `--repeats-one` (the
single runs) or `--repeats` times interleaved with what it is compared with (case 2: the order
swapped at each repeat, see `best_alternating`); the best wall time counts, with this process's
CPU time over that same repeat, and ratios are given on both clocks.
rclpy is not imported.
"""

import argparse
import gc
import importlib
import io
import os
import subprocess
import sys
import tarfile
import tempfile
import time

import numpy as np

from bench_simulation import (SINE, Timing, machine, random_scenarios, row, table,
                              timed, verdict)

RATE = 1000.0


def baseline_package(revision):
    """Import the arm_control of `revision` as arm_control_baseline from a temporary dir."""
    top = subprocess.run(['git', 'rev-parse', '--show-toplevel'], capture_output=True,
                         text=True, check=True, cwd=os.path.dirname(__file__)).stdout.strip()
    archive = subprocess.run(['git', 'archive', revision, 'arm_control'], capture_output=True,
                             check=True, cwd=top).stdout
    where = tempfile.mkdtemp(prefix='arm_control_baseline_')
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(where, filter='data')
    os.rename(os.path.join(where, 'arm_control'), os.path.join(where, 'arm_control_baseline'))
    sys.path.insert(0, where)
    commit = subprocess.run(['git', 'rev-parse', '--short', revision], capture_output=True,
                            text=True, check=True, cwd=top).stdout.strip()
    return importlib.import_module('arm_control_baseline'), commit


def ur5_job(package, duration):
    """Give the run of case 1 by `package` (a module): a new plant, law and reference each time."""
    def module(name):
        return importlib.import_module(f'{package.__name__}.{name}')
    robots_, builders_ = module('robots'), module('configure.builders')
    declarations_, schema_ = module('params.declarations'), module('params.schema')
    model = robots_.load('ur5_like')
    design = robots_.default_design('ur5_like', model)
    home = np.array(design['initial_position'])
    half = duration / 2

    def run():
        law = builders_.build_law(schema_.defaults(declarations_.CONTROLLER).replace(
            {**design, 'type': 'ctc'}), model)
        ref = module('reference.trajectory').Trajectory(
            [0.0, half, duration], [home, home + 0.5, home], np.zeros((3, 6)), np.zeros((3, 6)))
        return module('sim.simulate').simulate(module('sim.arm_plant').Plant(model, home), law,
                                               ref, duration, RATE)
    return run


def source_jobs(package, duration, batch_arm, Kp, Kd, batch_duration):
    """Run the single and batched PD+G runs of the source's arm by `package` (a module)."""
    def module(*names):     # the first of its names the package has (a baseline's are older)
        for name in names:
            try:
                return importlib.import_module(f'{package.__name__}.{name}')
            except ModuleNotFoundError:
                pass
        raise ModuleNotFoundError(f'{package.__name__} has none of {names}')
    sim = module('sim.simulate', 'simulate')
    laws = module('control.independent_joint', 'control_laws')
    ArmModel = module('model.closed_form', 'model').ArmModel
    Sine = module('reference.signals', 'reference').Sine
    # a baseline from before arm_plant has its Plant in simulate
    Plant = getattr(sim, 'Plant', None) or module('sim.arm_plant', 'arm_plant').Plant
    sine = Sine(SINE.amplitude, SINE.omega)
    single, batched = ArmModel(), ArmModel(**batch_arm)
    Kp1, Kd1 = np.array([3.7872, 3.3984]), np.array([0.6312, 0.5664])

    def one():
        return sim.simulate(Plant(single, (0.0, 0.0)), laws.PDG(Kp1, Kd1, single), sine,
                            duration, RATE)

    def many():
        return sim.simulate(Plant(batched, np.zeros((len(Kp), 2))),
                            laws.PDG(Kp, Kd, batched), sine, batch_duration, RATE)
    return one, many


def best_alternating(repeats, mine, theirs):
    """
    Time two jobs by `best_of`, their order swapped at every repeat.

    `best_of` for two jobs with their order swapped at every repeat and a garbage collection
    before each: on this VM the job that ran first in each round of a batch pair was measured
    up to 15 % slower than the same job second.
    """
    jobs, results, best = (mine, theirs), [mine(), theirs()], [Timing(), Timing()]
    for r in range(repeats):
        for i in ((0, 1) if r % 2 == 0 else (1, 0)):
            gc.collect()
            t, results[i] = timed(jobs[i])
            if t.wall < best[i].wall:
                best[i] = t
    return best, results


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--baseline', default='HEAD~1',
                    help='git revision whose arm_control is the baseline of case 2')
    ap.add_argument('--duration', type=float, default=10.0, help='simulated time (s)')
    ap.add_argument('--batch', type=int, default=1024, help='case 2 batch scenarios')
    ap.add_argument('--batch-duration', type=float, default=2.0, help='case 2 batch time (s)')
    ap.add_argument('--repeats', type=int, default=5, help='timed repeats of the long jobs')
    ap.add_argument('--repeats-one', type=int, default=15,
                    help='timed repeats of the source arm\'s single run')
    args = ap.parse_args()
    print(machine())
    rows, d = [], args.duration

    # 1. CTC on the 6-DOF arm, this checkout and the baseline
    base, commit = baseline_package(args.baseline)
    (t_ctc, t_ctc_base), (run, run_base) = best_alternating(
        args.repeats, ur5_job(importlib.import_module('arm_control'), d), ur5_job(base, d))
    print(f'case 1: CTC on ur5_like, quintic 0.5 rad out and back, {d:g} s at {RATE:g} Hz: '
          f'max |e| {np.max(np.abs(run.e)):.3g} rad ({commit}: '
          f'{np.max(np.abs(run_base.e)):.3g}), the runs within '
          f'{np.max(np.abs(run.q - run_base.q)):.2g} rad; best of {args.repeats} after a '
          f'warm-up', flush=True)
    for name, t in (('this checkout', t_ctc), (commit, t_ctc_base)):
        rows.append((f'1 CTC ur5_like, {name}, real-time factor', f'{t.wall:.3g}',
                     f'{t.cpu:.3g}', f'{d / t.wall:.4g}', f'{d / t.wall:.3g}',
                     f'{d / t.cpu:.3g}', 'real time', '>= 30',
                     f'cpu {verdict(d / t.cpu >= 30)}, wall {verdict(d / t.wall >= 30)}'))
    rows.append(row('1 CTC ur5_like, this checkout against the baseline', t_ctc, d, t_ctc_base,
                    commit))

    # 2. the source's arm against the baseline revision
    arm, Kp, Kd = random_scenarios(args.batch)
    mine = source_jobs(importlib.import_module('arm_control'), d, arm, Kp, Kd,
                       args.batch_duration)
    theirs = source_jobs(base, d, arm, Kp, Kd, args.batch_duration)
    print(f'case 2: the source\'s arm, this checkout against {args.baseline} ({commit}): PD+G '
          f'on sin t, one run of {d:g} s (best of {args.repeats_one}) and a batch of '
          f'{args.batch} for {args.batch_duration:g} s (best of {args.repeats})', flush=True)
    (t_one, t_one_base), (r1, r1_base) = best_alternating(args.repeats_one, mine[0], theirs[0])
    (t_many, t_many_base), (rb, rb_base) = best_alternating(args.repeats, mine[1], theirs[1])
    same = all(np.array_equal(getattr(a, k), getattr(b, k)) for a, b in ((r1, r1_base),
                                                                         (rb, rb_base))
               for k in ('q', 'dq', 'tau'))
    work = args.batch * args.batch_duration
    rows += [row('2 source arm, one run, this checkout', t_one, d, t_one_base,
                 f'{commit} (at most 10 % slower)', 1 / 1.1),
             row(f'2 source arm, one run, {commit}', t_one_base, d),
             row(f'2 source arm, batch of {args.batch}, this checkout', t_many, work,
                 t_many_base, f'{commit} (at most 10 % slower)', 1 / 1.1),
             row(f'2 source arm, batch of {args.batch}, {commit}', t_many_base, work),
             (f'2 runs equal to the last bit: {"yes" if same else "NO"}', '-', '-', '-', '-',
              '-', commit, 'yes', verdict(same))]
    print()
    print(table(rows))
    print('case 1: ratio = the real-time factor (simulated s per wall s, per CPU s), and '
          'the baseline\'s time / this checkout\'s; case 2: ratio = baseline time / this '
          'checkout\'s time.')
    print(f'\nrclpy imported: {"yes" if "rclpy" in sys.modules else "no"}; '
          f'load average at the end {", ".join(f"{x:.2f}" for x in os.getloadavg())}; '
          f'{time.strftime("%Y-%m-%d %H:%M")}')


if __name__ == '__main__':
    main()

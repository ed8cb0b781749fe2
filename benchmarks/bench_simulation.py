"""
Offline simulation speed: the package against python-control, one run and a batch of runs.

    python benchmarks/bench_simulation.py [--batch 1024] [--batch-duration 2] [--pc-subset 16]

1. One run: PD+G (default config: Kp, Kd of eq. 38, the source's arm, tau_max = 1.18 N m) on
   q_d = sin t for 10 s at 1 kHz from rest, by `simulate.simulate` and by python-control's
   `nlsys` + `input_output_response`. Target: the package at least 2 times faster, max |e|
   within 1 % of python-control's.
2. A batch: `--batch` scenarios, each with its own arm (L, m, I, b, tau_max drawn within
   +-20 % of the source's) and gains (eq. 38 with zeta in [0.8, 1.2], wn in [8, 16] rad/s),
   seeded, PD+G on q_d = sin t from rest, as one vectorized `simulate` against the same
   scenarios run singly by the package (all of them, which also checks the batch equals them
   to 1e-12) and by python-control (the first `--pc-subset` scenarios, scaled per scenario).
   Targets: 10 times the throughput of the package's single runs, 50 times python-control's.

The python-control closed loop. python-control cannot simulate a continuous plant under a
discrete controller with a zero-order hold in one system (`input_output_response` needs one
timebase, and a continuous `nlsys` is integrated by solve_ivp with the controller evaluated
continuously, i.e. without the hold). The faithful model is therefore a discrete-time `nlsys`
with dt = 1 ms and the state x = (q, q'), whose input u = (q_d, q_d') is the reference sampled on
the time grid (python-control's way of feeding an exogenous signal) and whose update computes the
saturated PD+G torque from x and u and advances the plant by one RK4 step under that torque held
constant. This is exactly the package's loop, so the numbers agree to rounding.

Two such updates are timed. The strict one calls the package's own model and integrator
(`ArmModel.G`, `rk4.rk4_step`): same model, same integrator, same arithmetic, so its ratio
measures the two simulation loops and nothing else; the model arithmetic both must do is most of
a step, which caps this ratio well below what the loops alone would give. The second writes the
RK4 in the update on the state vector x (np.concatenate of q' and `ArmModel.forward_dynamics`),
as a python-control user would. Both are judged against the target; case 2 uses the strict one.

Timing. Each measured unit runs once to warm up and is then timed `--repeats-one` (case 1) or
`--repeats` (case 2) times, interleaved with what it is compared with; the best wall time
(time.perf_counter) counts, with
the CPU time of this process over that same repeat. Throughput = scenarios x simulated seconds
per wall second. Ratios are given on both clocks and each target is judged on both: the loops are
single-threaded, so on an idle machine the two agree, while on a machine that other work keeps
busy the wall clock also counts that work and the CPU time does not. The package's single runs of
case 2 are timed in chunks of `--pc-subset` scenarios (the best chunk, scaled to the batch);
python-control's are the first chunk, repeated. rclpy is not imported.
"""

import argparse
import os
import platform
import sys
import time

import control
import numpy as np

from arm_control.sim import arm_plant, rk4, simulate
from arm_control.configure import builders, validation
from arm_control.control import design, independent_joint
from arm_control.params import declarations, schema
from arm_control.model.closed_form import ArmModel
from arm_control.reference.signals import Sine

RATE = 1000.0
DT = 1.0 / RATE
SINE = Sine([1.0, 1.0], [1.0, 1.0])     # q_d = sin t on both joints


def default_parameters():
    """Give the plant and controller parameters of config's defaults, PD+G."""
    plant_p, ctrl_p = (validation.validate(s, schema.defaults(s))
                       for s in (declarations.PLANT, declarations.CONTROLLER))
    ctrl_p = ctrl_p.replace({'type': 'pdg'})
    return plant_p, ctrl_p


def random_scenarios(size, seed=2024):
    """`size` arms and PD+G gains around the source's, seeded: arrays of shape (size, ...)."""
    rng = np.random.default_rng(seed)
    base = ArmModel()

    def around(value, *shape):
        return np.asarray(value) * rng.uniform(0.8, 1.2, (size,) + shape)
    arm = dict(L=around(base.L, 2), m=around(base.m, 2), I=around(base.I, 2),
               b=around(base.b, 2), tau_max=around(base.tau_max))
    zeta, wn = rng.uniform(0.8, 1.2, (size, 2)), rng.uniform(8.0, 16.0, (size, 2))
    Kp, Kd = np.array([design_pd(z, w) for z, w in zip(zeta, wn)]).transpose(1, 0, 2)
    return arm, Kp, Kd


def design_pd(zeta, wn):
    """Eq. 38 with the source's Jp, B = 0, K = 1."""
    return design.pd_gains(zeta, wn, schema.defaults(declarations.CONTROLLER).pd.Jp)


def package_run(model, Kp, Kd, duration, q0=(0.0, 0.0)):
    """PD+G on q_d = sin t with the package (single or batched alike)."""
    plant = arm_plant.Plant(model, q0)
    return simulate.simulate(plant, independent_joint.PDG(Kp, Kd, model), SINE, duration, RATE)


def python_control_system(model, Kp, Kd, vector_rk4=False):
    """
    Build the closed loop as a discrete-time nlsys: x = (q, q'), u = (q_d, q_d'), dt = 1 ms.

    The update applies the saturated PD+G torque, held over the step, to one RK4 step of the
    plant: the package's `rk4_step`, or (vector_rk4) an RK4 written on x in the update.
    """
    tau_max = model.tau_max

    def f(x, tau):
        return np.concatenate([x[2:], model.forward_dynamics(x[:2], x[2:], tau)])

    def update(t, x, u, params):
        q, dq = x[:2], x[2:]
        tau = np.clip(Kd * (u[2:] - dq) + Kp * (u[:2] - q) + model.G(q), -tau_max, tau_max)
        if not vector_rk4:
            return np.concatenate(rk4.rk4_step(model, q, dq, tau, DT))
        k1 = f(x, tau)
        k2 = f(x + 0.5 * DT * k1, tau)
        k3 = f(x + 0.5 * DT * k2, tau)
        k4 = f(x + DT * k3, tau)
        return x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    return control.nlsys(update, None, inputs=4, outputs=4, states=4, dt=DT,
                         name='pdg_closed_loop')


def python_control_run(system, duration):
    """States (4, N) of the closed loop from rest over N = duration * rate steps."""
    n = int(round(duration * RATE))
    T = np.arange(n) * DT
    ref = SINE.sample(T[:, np.newaxis])
    U = np.vstack([ref.q.T, ref.dq.T])
    response = control.input_output_response(system, T, U, np.zeros(4), t_eval=T)
    return response.states, ref.q


class Timing:
    """Best wall time of the repeats of a job, and the CPU time of that repeat."""

    def __init__(self, wall=float('inf'), cpu=float('inf')):
        self.wall, self.cpu = wall, cpu

    def scaled(self, factor):
        return Timing(self.wall * factor, self.cpu * factor)


def timed(job):
    w0, c0 = time.perf_counter(), time.process_time()
    result = job()
    return Timing(time.perf_counter() - w0, time.process_time() - c0), result


def best_of(repeats, *jobs):
    """Run each job once to warm up, then `repeats` times interleaved; the best of each."""
    results, best = [job() for job in jobs], [Timing() for _ in jobs]
    for _ in range(repeats):
        for i, job in enumerate(jobs):
            t, results[i] = timed(job)
            if t.wall < best[i].wall:
                best[i] = t
    return best, results


def machine():
    cpu = 'unknown'
    try:
        with open('/proc/cpuinfo') as f:
            cpu = next(line.split(':', 1)[1].strip() for line in f
                       if line.startswith('model name'))
    except (OSError, StopIteration):
        pass
    load = ', '.join(f'{x:.2f}' for x in os.getloadavg())
    return (f'machine: nproc {len(os.sched_getaffinity(0))} (cpu_count {os.cpu_count()}), '
            f'{cpu}; Python {platform.python_version()}, numpy {np.__version__}, '
            f'python-control {control.__version__}; load average {load}')


def table(rows):
    heads = ('case', 'wall (s)', 'cpu (s)', 'throughput (scen*s/wall s)', 'ratio (wall)',
             'ratio (cpu)', 'vs', 'target', 'result')
    cells = [heads] + [tuple(str(c) for c in row) for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(heads))]
    lines = [' | '.join(c.ljust(w) for c, w in zip(cells[0], widths)),
             '-+-'.join('-' * w for w in widths)]
    lines += [' | '.join(c.ljust(w) for c, w in zip(r, widths)) for r in cells[1:]]
    return '\n'.join(lines)


def verdict(ok):
    return 'met' if ok else 'MISSED'


def row(case, t, work, baseline=None, vs='-', target=None):
    """Format a table row of timing t for `work` scenario-seconds against `baseline` (a Timing)."""
    if baseline is None:
        return (case, f'{t.wall:.3g}', f'{t.cpu:.3g}', f'{work / t.wall:.4g}', '1', '1', vs, '-',
                'baseline')
    wall, cpu = baseline.wall / t.wall, baseline.cpu / t.cpu
    result = '-' if target is None else (f'cpu {verdict(cpu >= target)}, '
                                         f'wall {verdict(wall >= target)}')
    return (case, f'{t.wall:.3g}', f'{t.cpu:.3g}', f'{work / t.wall:.4g}', f'{wall:.3g}x',
            f'{cpu:.3g}x', vs, '-' if target is None else f'>= {target:g}x', result)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--duration', type=float, default=10.0, help='case 1 simulated time (s)')
    ap.add_argument('--batch', type=int, default=1024, help='case 2 scenarios')
    ap.add_argument('--batch-duration', type=float, default=2.0, help='case 2 simulated time (s)')
    ap.add_argument('--pc-subset', type=int, default=16,
                    help='case 2: scenarios run by python-control, and the chunk size of the '
                         "package's single runs")
    ap.add_argument('--repeats', type=int, default=3,
                    help='case 2: timed repeats after the warm-up')
    ap.add_argument('--repeats-one', type=int, default=15,
                    help='case 1: timed repeats after the warm-up (a run takes well under 1 s, '
                         'and this VM pauses its CPUs for tens of ms: more repeats, a steadier '
                         'best)')
    args = ap.parse_args()
    print(machine())
    rows = []

    # 1. one run, the default configuration
    plant_p, ctrl_p = default_parameters()
    model = builders.build_model(plant_p)
    law = builders.build_law(ctrl_p, builders.build_model(ctrl_p))
    Kp, Kd, d = law.Kp, law.Kd, args.duration
    strict, user = python_control_system(model, Kp, Kd), python_control_system(
        model, Kp, Kd, vector_rk4=True)
    print(f'case 1: PD+G, q_d = sin t, {d:g} s at {RATE:g} Hz from rest, default config '
          f'(Kp {Kp.round(4).tolist()}, Kd {Kd.round(4).tolist()}, tau_max {model.tau_max}); '
          f'best of {args.repeats_one} after a warm-up', flush=True)
    (t_pkg, t_pc, t_user), (run, (x_pc, qd_pc), (x_user, _)) = best_of(
        args.repeats_one, lambda: package_run(model, Kp, Kd, d),
        lambda: python_control_run(strict, d), lambda: python_control_run(user, d))
    e_pkg, e_pc = np.max(np.abs(run.e)), np.max(np.abs(qd_pc.T - x_pc[:2]))
    e_user = np.max(np.abs(qd_pc.T - x_user[:2]))
    rows += [
        row('1 package simulate', t_pkg, d, t_pc, 'python-control (package RK4)', 2),
        row('1 package simulate', t_pkg, d, t_user, 'python-control (RK4 on x)', 2),
        row('1 python-control nlsys, package RK4', t_pc, d),
        row('1 python-control nlsys, RK4 on x', t_user, d),
        (f'1 max|e|: package {e_pkg:.6g}, python-control {e_pc:.6g} rad', '-', '-', '-',
         f'{abs(e_pkg - e_pc) / e_pc:.1e}', '-', 'relative gap', '<= 1%',
         verdict(abs(e_pkg - e_pc) <= 0.01 * e_pc)),
    ]
    print(f'  max |q_package - q_python-control| = {np.max(np.abs(run.q - x_pc[:2].T)):.2e} rad '
          f'(package RK4), {np.max(np.abs(run.q - x_user[:2].T)):.2e} rad (RK4 on x, '
          f'max|e| {e_user:.6g})', flush=True)

    # 2. a batch of different scenarios
    b, d2, chunk = args.batch, args.batch_duration, min(args.pc_subset, args.batch)
    arm, Kp, Kd = random_scenarios(b)
    batched_model = ArmModel(**arm)
    singles = batched_model.unstack()
    print(f'case 2: {b} scenarios (arm L, m, I, b, tau_max within +-20 % of the source, '
          f'eq. 38 gains with zeta in [0.8, 1.2], wn in [8, 16]; seed 2024), PD+G on '
          f'q_d = sin t, {d2:g} s at {RATE:g} Hz from rest', flush=True)
    (t_batch,), (batch_run,) = best_of(
        args.repeats, lambda: package_run(batched_model, Kp, Kd, d2, np.zeros((b, 2))))
    worst, chunks = 0.0, []
    for start in range(0, b, chunk):
        ids = range(start, min(b, start + chunk))
        t, runs = timed(lambda: [package_run(singles[i], Kp[i], Kd[i], d2) for i in ids])
        chunks.append(t.scaled(1 / len(ids)))
        for i, r in zip(ids, runs):
            for name in ('q', 'dq', 'tau_command', 'tau'):
                worst = max(worst, np.max(np.abs(getattr(batch_run, name)[:, i]
                                                 - getattr(r, name))))
    t_single = min(chunks, key=lambda t: t.wall).scaled(b)
    print(f'  package single runs: all {b} took {sum(t.wall for t in chunks) * chunk:.1f} s; '
          f'the best chunk of {chunk}, scaled, gives {t_single.wall:.1f} s', flush=True)
    systems = [python_control_system(singles[i], Kp[i], Kd[i]) for i in range(chunk)]
    (t_pc_chunk,), (pc_states,) = best_of(
        args.repeats, lambda: [python_control_run(s, d2)[0] for s in systems])
    pc_gap = max(np.max(np.abs(pc_states[i][:2].T - batch_run.q[:, i])) for i in range(chunk))
    t_pc2, work = t_pc_chunk.scaled(b / chunk), b * d2
    rows += [
        row(f'2 package batch of {b}, one vectorized run', t_batch, work, t_single,
            'package single runs', 10),
        row(f'2 package batch of {b}, one vectorized run', t_batch, work, t_pc2,
            'python-control (package RK4)', 50),
        row(f'2 package, {b} single runs one after another', t_single, work),
        row(f'2 python-control, {chunk} runs scaled to {b}', t_pc2, work),
        (f'2 max |batch - single| over q, dq, tau, {b} scen.', '-', '-', '-', f'{worst:.1e}',
         '-', 'rad, rad/s, N m', '<= 1e-12', verdict(worst <= 1e-12)),
    ]
    print(f'  max |q_batch - q_python-control| over its {chunk} scenarios = {pc_gap:.2e} rad')
    print()
    print(table(rows))
    print('ratio (wall) is of the best wall times; ratio (cpu) of the CPU time of those same '
          'runs (this process only: the loops are single-threaded, so on an idle machine it is '
          'the wall time, and other work on the machine does not count in it).')
    print(f'\nrclpy imported: {"yes" if "rclpy" in sys.modules else "no"}; '
          f'load average at the end {", ".join(f"{x:.2f}" for x in os.getloadavg())}')


if __name__ == '__main__':
    main()

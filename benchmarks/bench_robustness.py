"""
Throughput of the batched robustness runs against a loop of the package's single runs.

    python benchmarks/bench_robustness.py [--scenarios 1024] [--seconds 5] [--loop 8]

6-DOF CTC (ur5_like, its default design) on a step from home, 1 kHz, each scenario with its
own mass scale, payload and friction (the controller's model the nominal one). The batch:
`--scenarios` scenarios of `--seconds`, in chunks of `--chunk` (`robustness.run_chunks`'s way:
`batches.batch_plant`, `simulate.simulate`). The baseline: `offline.run` of the same scenarios
one after the other, each with its own validated plant (what a per-scenario loop over
`arm-control simulate`'s core does), timed on `--loop` of them and scaled (the loop is linear
in the count). Both in this process; the ratio is scenario-seconds per wall second, batched
over looped. Target: 20x at 1,024 x 5 s. Each side runs once to warm up (imports, caches).
rclpy is not imported.
"""

import argparse
import time

import numpy as np

from arm_control.cli import commands
from arm_control.configure import validation
from arm_control.params import declarations
from arm_control.sim import simulate
from arm_control.studies import batches, offline
from bench_simulation import machine


def scenarios(count, plant_p):
    """Give `count` plants: mass scale 0.8-1.2, payload 0-2 kg, viscous friction x0.5-2."""
    rng = np.random.default_rng(7)
    b = np.asarray(plant_p.arm.b)
    return [plant_p.replace({'arm.mass_scale': float(rng.uniform(0.8, 1.2)),
                             'arm.payload': float(rng.uniform(0.0, 2.0)),
                             'arm.b': (b * rng.uniform(0.5, 2.0, len(b))).tolist()})
            for _ in range(count)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--scenarios', type=int, default=1024)
    parser.add_argument('--seconds', type=float, default=5.0)
    parser.add_argument('--chunk', type=int, default=256)
    parser.add_argument('--loop', type=int, default=8, help='single runs timed (8)')
    args = parser.parse_args()
    print(machine())
    plant_p, ctrl_p, ref_p = commands.read_all(None, 'ur5_like')
    controller = validation.build(declarations.CONTROLLER, ctrl_p.replace({'type': 'ctc'}))
    reference = validation.build(declarations.REFERENCE, ref_p)
    plants = scenarios(args.scenarios, plant_p)

    def loop(part, seconds):
        for p in part:
            controller.law.reset()
            offline.run(validation.build(declarations.PLANT, p), controller, reference,
                        duration=seconds)

    def batch(part, seconds):
        for start in range(0, len(part), args.chunk):
            chunk = part[start:start + args.chunk]
            simulate.simulate(batches.batch_plant(chunk), batches.batch_law(controller),
                              batches.batch_reference(chunk, controller.p, reference),
                              seconds, plant_p.rate_hz)

    loop(plants[:1], 0.05)
    batch(plants[:2], 0.05)
    t = time.perf_counter()
    loop(plants[:args.loop], args.seconds)
    looped = (time.perf_counter() - t) / args.loop          # s per scenario
    t = time.perf_counter()
    batch(plants, args.seconds)
    batched = (time.perf_counter() - t) / len(plants)
    work = f'{args.scenarios} x {args.seconds:g} s at {plant_p.rate_hz:g} Hz'
    print(f'6-DOF CTC, {work}, chunks of {args.chunk}:')
    print(f'  loop of single runs: {looped:.3f} s per scenario ({args.seconds / looped:.1f}x '
          f'real time), timed on {args.loop}')
    print(f'  batched:             {batched:.4f} s per scenario ({args.seconds / batched:.1f}x '
          f'real time), {batched * len(plants):.1f} s in all')
    ratio = looped / batched
    print(f'  ratio: {ratio:.2f}x the throughput (target 20x: '
          f'{"met" if ratio >= 20 else "missed"})')


if __name__ == '__main__':
    main()

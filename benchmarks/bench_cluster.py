"""
The local Dask cluster's overhead on a robustness study against the same study in-process.

    python benchmarks/bench_cluster.py [--scenarios 128] [--seconds 1] [--chunk 32]

The scenarios of `bench_robustness` (6-DOF CTC on ur5_like, each its own mass scale, payload
and friction, 1 kHz), run by `robustness.run_chunks` in this process and by
`cluster.run_chunks` on a LocalCluster of one, then two worker processes of one thread each,
bound to 127.0.0.1, no dashboard. Each side runs a chunk first to warm up (imports, the arm's
model built in each worker). The ratio is the cluster's wall time over the in-process one:
with one worker the cluster's cost (pickling, the scheduler's round trips, the results sent
back), with two what the second core gains on top. A Dask worker runs with OpenBLAS, MKL and
OpenMP at one thread (`distributed.nanny.pre-spawn-environ`); this process is set so too,
before numpy loads, or the in-process side would be timed with other threads (OpenBLAS's own,
on its small Cholesky solves). The scores of each side are checked equal.
"""

import argparse
import os
import time

# numpy and what loads it after the threads are set (E402)
for _name in ('OMP_NUM_THREADS', 'MKL_NUM_THREADS', 'OPENBLAS_NUM_THREADS'):
    os.environ.setdefault(_name, '1')

import numpy as np  # noqa: E402
from distributed import LocalCluster  # noqa: E402

from arm_control.cli import commands  # noqa: E402
from arm_control.configure import validation  # noqa: E402
from arm_control.params import declarations  # noqa: E402
from arm_control.studies import cluster, robustness  # noqa: E402
from bench_robustness import scenarios  # noqa: E402
from bench_simulation import machine  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--scenarios', type=int, default=128)
    parser.add_argument('--seconds', type=float, default=1.0)
    parser.add_argument('--chunk', type=int, default=32)
    args = parser.parse_args()
    print(machine())
    plant_p, ctrl_p, ref_p = commands.read_all(None, 'ur5_like')
    controller = validation.build(declarations.CONTROLLER, ctrl_p.replace({'type': 'ctc'}))
    reference = validation.build(declarations.REFERENCE, ref_p)
    plants = scenarios(args.scenarios, plant_p)
    study = (plants, controller, reference, args.seconds, args.chunk)
    robustness.run_chunks(plants[:2], controller, reference, 0.05, 1)
    t = time.perf_counter()
    alone = robustness.run_chunks(*study)
    in_process = time.perf_counter() - t
    print(f'6-DOF CTC, {args.scenarios} x {args.seconds:g} s at {plant_p.rate_hz:g} Hz, '
          f'chunks of {args.chunk}, BLAS threads {os.environ["OPENBLAS_NUM_THREADS"]}:')
    print(f'  in-process:               {in_process:.1f} s')
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, processes=True, threads_per_worker=1,
                          host='127.0.0.1', dashboard_address=None) as local:
            address = local.scheduler_address
            cluster.run_chunks(address, plants[:2 * workers], controller, reference, 0.05, 1)
            t = time.perf_counter()
            spread, again = cluster.run_chunks(address, *study)
            on_cluster = time.perf_counter() - t
        assert again == 0 and all(np.array_equal(alone[k], spread[k], equal_nan=True)
                                  for k in alone if k != 'failure')
        assert (alone['failure'] == spread['failure']).all()
        print(f'  local cluster, {workers} worker{"s" if workers > 1 else " "}: '
              f'{on_cluster:.1f} s, ratio {on_cluster / in_process:.2f}x the in-process wall '
              'time')


if __name__ == '__main__':
    main()

"""
Run a robustness study's chunks on a Dask distributed cluster instead of in this process.

Each chunk is one task, `robustness.run_chunk` on its scenarios (its arguments pickle: the
plants' parameters, the controller and the reference as their parameters), so a worker runs it
as this process would, and the scores, put back in the scenarios' order, are the in-process
ones bit for bit whichever worker ran which chunk. Distributed imports here only, when a
study is sent to a cluster.

A chunk is never lost: the scheduler gives the tasks of a worker that dies to another, and a
task that raises is run again up to RETRIES times (`Client.submit`'s `retries`). How many
times chunks were run again is read from the scheduler's state of each task as its result
arrives: the times a worker died while the task was sent to it (running there or waiting in
its queue: the task's `suspicious` count) plus the retries it used after raising.
"""

import asyncio
import importlib.metadata
import uuid

from . import robustness

TIMEOUT = 10.0      # s to reach the scheduler
RETRIES = 3         # runs again of a chunk that raises
PACKAGE = 'arm_control'     # the distribution every worker must have, at this version


def _refused(address, why):
    """Give the error of a study the cluster at `address` cannot run, as one line."""
    return ValueError(f'--scheduler {address}: {why}')


async def _reach(address, timeout):
    """Connect to the scheduler and leave (a Client that fails to is left to the collector)."""
    from distributed.comm import connect
    comm = await connect(address, timeout=timeout)
    await comm.close()


def _check_workers(client, address):
    """Refuse a cluster with no worker, or one without PACKAGE or with another version of it."""
    versions = sorted(client.run(importlib.metadata.version, PACKAGE, on_error='return').items())
    if not versions:
        raise _refused(address, 'the cluster has no worker')
    for worker, version in versions:
        if isinstance(version, Exception):
            raise _refused(address, f'worker {worker} has no {PACKAGE}: install it on every '
                                    'worker')
    mine = importlib.metadata.version(PACKAGE)
    for worker, version in versions:
        if version != mine:
            raise _refused(address, f'worker {worker} has {PACKAGE} {version}, this machine '
                                    f'{mine}: install the same on every worker')


def _again(dask_scheduler, key):
    """Give the times the scheduler ran a task again: its worker lost, or it raised."""
    task = dask_scheduler.tasks[key]
    return task.suspicious + RETRIES - task.retries


def run_chunks(address, plants, controller, reference, duration, chunk=64, progress=None,
               timeout=TIMEOUT):
    """
    Run the scenarios in chunks on the cluster whose scheduler is at `address`, and score them.

    Parameters
    ----------
    address : str
        The scheduler's address (tcp://HOST:PORT, or HOST:PORT).
    plants : list of schema.Params
        Each scenario's plant parameters.
    controller : builders.Built
        The controller (validated).
    reference : builders.Built
        The reference (validated).
    duration : float
        Each run's length (s).
    chunk : int, optional
        Scenarios per task.
    progress : callable, optional
        progress(done, total) as each chunk's result arrives.
    timeout : float, optional
        Seconds to reach the scheduler.

    Returns
    -------
    tuple
        (scores, rerun): `robustness.run_chunks`' arrays, in the scenarios' order, and the
        times a chunk was taken back from a worker or retried after raising, summed.

    Raises
    ------
    ValueError
        A bad address, a scheduler not reached within `timeout` or without PACKAGE, no
        worker, or a worker without PACKAGE or with another version of it, in one line.

    """
    from distributed import Client, as_completed
    try:
        asyncio.run(_reach(address, timeout))
    except (OSError, ValueError) as err:      # a bad address; none reached in time
        raise _refused(address, f'no scheduler: {err}') from None
    client = Client(address, timeout=timeout, set_as_default=False)
    run = uuid.uuid4().hex
    with client:
        _check_workers(client, address)
        futures = {client.submit(robustness.run_chunk, plants[start:start + chunk],
                                 controller, reference, duration, retries=RETRIES,
                                 key=f'robustness-chunk-{run}-{i}', pure=False): i
                   for i, start in enumerate(range(0, len(plants), chunk))}
        parts, done, again = [None] * len(futures), 0, 0
        for future in as_completed(futures, loop=client.loop):
            i = futures.pop(future)
            parts[i] = future.result()
            try:
                again += client.run_on_scheduler(_again, key=future.key)
            except ImportError as err:      # `_again` is pickled by reference
                raise _refused(address, f'the scheduler has no {PACKAGE} ({err}): install it '
                                        'there too') from None
            future.release()        # its result leaves the worker: a loss now costs nothing
            done += len(parts[i]['passed'])
            if progress:
                progress(done, len(plants))
    return robustness.joined(parts), again

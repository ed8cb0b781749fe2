"""A robustness study on a local Dask cluster: the in-process report, through a lost worker."""

import functools
import os
import re
import signal
import subprocess
import sys

import pytest

from arm_control.studies import cluster, robustness
from arm_control.studies.robustness import run_chunk
from support import run_main

MASSES = 'mass_scale: {uniform: [0.8, 1.4]}\ncoulomb: {uniform: [0.0, 0.01]}\n'


@pytest.fixture(scope='module')
def scheduler():
    """Two worker processes of one thread each, on loopback only, no dashboard."""
    import distributed       # here, not at every collection of the tests: 0.5 s of imports
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  host='127.0.0.1', dashboard_address=None) as local:
        yield local.scheduler_address


@pytest.fixture
def study(tmp_path, capsys):
    """Give a runner of the --json study with more options: exit code, stdout, stderr."""
    (tmp_path / 'masses.yaml').write_text(MASSES)

    def run(*more):
        return run_main(['robustness', '--controller', 'pdg', '--distributions',
                         str(tmp_path / 'masses.yaml'), '--duration', '0.2', '--samples', '8',
                         '--chunk', '2', '--seed', '5', '--json', *more], capsys)
    return run


def _killing_its_worker(marker, *args):
    """Kill the worker process that runs it the first time (the marker file not there yet)."""
    try:
        os.close(os.open(marker, os.O_CREAT | os.O_EXCL))
    except FileExistsError:
        return run_chunk(*args)
    os.kill(os.getpid(), signal.SIGKILL)


def test_the_report_on_the_cluster_is_the_in_process_report(study, scheduler, tmp_path):
    code, alone, _ = study('--report', str(tmp_path / 'alone'))
    assert code == 0
    code, out, err = study('--scheduler', scheduler, '--report', str(tmp_path / 'cluster'))
    assert code == 0, err
    assert out == alone
    assert 'robustness: 8/8 scenarios' in err and '4 chunks on' in err and '0 run again' in err
    for name in ('report.md', 'report.json'):
        assert (tmp_path / 'cluster' / name).read_bytes() == (
            tmp_path / 'alone' / name).read_bytes()


def test_a_worker_killed_mid_run_loses_no_scenario_and_is_counted(study, scheduler, tmp_path,
                                                                  monkeypatch):
    code, alone, _ = study()
    marker = tmp_path / 'killed'
    monkeypatch.setattr(robustness, 'run_chunk', functools.partial(_killing_its_worker,
                                                                   str(marker)))
    code, out, err = study('--scheduler', scheduler)
    assert code == 0, err
    assert marker.exists() and out == alone
    again = int(err.split(' run again')[0].rsplit(' ', 1)[1])
    assert again >= 1


def test_a_bad_or_unreachable_scheduler_is_refused_in_one_line(study):
    code, out, err = study('--scheduler', 'no-port-here')
    assert code == 2 and out == '' and err.count('\n') == 1
    assert err.startswith('arm-control: error: --scheduler no-port-here: no scheduler')
    with pytest.raises(ValueError, match=r'^--scheduler tcp://127\.0\.0\.1:9: no scheduler'):
        cluster.run_chunks('tcp://127.0.0.1:9', [], None, None, 0.1, timeout=0.5)


def test_workers_without_the_package_are_refused_in_one_line(study, scheduler, monkeypatch):
    monkeypatch.setattr(cluster, 'PACKAGE', 'no-such-distribution')
    code, out, err = study('--scheduler', scheduler)
    assert code == 2 and out == '' and err.count('\n') == 1, err
    assert re.match(r'arm-control: error: --scheduler tcp://127\.0\.0\.1:\d+: worker '
                    r'tcp://127\.0\.0\.1:\d+ has no no-such-distribution: install it', err), err


def test_the_command_line_does_not_import_distributed():
    code = ('import sys, arm_control.cli.command_line as c; c.parser(); '
            'print(sorted(m for m in sys.modules if m.split(".")[0] in ("dask", "distributed")))')
    assert subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          check=True).stdout == '[]\n'

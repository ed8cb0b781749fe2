"""executables: what `arm-control` sets up before it imports numpy."""

import os
import subprocess
import sys

import pytest

from arm_control import executables

# numpy's own OpenBLAS (the wheel's scipy-openblas), asked how many threads it runs
THREADS = """
import ctypes, glob, os, sys
from arm_control import executables
executables.one_blas_thread()
import numpy
lib, = glob.glob(os.path.join(os.path.dirname(numpy.__file__) + '.libs', '*openblas*.so'))
print(ctypes.CDLL(lib).scipy_openblas_get_num_threads64_())
"""


@pytest.mark.parametrize('given, threads', [({}, 1), ({'OPENBLAS_NUM_THREADS': '2'}, 2),
                                            ({'OMP_NUM_THREADS': '2'}, 2)])
def test_numpy_s_blas_runs_on_one_thread_unless_the_environment_says(given, threads):
    env = {k: v for k, v in os.environ.items() if k not in executables.BLAS_THREADS}
    out = subprocess.run([sys.executable, '-c', THREADS], env={**env, **given}, check=True,
                         capture_output=True, text=True).stdout
    assert int(out) == threads


def test_arm_control_sets_it_before_its_command_runs(monkeypatch):
    from arm_control.cli import command_line
    for name in executables.BLAS_THREADS:
        monkeypatch.delenv(name, raising=False)
    seen = []
    monkeypatch.setattr(command_line, 'main', lambda: seen.append(
        os.environ.get('OPENBLAS_NUM_THREADS')) or 0)
    with pytest.raises(SystemExit) as end:
        executables.cli()
    assert end.value.code == 0 and seen == ['1']

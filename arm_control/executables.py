"""
The entry points of the installed executables (`setup.py`): a stop signal counts from their start.

A node module imports rclpy, numpy and the core, 0.3 to 1.5 s; a SIGINT or SIGTERM in that time
ended the process by KeyboardInterrupt (exit -2, "process has died" under `ros2 launch`). A node's
entry point here sets the stop flag (`nodes.stop`) before it imports its node module, and ends
with 0 at once if a signal came meanwhile; `spin.main` goes on from the same flag.
`command_line` ends `arm-control` on Ctrl-C with 130 and one line, as a command line does.
Nothing but the standard library is imported before that, and importing this module changes no
signal handling.

What `ros2 run` and `ros2 launch` start, lib/arm_control/<name> (`resource/ros2_run.sh`), blocks
both signals from exec until these handle them, so Python's own start-up is covered too; the
console scripts of bin/ started directly are not covered before this module runs.
"""

import importlib
import os
import signal
import sys

from .nodes import stop


def _node(module, function='main'):
    flag = stop.catch()
    main = getattr(importlib.import_module(f'arm_control.nodes.{module}'), function)
    if flag:                        # during the import: nothing has started, nothing to stop
        flag.release()              # a second signal must not kill the exit (`spin.main`)
        sys.exit(0)
    main()


def plant():
    """Run the plant node (`nodes.plant.main`)."""
    _node('plant')


def controller():
    """Run the controller node (`nodes.controller.main`)."""
    _node('controller')


def pd_controller():
    """Run the PD controller (`nodes.controller.pd_main`)."""
    _node('controller', 'pd_main')


def pid_controller():
    """Run the PID controller (`nodes.controller.pid_main`)."""
    _node('controller', 'pid_main')


def pdg_controller():
    """Run the PD + gravity compensation controller (`nodes.controller.pdg_main`)."""
    _node('controller', 'pdg_main')


def ctc_controller():
    """Run the computed torque controller (`nodes.controller.ctc_main`)."""
    _node('controller', 'ctc_main')


def reference():
    """Run the reference node (`nodes.reference.main`)."""
    _node('reference')


def recorder():
    """Run the recorder node (`nodes.recorder.main`)."""
    _node('recorder')


# the environment variables that set how many threads numpy's OpenBLAS runs
BLAS_THREADS = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS')


def one_blas_thread():
    """
    Run numpy's BLAS on one thread, unless the environment says how many (BLAS_THREADS).

    Called before numpy is imported. The products of `arm-control` are small (a regressor of
    tens of columns, a batch of 6 x 6 matrices), and OpenBLAS's threads, one per core, wait on
    each other when the cores are busy: identifying ur5_like from 60 s took 12.9 s with them
    and 6.1 s on one thread at a load of 8 on 2 cores.
    """
    if not any(name in os.environ for name in BLAS_THREADS):
        os.environ['OPENBLAS_NUM_THREADS'] = '1'


def cli():
    """
    Run `arm-control` (`command_line.main`); Ctrl-C ends it with exit code 130 and one line.

    numpy's BLAS runs on one thread unless the environment says otherwise (`one_blas_thread`).
    SIGTERM keeps its default action.
    """
    one_blas_thread()
    try:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, stop.SIGNALS)   # held by its ros2 wrapper
        from .cli.command_line import main
        status = main()
    except KeyboardInterrupt:
        print('arm-control: interrupted', file=sys.stderr)
        status = 130
    sys.exit(status)

"""Start, spin and stop a node the same way for every executable."""

import contextlib
import os
import re
import sys
import threading

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.clock import Clock, ClockType
from rclpy.experimental import EventsExecutor
from rclpy.signals import SignalHandlerOptions

from . import stop as stop_signals
from .executor import LoopExecutor
from ..params import schema

POLL = 0.1   # s: the longest a signal waits for the spin to notice it
FINISH = 5.0   # s: the longest the node's destruction may take before the process ends anyway


def main(make_node, args=None, events=False):
    """
    Spin the node `make_node()` until SIGINT (Ctrl-C) or SIGTERM.

    A bad parameter ends it with one line.

    The signals only set a flag (`stop.catch`) that the spin checks between callbacks (at least
    every POLL seconds of wall time: `_poll`): rclpy's own handling would raise
    KeyboardInterrupt wherever the signal lands, in the middle of a callback, a bag write or a
    destructor. The executables set that
    flag before they import the node (`arm_control.executables`): a signal that came before
    the spin ends it there, exit 0, the node destroyed if it was made. Once the spin has ended,
    later signals are ignored: Ctrl-C on `ros2 launch` gives each node two SIGINTs (the
    terminal's to the process group, and launch's own), and one that came while the process
    shuts down, after Python has put the default handlers back, killed it. A node still being
    destroyed FINISH seconds after the spin ended ends the process anyway (`_deadline`).

    Parameters
    ----------
    make_node : callable
        Builds the node, make_node(), once rclpy is initialized.
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).
    events : bool, optional
        Spin rclpy's EventsExecutor (C++, no wait set rebuilt in Python) instead of
        `LoopExecutor`: for a node that needs neither MessageInfo nor coroutine callbacks.

    Returns
    -------
    int
        The exit status: 0, or 2 for a configuration error.

    """
    name = os.path.basename(sys.argv[0])
    stop = stop_signals.catch()
    try:
        return 0 if stop else _spin(make_node, args, stop, name, events)
    finally:
        stop.release()


def _poll(node):
    """
    Give the node a wall-clock timer of POLL seconds, unless it has one that fires as often.

    A spin_once ends after any callback, so the spin checks the stop flag at least every POLL.
    rclpy's spin_once(timeout_sec) would do the same with a timer of its own, made, added to the
    wait set and destroyed at every call: at every wake-up of the loop. A timer on ROS time does
    not count: sim time may stand still.

    Parameters
    ----------
    node : rclpy.node.Node
        The node spun.

    """
    if not any(t.clock.clock_type == ClockType.STEADY_TIME and t.timer_period_ns <= POLL * 1e9
               for t in node.timers):
        node.create_timer(POLL, lambda: None, clock=Clock(clock_type=ClockType.STEADY_TIME))


def _spin(make_node, args, stop, name, events):
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except RCLError as err:     # e.g. a params file that is missing or not YAML
        reason = re.sub(r',? at /\S+', '', ' '.join(str(err).split()))
        print(f'{name}: error: {reason}', file=sys.stderr)
        return 2
    node, status = None, 0
    try:
        if stop:            # during rclpy.init: make no node (a recorder would open a bag)
            return 0
        node = make_node()
        executor = EventsExecutor() if events else LoopExecutor()
        executor.add_node(node)
        _poll(node)
        while not stop and rclpy.ok():
            # the EventsExecutor's spin_once() never returns for a steady timer alone
            executor.spin_once(timeout_sec=POLL) if events else executor.spin_once()
    except schema.ConfigError as err:
        print(f'{name}: error: {err}', file=sys.stderr)
        status = 2
    finally:
        with _deadline(name, 1 if sys.exc_info()[1] is not None else status):
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
    return status


@contextlib.contextmanager
def _deadline(name, status):
    """
    End the process with `status` if the block takes over FINISH seconds, and say so.

    rclpy's destroy_node has been seen to wait forever in the middleware (in rcl_node_fini),
    rarely: three times in some forty test runs of four nodes stopped together under load.
    The stop flag still holds the signals then, so without this no Ctrl-C would end the
    process, only SIGKILL. The node's own part (the recorder's bag closed, the controller's
    action server destroyed) takes well under a second.
    """
    timer = threading.Timer(FINISH, _abandon, (name, status))
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()


def _abandon(name, status):
    print(f'{name}: the node is still being destroyed {FINISH:g} s after the stop, in rclpy or '
          f'the middleware; exiting without waiting for it', file=sys.stderr, flush=True)
    sys.stdout.flush()
    os._exit(status)

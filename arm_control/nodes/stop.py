"""
SIGINT (Ctrl-C) and SIGTERM as a flag: how the node executables are told to stop.

Only the standard library is imported here, so an executable sets the flag before it imports
rclpy and the core (`arm_control.executables`). Importing this module changes nothing: the
handlers are set by `catch`, which only the executables call.
"""

import signal

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Flag:
    """
    The stop signals this process received, set by their handlers.

    A signal the process ignores at start (a background job's SIGINT) stays ignored. Both
    signals are unblocked once handled: the executables' `ros2 run` wrappers block them until
    Python can take them (`resource/ros2_run.sh`), so one that came in the meantime is
    delivered now.
    """

    def __init__(self):
        self.received = []
        self.handled = [sig for sig in SIGNALS if signal.getsignal(sig) is not signal.SIG_IGN]
        for sig in self.handled:
            signal.signal(sig, self._set)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, SIGNALS)

    def _set(self, signum, frame):
        self.received.append(signum)

    def __bool__(self):
        """
        Tell whether a stop signal came.

        Returns
        -------
        bool
            True once SIGINT or SIGTERM was received.

        """
        return bool(self.received)

    def release(self):
        """Ignore both signals from now on: a second Ctrl-C must not kill a node shutting down."""
        for sig in self.handled:
            signal.signal(sig, signal.SIG_IGN)


_flag = []


def catch():
    """
    Give the process's stop flag, setting the handlers at the first call.

    Returns
    -------
    Flag
        The same flag at every call: a process is stopped once.

    """
    if not _flag:
        _flag.append(Flag())
    return _flag[0]

"""How far a long offline run has got, on the terminal: the last line of stderr, rewritten."""

import sys
import time

AFTER = 1.0     # s of wall time before the line first shows: a short run shows none
EVERY = 0.5     # s of wall time between two updates


class Progress:
    """
    Show '<what>: t / T s simulated (wall s)' while a run goes on, and erase it at the end.

    Only on a terminal: in a pipe, a file or a test's capture it writes nothing, so what a
    command prints is the same with it or without. Used as a context manager, it gives the
    progress callback of `simulate.simulate`, or None where it shows nothing, and the line is
    erased however the run ends (done, an error, Ctrl-C).

    Parameters
    ----------
    what : str
        Who is running: the line's first word.
    seconds : float
        The run's length in simulated time (s).
    stream : file, optional
        Where the line goes; None: sys.stderr.

    """

    def __init__(self, what, seconds, stream=None):
        self.what, self.seconds = what, seconds
        self.stream = sys.stderr if stream is None else stream
        self.started = time.monotonic()
        self.due = self.started + AFTER
        self.shown = False

    def __enter__(self):
        return self if self.stream.isatty() else None

    def __exit__(self, *exc):
        if self.shown:
            self.stream.write('\r\033[K')
            self.stream.flush()

    def __call__(self, k, n):
        """Show step k of n, unless the last update was under EVERY s ago."""
        now = time.monotonic()
        if now >= self.due:
            self.stream.write(f'\r{self.what}: {self.seconds * k / n:.1f} / {self.seconds:g} s '
                              f'simulated ({now - self.started:.0f} s)\033[K')
            self.stream.flush()
            self.shown, self.due = True, now + EVERY

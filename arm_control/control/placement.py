"""
control.place in a Python process of its own, so that python-control never enters the caller's.

python-control takes 2 s or more of CPU and about 100 MB to import, holding the GIL for up to
0.1 s at a time while it does (the compiles of scipy.stats and matplotlib, which it imports).
A controller node that imported it at a gain change stopped its loop for those seconds; one that
imported it at start started 2.5 s later; one that imported it in a thread beside its loop left
gaps of 0.1 to 0.15 s between its commands. A `Placer` starts a child process at its first
call, which imports python-control and then places each set of poles it is sent; the caller
waits on a pipe (the GIL released), and the child runs on a core of its own when there is one.

The child reads one JSON line per request from its stdin and writes one per answer, floats
exact (JSON keeps a float's shortest repr); it ends when its stdin closes, which the end of the
parent process does whatever killed it. It runs in a session of its own, so that a Ctrl-C at
the terminal goes to the parent, not to it, and at the lowest priority (nice 19), so that its
seconds of import take no CPU from the loop on a busy machine.
"""

import atexit
import json
import os
import select
import subprocess
import sys
import threading

import numpy as np

TIMEOUT = 120.0     # s: the longest wait for the child's answer (its start included)


class Placer:
    """
    Place poles with `control.place` in a child process (module docstring).

    One child for the process, started at the first call (and again in a process forked from
    it); calls from several threads are served one at a time.
    """

    def __init__(self):
        self._child, self._pid, self._lock = None, None, threading.Lock()

    def __call__(self, A, B, poles):
        """
        Give control.place(A, B, poles), computed in the child process.

        Parameters
        ----------
        A : array_like, shape (m, m)
            The state matrix.
        B : array_like, shape (m, k)
            The input matrix.
        poles : array_like, shape (m,)
            The closed-loop eigenvalues wanted, real or complex.

        Returns
        -------
        ndarray, shape (k, m)
            The state feedback K of u = -K x, real (the real part of control.place's).

        Raises
        ------
        ValueError
            What control.place raised for these poles, or that the child process failed.

        """
        poles = np.asarray(poles, complex)
        request = json.dumps({'A': np.asarray(A, float).tolist(),
                              'B': np.asarray(B, float).tolist(),
                              'poles': [[p.real, p.imag] for p in poles.tolist()]})
        with self._lock:
            answer = self._ask(request)
        if 'error' in answer:
            raise ValueError(answer['error'])
        return np.array(answer['K'], float)

    def _ask(self, request):
        if self._child is None or self._child.poll() is not None or self._pid != os.getpid():
            self._start()
        try:
            self._child.stdin.write(request + '\n')
            self._child.stdin.flush()
            ready, _, _ = select.select([self._child.stdout], [], [], TIMEOUT)
            line = self._child.stdout.readline() if ready else ''
        except OSError as err:      # the child is gone: a broken pipe
            line, why = '', str(err)
        else:
            why = 'no answer' if not ready else 'it ended'
        if not line:
            self.close()
            raise ValueError(f'the process placing the poles with python-control failed '
                             f'({why})')
        return json.loads(line)

    def _start(self):
        path = os.pathsep.join(p for p in sys.path if p)     # the caller's arm_control
        self._child = subprocess.Popen(
            [sys.executable, '-c', 'from arm_control.control import placement; placement.serve()'],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, start_new_session=True,
            env={**os.environ, 'PYTHONPATH': path})
        self._pid = os.getpid()
        atexit.register(self.close)

    def close(self):
        """End the child process, if any: its stdin closed, then killed if it lingers."""
        child, self._child = self._child, None
        if child is None or self._pid != os.getpid():
            return
        for pipe in (child.stdin, child.stdout):
            try:
                pipe.close()
            except OSError:
                pass
        try:
            child.wait(timeout=5)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def serve(stdin=sys.stdin, stdout=sys.stdout):
    """
    Answer a `Placer`'s requests until stdin closes: the child process's main.

    Parameters
    ----------
    stdin : file, optional
        The requests, one JSON line each: A, B and the poles as [real, imaginary] pairs.
    stdout : file, optional
        The answers, one JSON line each: K, or the error control.place raised.

    """
    os.nice(19)     # the loop's processes first: the import takes seconds of CPU
    import control
    for line in stdin:
        r = json.loads(line)
        poles = [complex(re, im) if im else re for re, im in r['poles']]   # as the caller's
        try:
            answer = {'K': np.real(control.place(np.array(r['A']), np.array(r['B']),
                                                 poles)).tolist()}
        except ValueError as err:
            answer = {'error': str(err)}
        stdout.write(json.dumps(answer) + '\n')
        stdout.flush()

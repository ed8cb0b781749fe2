"""
Joint-space references q_d(t), q_d'(t), q_d''(t) for the arm controllers.

Step, Sine and Trajectory all expose ``sample(t) -> Sample``, t in seconds. Step and Sine may
be a batch of B references (parameters of shape (B, n)) sampling to arrays of shape (B, n), one
row per scenario of a batched simulation; `batch_shape` is () or (B,). Trajectory samples a
list of waypoints by the rules of the ros2_controllers joint_trajectory_controller: the
interpolation degree follows the fields given (positions only: linear; with velocities: cubic
Hermite; with accelerations too: quintic), time is absolute (point k is reached at
t0 + times[k]) and the last point is held. sine_points turns a Sine into such waypoints, which is
how a sine is published as a JointTrajectory.
"""

import math
from itertools import repeat

import numpy as np

from ..model import arrays
from .sample import MAX_POINTS, Sample, finite_float, rows
from .trajectory import Trajectory

__all__ = ['MAX_POINTS', 'Sample', 'Sine', 'Step', 'Trajectory', 'sample_run', 'sine_points']

# the states `sample_run` samples at once: 100 s of one arm at 1 kHz, 390 steps of a batch of
# 256 scenarios each with its own reference (4 series of BLOCK states: 19 MB for 6 joints,
# twice that while a batch's `Stacked` joins its references')
BLOCK = 100_000


def _common_shape(**shapes):
    """Broadcast named shapes, (n,) or (B, n); ValueError names them otherwise."""
    return arrays.common_shape('batch sizes differ', 2, **shapes)


class Step:
    """
    Step reference: q_d = initial before t0 and target from t0 on, q_d' = q_d'' = 0.

    Parameters
    ----------
    target : float or array_like, shape (n,) or (B, n)
        q_d from t0 on (rad); shape (B, n) for a batch.
    t0 : float, optional
        Time of the step (s), shared by a batch.
    initial : array_like, shape (n,) or (B, n), optional
        q_d before t0 (rad); default target (a constant reference).

    Examples
    --------
    >>> step = Step([0.5, -0.5], t0=1.0, initial=[0.0, 0.0])
    >>> step.sample(0.5).q, step.sample(1.0).q
    (array([0., 0.]), array([ 0.5, -0.5]))

    """

    times_at_once = True    # `sample` takes an array of times too (`sample_run`)

    def __init__(self, target, t0=0.0, initial=None):
        self.target = np.atleast_1d(rows('target', target))
        self.n = self.target.shape[-1]
        self.t0 = finite_float('t0', t0)
        if initial is None:
            self.initial = self.target
        else:
            initial = np.atleast_1d(rows('initial', initial))
            if initial.shape[-1] != self.n:
                raise ValueError(f'initial has shape {initial.shape}, expected ({self.n},) '
                                 f'like target')
            shape = _common_shape(target=self.target.shape, initial=initial.shape)
            self.target, self.initial = (np.broadcast_to(x, shape).copy()
                                         for x in (self.target, initial))
        self.batch_shape = self.target.shape[:-1]

    def sample(self, t):
        """
        Sample the step.

        Parameters
        ----------
        t : float or ndarray
            Time (s). An array of times of shape (m, 1) (of a batch: (m, 1, 1)) gives a Sample of
            arrays of shape (m, n) (or (m, B, n)).

        Returns
        -------
        sample.Sample
            q_d (rad), q_d' (rad/s), q_d'' (rad/s^2).

        """
        if isinstance(t, np.ndarray):
            q = np.where(t >= self.t0, self.target, self.initial)
        else:
            q = (self.target if t >= self.t0 else self.initial).copy()
        return Sample(q, np.zeros(q.shape), np.zeros(q.shape))


class Sine:
    """
    Sine reference q_d = A sin(w t + phi) + offset, with its exact derivatives.

    Each parameter is a scalar or a per-joint sequence; all sequences must have the same length,
    which is the joint count n (n = 1 if every parameter is a scalar). For a batch of B sines
    give any parameter as an array of shape (B, n); the others are shared.

    Parameters
    ----------
    amplitude : float or array_like, shape (n,) or (B, n)
        A (rad).
    omega : float or array_like, shape (n,) or (B, n)
        Angular frequency w (rad/s).
    phase : float or array_like, shape (n,) or (B, n), optional
        phi (rad).
    offset : float or array_like, shape (n,) or (B, n), optional
        Constant added to q_d (rad).

    Examples
    --------
    A quarter period in, a sine of 0.2 rad at 2 rad/s is at its top and turns back:

    >>> sine = Sine(amplitude=0.2, omega=2.0)
    >>> s = sine.sample(np.pi / 4)
    >>> float(s.q[0]), round(float(s.dq[0]), 12), float(s.ddq[0])
    (0.2, 0.0, -0.8)

    """

    times_at_once = True    # `sample` takes an array of times too (`sample_run`)

    def __init__(self, amplitude, omega, phase=0.0, offset=0.0):
        raw = {'amplitude': amplitude, 'omega': omega, 'phase': phase, 'offset': offset}
        given = {name: rows(name, value) for name, value in raw.items()}
        per_joint = {name: x.shape[-1] for name, x in given.items() if x.ndim}
        if len(set(per_joint.values())) > 1:
            raise ValueError(f'per-joint parameters differ in length: {per_joint}')
        self.n = next(iter(per_joint.values()), 1)
        shape = _common_shape(**{name: x.shape for name, x in given.items() if x.ndim}) \
            if per_joint else (self.n,)
        self.batch_shape = shape[:-1]
        self.amplitude, self.omega, self.phase, self.offset = (
            np.broadcast_to(x, shape).copy() for x in given.values())
        self._a_omega, self._minus_omega2 = self.amplitude * self.omega, -self.omega ** 2

    def sample(self, t):
        """
        Sample the sine and its exact derivatives.

        Parameters
        ----------
        t : float or ndarray
            Time (s). An array of times of shape (m, 1) (of a batch: (m, 1, 1)) gives a Sample of
            arrays of shape (m, n) (or (m, B, n)).

        Returns
        -------
        sample.Sample
            q_d (rad), q_d' (rad/s), q_d'' (rad/s^2).

        """
        angle = self.omega * t + self.phase
        a_sin = self.amplitude * np.sin(angle)
        return Sample(a_sin + self.offset, self._a_omega * np.cos(angle),
                      self._minus_omega2 * a_sin)


def sample_run(reference, t, shape):
    """
    Sample a reference at each time of a run.

    Parameters
    ----------
    reference : Step, Sine or Trajectory
        Any object with ``sample(t) -> Sample``.
    t : ndarray, shape (N,)
        The run's times (s).
    shape : tuple of int
        The shape of the run's states, (n,) or (B, n).

    Returns
    -------
    samples : iterator of sample.Sample
        The Samples one by one.
    q, dq : ndarray, shape (N,) + shape
        q_d (rad) and q_d' (rad/s), complete once every Sample has been taken.

    Notes
    -----
    A reference whose `sample` takes an array of times (`times_at_once`: Step, Sine,
    Trajectory, a batch's `Stacked`) is sampled `BLOCK` states at a time (BLOCK / B times of a
    batch of B references), as the run reaches them; it does the same arithmetic on each
    element as on one time, so the numbers are those of sampling one time at a time. Any other
    reference is sampled one time at a time.

    """
    q, dq = np.empty(t.shape + shape), np.empty(t.shape + shape)
    if getattr(reference, 'times_at_once', False):
        step = max(1, BLOCK // math.prod(getattr(reference, 'batch_shape', ())))

        def blocks():
            """Sample a block of times at once, filling q and dq."""
            for k in range(0, t.size, step):
                s = reference.sample(t[k:k + step].reshape((-1,) + (1,) * len(shape)))
                q[k:k + step], dq[k:k + step] = s.q, s.dq
                yield from map(Sample, s.q, s.dq, s.ddq,
                               repeat(None) if s.effort is None else s.effort)
        return blocks(), q, dq

    def one_by_one():
        """Sample one time after the other, filling q and dq."""
        for k, t_k in enumerate(t.tolist()):
            ref = reference.sample(t_k)
            q[k], dq[k] = ref.q, ref.dq
            yield ref
    return one_by_one(), q, dq


def sine_points(amplitude, omega, phase=0.0, offset=0.0, duration=10.0, dt=0.01):
    """
    Sample a Sine densely, as waypoints for a quintic Trajectory (or a JointTrajectory).

    The points are at times k dt for k = 0, ..., round(duration / dt), so the last one is at
    duration (rounded to a whole number of steps).

    Parameters
    ----------
    amplitude, omega, phase, offset : float or array_like, shape (n,)
        The sine's, as for Sine (rad, rad/s, rad, rad).
    duration : float, optional
        The last point's time (s), >= 0.
    dt : float, optional
        The time between points (s), > 0.

    Returns
    -------
    times : ndarray, shape (m,)
        Time from start of each point (s).
    positions, velocities, accelerations : ndarray, shape (m, n)
        q_d (rad), q_d' (rad/s), q_d'' (rad/s^2) at those times.

    Examples
    --------
    >>> times, q, dq, ddq = sine_points(0.2, 2.0, duration=1.0, dt=0.5)
    >>> times, q.shape
    (array([0. , 0.5, 1. ]), (3, 1))

    """
    duration, dt = finite_float('duration', duration), finite_float('dt', dt)
    if duration < 0 or dt <= 0:
        raise ValueError(f'need duration >= 0 and dt > 0, got duration={duration}, dt={dt}')
    times = np.arange(round(duration / dt) + 1) * dt
    s = Sine(amplitude, omega, phase, offset).sample(times[:, np.newaxis])
    return times, s.q, s.dq, s.ddq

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

from bisect import bisect_right
from typing import NamedTuple

import numpy as np

from . import batch

# The most points a trajectory may have: a JointTrajectory beyond it is refused by the controller
# and a reference of more is refused as a parameter. 20,000 points are 200 s of a sine at the
# reference node's 0.01 s; they bound what one message may make a node allocate.
MAX_POINTS = 20_000


class Sample(NamedTuple):
    """
    Reference at one instant: q_d, q_d', q_d'' (float ndarrays of shape (n,) or (B, n)), and a
    feed-forward effort added to the law's torque (a trajectory's `effort`; None: none).
    """

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    effort: np.ndarray = None


def _finite(name, value):
    """Return value as a finite float."""
    value = float(value)
    if not np.isfinite(value):
        raise ValueError(f'{name} must be finite, got {value}')
    return value


def _vector(name, value, n=None):
    """Return value (a scalar or a sequence) as a finite 1-D float array, of length n if given."""
    x = np.atleast_1d(np.asarray(value, dtype=float))
    if x.ndim != 1 or x.size == 0 or (n is not None and x.size != n):
        expected = f'shape ({n},)' if n is not None else 'a scalar or a non-empty 1-D sequence'
        raise ValueError(f'{name} has shape {x.shape}, expected {expected}')
    if not np.all(np.isfinite(x)):
        raise ValueError(f'{name} contains non-finite values: {x}')
    return x


def _rows(name, value):
    """Return value as a finite float array of shape (), (n,) or (B, n)."""
    x = np.asarray(value, dtype=float)
    if x.ndim > 2 or x.size == 0:
        raise ValueError(f'{name} has shape {x.shape}, expected a scalar, (n,) or (B, n)')
    if not np.all(np.isfinite(x)):
        raise ValueError(f'{name} contains non-finite values: {x}')
    return x


def _points(name, value, m, n=None):
    """Return value as a finite (m, n) float array: one row per trajectory point."""
    x = np.asarray(value, dtype=float)
    if x.ndim != 2:
        raise ValueError(f'{name} must be 2-D (points x joints), got shape {x.shape}')
    if x.shape[0] != m:
        raise ValueError(f'{name} has {x.shape[0]} rows but times has {m} points')
    if n is not None and x.shape[1] != n:
        raise ValueError(f'{name} has {x.shape[1]} columns but positions has {n} joints')
    bad = np.argwhere(~np.isfinite(x))
    if bad.size:
        raise ValueError(f'{name}[{bad[0][0]}, {bad[0][1]}] is not finite')
    return x


def _common_shape(**shapes):
    """The broadcast of named shapes, (n,) or (B, n); ValueError names them otherwise."""
    return batch.common_shape('batch sizes differ', 2, **shapes)


class Step:
    """
    Step reference: q_d = initial before t0 and target from t0 on, q_d' = q_d'' = 0.

    Parameters
    ----------
    target : q_d from t0 on, scalar or shape (n,); shape (B, n) for a batch
    t0 : time of the step (s), shared by a batch
    initial : q_d before t0, shape (n,) (or (B, n)); default target (constant reference)
    """

    def __init__(self, target, t0=0.0, initial=None):
        self.target = np.atleast_1d(_rows('target', target))
        self.n = self.target.shape[-1]
        self.t0 = _finite('t0', t0)
        if initial is None:
            self.initial = self.target
        else:
            initial = np.atleast_1d(_rows('initial', initial))
            if initial.shape[-1] != self.n:
                raise ValueError(f'initial has shape {initial.shape}, expected ({self.n},) '
                                 f'like target')
            shape = _common_shape(target=self.target.shape, initial=initial.shape)
            self.target, self.initial = (np.broadcast_to(x, shape).copy()
                                         for x in (self.target, initial))
        self.batch_shape = self.target.shape[:-1]

    def sample(self, t):
        """
        Return the reference at time t (s).

        t may also be an array of times, of shape (m, 1) (of a batch: (m, 1, 1)), as for Sine.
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
    amplitude : A (rad)
    omega : angular frequency w (rad/s)
    phase : phi (rad)
    offset : constant added to q_d (rad)
    """

    def __init__(self, amplitude, omega, phase=0.0, offset=0.0):
        raw = {'amplitude': amplitude, 'omega': omega, 'phase': phase, 'offset': offset}
        given = {name: _rows(name, value) for name, value in raw.items()}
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
        Return the reference at time t (s).

        t may also be an array of shape (m, 1), giving a Sample of (m, n) arrays (of a batch:
        t of shape (m, 1, 1) gives (m, B, n)).
        """
        angle = self.omega * t + self.phase
        a_sin = self.amplitude * np.sin(angle)
        return Sample(a_sin + self.offset, self._a_omega * np.cos(angle),
                      self._minus_omega2 * a_sin)


def sample_run(reference, t, shape):
    """
    The reference at each time of `t` (shape (N,)) for a run whose states have `shape`: the
    Samples one by one, and q_d, q_d' as arrays of shape (N,) + shape.

    Step and Sine are sampled at all times at once (their `sample` takes an array of times and
    does the same arithmetic on each element as on one time, so the numbers are those of
    sampling one time at a time); any other reference one time at a time, as the run asks for
    them. The arrays are complete once every Sample has been taken.
    """
    q, dq = np.empty(t.shape + shape), np.empty(t.shape + shape)
    if isinstance(reference, (Step, Sine)):
        s = reference.sample(t.reshape((-1,) + (1,) * len(shape)))
        q[...], dq[...] = s.q, s.dq
        return map(Sample, s.q, s.dq, s.ddq), q, dq

    def one_by_one():
        for k, t_k in enumerate(t.tolist()):
            ref = reference.sample(t_k)
            q[k], dq[k] = ref.q, ref.dq
            yield ref
    return one_by_one(), q, dq


def sine_points(amplitude, omega, phase=0.0, offset=0.0, duration=10.0, dt=0.01):
    """
    Sample a Sine densely, as waypoints for a quintic Trajectory (or a JointTrajectory).

    The parameters of the sine are those of Sine. The points are at times k dt for
    k = 0, ..., round(duration / dt), so the last one is at duration (rounded to a whole
    number of steps).

    Returns
    -------
    times : shape (m,), time from start of each point (s)
    positions, velocities, accelerations : shape (m, n), q_d, q_d', q_d'' at those times
    """
    duration, dt = _finite('duration', duration), _finite('dt', dt)
    if duration < 0 or dt <= 0:
        raise ValueError(f'need duration >= 0 and dt > 0, got duration={duration}, dt={dt}')
    times = np.arange(round(duration / dt) + 1) * dt
    s = Sine(amplitude, omega, phase, offset).sample(times[:, np.newaxis])
    return times, s.q, s.dq, s.ddq


class Trajectory:
    """
    Waypoint trajectory sampled as joint_trajectory_controller does.

    Parameters
    ----------
    times : shape (m,), time from start of each point (s): finite, >= 0, strictly increasing
    positions : shape (m, n), q at each point
    velocities : shape (m, n), q' at each point; optional, makes the segments cubic Hermite
    accelerations : shape (m, n), q'' at each point; optional (needs velocities), makes the
        segments quintic
    effort : shape (m, n), a feed-forward torque at each point (N m); optional, interpolated
        linearly (as joint_trajectory_controller does) and held outside the points; the start
        state has none
    t0 : start time of the trajectory (s); point k is reached at t0 + times[k]
    start : Sample, the state at t0. If given and times[0] > 0, q_d goes from start to the
        first point with the same interpolation degree (a linear segment uses only start.q);
        otherwise the first point is held until it is reached.

    Attributes
    ----------
    n : joint count
    degree : 1, 3 or 5, the interpolation degree given by the fields
    end_time : t0 + times[-1] (s)

    Before t0 (or before the first point, without start) the first knot's position is held with
    zero velocity and acceleration, as the last point is held after end_time. Exactly on a point,
    q and the derivatives given are that point's values; a derivative not given comes from the
    segment that starts there (zero at the last point).
    """

    batch_shape = ()    # one trajectory; a batch of B scenarios shares it

    def __init__(self, times, positions, velocities=None, accelerations=None, t0=0.0,
                 start=None, effort=None):
        times = np.asarray(times, dtype=float)
        if times.ndim != 1 or times.size == 0:
            raise ValueError(f'times must be a non-empty 1-D array, got shape {times.shape}')
        if times.size > MAX_POINTS:
            raise ValueError(f'{times.size} points, more than the {MAX_POINTS} a trajectory '
                             f'may have')
        for fault, bad in (('is not finite', ~np.isfinite(times)), ('is negative', times < 0),
                           ('is not greater than the time before', np.append(
                               False, ~(times[1:] > times[:-1])))):
            if bad.any():
                k = int(np.argmax(bad))
                raise ValueError(f'times[{k}] = {times[k]} {fault}' + (
                    f' ({times[k - 1]})' if fault.endswith('before') else ''))
        if accelerations is not None and velocities is None:
            raise ValueError('accelerations given without velocities')
        m = times.size
        q = _points('positions', positions, m)
        self.n = n = q.shape[1]
        self.degree = 1 if velocities is None else 3 if accelerations is None else 5
        v = np.zeros((m, n)) if velocities is None else _points('velocities', velocities, m, n)
        a = (np.zeros((m, n)) if accelerations is None
             else _points('accelerations', accelerations, m, n))
        f = None if effort is None else _points('effort', effort, m, n)
        t0 = _finite('t0', t0)
        knots = t0 + times
        self._last = (q[-1], v[-1], a[-1])
        if start is not None:
            q_s = _vector('start.q', start.q, n)
            v_s = _vector('start.dq', start.dq, n) if self.degree >= 3 else np.zeros(n)
            a_s = _vector('start.ddq', start.ddq, n) if self.degree == 5 else np.zeros(n)
            if times[0] > 0:
                knots = np.concatenate(([t0], knots))
                q, v, a = np.vstack((q_s, q)), np.vstack((v_s, v)), np.vstack((a_s, a))
                f = None if f is None else np.vstack((np.zeros(n), f))
        self.end_time = float(knots[-1])
        self._knots = knots.tolist()
        self._q_first = q[0]
        c = self._coefficients(self.degree, np.diff(knots)[:, np.newaxis], q, v, a)
        k = np.arange(self.degree + 1)[:, np.newaxis]
        self._powers = k.ravel()
        self._c = c
        self._c1 = (k * c)[:, 1:]
        self._c2 = (k * (k - 1) * c)[:, 2:]
        self._effort = None if f is None else (f, self._coefficients(1, np.diff(knots)[:, None],
                                                                     f, f, f))

    @staticmethod
    def _coefficients(degree, h, q, v, a):
        """
        Return the polynomial coefficients of each segment in the local time tau = t - t_k.

        Returns an array of shape (segments, degree + 1, n): q(tau) = sum_j c[:, j] tau^j.
        """
        dq = np.diff(q, axis=0)
        q0, v0, a0, v1, a1 = q[:-1], v[:-1], a[:-1], v[1:], a[1:]
        if degree == 1:
            c = [q0, dq / h]
        elif degree == 3:
            c = [q0, v0, (3 * dq - (2 * v0 + v1) * h) / h ** 2, (-2 * dq + (v0 + v1) * h) / h ** 3]
        else:
            c = [q0, v0, a0 / 2,
                 (20 * dq - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h ** 2) / (2 * h ** 3),
                 (-30 * dq + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h ** 2) / (2 * h ** 4),
                 (12 * dq - 6 * (v1 + v0) * h + (a1 - a0) * h ** 2) / (2 * h ** 5)]
        return np.stack(c, axis=1)

    def sample(self, t):
        """Return the reference at time t (s)."""
        if t < self._knots[0]:
            return Sample(self._q_first.copy(), np.zeros(self.n), np.zeros(self.n),
                          self._held_effort(0))
        if t >= self.end_time:
            if t == self.end_time:
                return Sample(*(x.copy() for x in self._last), self._held_effort(-1))
            return Sample(self._last[0].copy(), np.zeros(self.n), np.zeros(self.n),
                          self._held_effort(-1))
        i = bisect_right(self._knots, t) - 1
        tau = t - self._knots[i]
        p = tau ** self._powers
        effort = None if self._effort is None else \
            self._effort[1][i, 0] + tau * self._effort[1][i, 1]
        return Sample(p @ self._c[i], p[:-1] @ self._c1[i], p[:-2] @ self._c2[i], effort)

    def _held_effort(self, k):
        return None if self._effort is None else self._effort[0][k].copy()

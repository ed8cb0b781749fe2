"""
A waypoint trajectory sampled by the rules of ros2_controllers' joint_trajectory_controller.

The interpolation degree follows the fields given (positions only: linear; with velocities:
cubic Hermite; with accelerations too: quintic), time is absolute (point k is reached at
t0 + times[k]) and the last point is held. Imported as `signals.Trajectory`.
"""

from bisect import bisect_right

import numpy as np

from .sample import MAX_POINTS, Sample, finite_float, vector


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


class Trajectory:
    """
    Waypoint trajectory sampled as joint_trajectory_controller does.

    Parameters
    ----------
    times : array_like, shape (m,)
        Time from start of each point (s): finite, >= 0, strictly increasing.
    positions : array_like, shape (m, n)
        q at each point (rad).
    velocities : array_like, shape (m, n), optional
        q' at each point (rad/s); makes the segments cubic Hermite.
    accelerations : array_like, shape (m, n), optional
        q'' at each point (rad/s^2; needs velocities); makes the segments quintic.
    t0 : float, optional
        Start time of the trajectory (s); point k is reached at t0 + times[k].
    start : sample.Sample, optional
        The state at t0. If given and times[0] > 0, q_d goes from start to the first point with
        the same interpolation degree (a linear segment uses only start.q); otherwise the first
        point is held until it is reached.
    effort : array_like, shape (m, n), optional
        A feed-forward torque at each point (N m), interpolated linearly (as
        joint_trajectory_controller does) and held outside the points; the start state has
        none.

    Attributes
    ----------
    n : int
        Joint count.
    degree : {1, 3, 5}
        The interpolation degree given by the fields.
    end_time : float
        t0 + times[-1] (s).

    Raises
    ------
    ValueError
        Times not finite, negative or not increasing, more than MAX_POINTS points, or fields of
        the wrong shape, naming them.

    Notes
    -----
    Before t0 (or before the first point, without start) the first knot's position is held with
    zero velocity and acceleration, as the last point is held after end_time. Exactly on a point,
    q and the derivatives given are that point's values; a derivative not given comes from the
    segment that starts there (zero at the last point).

    Examples
    --------
    From 0 to 1 rad in 2 s with zero velocity at both ends (a cubic): half way at 1 s, at the
    cubic's top speed 3/2 * 1 rad / 2 s:

    >>> traj = Trajectory([0.0, 2.0], [[0.0], [1.0]], [[0.0], [0.0]])
    >>> traj.degree, traj.end_time
    (3, 2.0)
    >>> s = traj.sample(1.0)
    >>> float(s.q[0]), float(s.dq[0])
    (0.5, 0.75)

    """

    batch_shape = ()    # one trajectory; a batch of B scenarios shares it
    times_at_once = True    # `sample` takes an array of times too (`signals.sample_run`)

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
        t0 = finite_float('t0', t0)
        knots = t0 + times
        self._last = (q[-1], v[-1], a[-1])
        if start is not None:
            q_s = vector('start.q', start.q, n)
            v_s = vector('start.dq', start.dq, n) if self.degree >= 3 else np.zeros(n)
            a_s = vector('start.ddq', start.ddq, n) if self.degree == 5 else np.zeros(n)
            if times[0] > 0:
                knots = np.concatenate(([t0], knots))
                q, v, a = np.vstack((q_s, q)), np.vstack((v_s, v)), np.vstack((a_s, a))
                f = None if f is None else np.vstack((np.zeros(n), f))
        self.end_time = float(knots[-1])
        self._knots = knots.tolist()
        self._q_first = q[0]
        h = np.diff(knots)[:, np.newaxis]
        c = self._coefficients(self.degree, h, q, v, a)
        # per segment and power j of tau: the coefficients of q_d, q_d', q_d'' (and of the
        # effort, a line), zero past a polynomial's degree (the rolls bring 0 c_0 and 0 c_1
        # round to the top): (degree + 1, segments, 3 or 4, n)
        k = np.arange(self.degree + 1)[:, np.newaxis]
        rows = [c, np.roll(k * c, -1, axis=1), np.roll(k * (k - 1) * c, -2, axis=1)]
        if f is not None:
            rows.append(np.zeros_like(c))
            rows[3][:, :2] = self._coefficients(1, h, f, f, f)
        self._c = np.stack(rows, axis=2).swapaxes(0, 1).copy()
        self._effort = f

    @staticmethod
    def _coefficients(degree, h, q, v, a):
        """
        Return the polynomial coefficients of each segment in the local time tau = t - t_k.

        An array of shape (segments, degree + 1, n): q(tau) = sum_j c[:, j] tau^j.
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
        """
        Sample the trajectory.

        Parameters
        ----------
        t : float or ndarray
            Time (s). An array of times of shape (m, 1) (for a batch that shares the trajectory:
            (m, 1, 1)) gives a Sample of arrays of shape (m, n) (or (m, 1, n)), each time's row
            the numbers of sampling that time alone.

        Returns
        -------
        sample.Sample
            q_d (rad), q_d' (rad/s), q_d'' (rad/s^2), shape (n,), and the effort (N m) if the
            trajectory has one.

        """
        if np.ndim(t):
            return self._sample_times(np.asarray(t, float))
        if t < self._knots[0]:
            return Sample(self._q_first.copy(), np.zeros(self.n), np.zeros(self.n),
                          self._held_effort(0))
        if t >= self.end_time:
            if t == self.end_time:
                return Sample(*(x.copy() for x in self._last), self._held_effort(-1))
            return Sample(self._last[0].copy(), np.zeros(self.n), np.zeros(self.n),
                          self._held_effort(-1))
        i = bisect_right(self._knots, t) - 1
        return self._on_segments(i, np.array(t - self._knots[i]))   # 0-d: faster products

    def _on_segments(self, i, tau):
        """
        Evaluate segment i at its local time tau, or segments i (m,) at times tau (m, 1, 1).

        By Horner's rule on the coefficients of q_d, q_d', q_d'' (and the effort) at once:
        products and sums of arrays, so one time and many get the same numbers.
        """
        c = self._c[:, i]
        y = c[-1]
        for c_j in c[-2::-1]:
            y = y * tau + c_j
        y = y if y.ndim == 2 else y.swapaxes(0, 1)     # (3 or 4, n) or (3 or 4, m, n)
        return Sample(y[0], y[1], y[2], None if self._effort is None else y[3])

    def _sample_times(self, t):
        """Give `sample` at the times t (..., 1), the cases of one time as masks."""
        if t.shape[-1] != 1:
            raise ValueError(f'times of shape (m, 1) or (m, 1, 1), got shape {t.shape}')
        flat, n = t.reshape(-1), self.n
        knots = np.array(self._knots)
        before, end = flat < knots[0], flat == self.end_time
        inside = ~before & (flat < self.end_time)
        after = ~(before | inside | end)
        q, dq, ddq = np.zeros((flat.size, n)), np.zeros((flat.size, n)), np.zeros((flat.size, n))
        q[before], q[end], q[after] = self._q_first, self._last[0], self._last[0]
        dq[end], ddq[end] = self._last[1], self._last[2]
        effort = None if self._effort is None else np.empty((flat.size, n))
        if effort is not None:
            effort[before], effort[end | after] = self._effort[0], self._effort[-1]
        if inside.any():
            i = np.searchsorted(knots, flat[inside], side='right') - 1     # bisect_right's
            s = self._on_segments(i, (flat[inside] - knots[i])[:, np.newaxis, np.newaxis])
            q[inside], dq[inside], ddq[inside] = s.q, s.dq, s.ddq
            if effort is not None:
                effort[inside] = s.effort
        shape = t.shape[:-1] + (n,)
        return Sample(q.reshape(shape), dq.reshape(shape), ddq.reshape(shape),
                      None if effort is None else effort.reshape(shape))

    def _held_effort(self, k):
        """Give the effort of point k, held (None without effort)."""
        return None if self._effort is None else self._effort[k].copy()

"""
The trajectories a `tracking.Tracker` takes: checked whole when they arrive, started at a state.

They follow joint_trajectory_controller's rules:

- a trajectory is checked whole when it arrives (joints, field lengths, times, finite values);
  a refused one leaves no trace;
- one that ends before the last state is refused;
- the latest one accepted starts at the next state: at its header stamp, or at that state if
  the stamp is zero; it is interpolated from the measured state (`reference.Trajectory`'s
  start) and its last point is held; one that would end before that state is refused then, and
  the current one goes on;
- a trajectory names each joint once and no other, but for a mimic joint of the URDF, whose
  values are left out: it follows its joint (a value that disagrees is warned of);
- each one accepted is reported at info (its joints, points and duration); a message identical
  to the trajectory in hand changes nothing and is only counted: it is a latched topic's
  repeat (the reference node sends its trajectory again to each subscriber that joins, while
  no other node publishes trajectories: `resend`).
"""

import numpy as np

from . import cdr, reference
from .joint_messages import mimic_deviation, trajectory_arrays


MIMIC_TOLERANCE = 1e-9      # a mimic joint's position this far from what it follows: no warning


def _same(a, b):
    return a is b or (a is not None and b is not None and np.array_equal(a, b))


class TrajectoryIntake:
    """
    The trajectory half of `tracking.Tracker`, which holds the stream's state it works on.

    It uses the Tracker's `joints`, `mimic`, `counts`, `note`, `epoch_ns`, `last_ns` and
    `reference`, and keeps the trajectories as (message, arrays) in `pending` (accepted,
    starting at the next state) and `current` (followed now).
    """

    def trajectory(self, msg):
        """
        Take a trajectory; it starts at the next state.

        Parameters
        ----------
        msg : cdr.JointTrajectory
            The trajectory as read.

        Raises
        ------
        ValueError
            Naming what is wrong; a refused trajectory leaves no trace.

        """
        latest = self.pending or self.current
        if latest is not None and self._identical(latest[0], msg):
            self.counts['repeated trajectory'] += 1     # the reference node's, to a new
            return                                      # subscriber: nothing to log
        arrays = trajectory_arrays(msg, self.joints, self.mimic)
        times, positions, velocities, accelerations, effort = arrays
        reference.Trajectory(times, positions, velocities, accelerations, effort=effort)
        if msg.stamp_ns and self.last_ns is not None:   # a zero stamp starts at the next state
            late = (self.last_ns - msg.stamp_ns) * 1e-9 - times[-1]
            if late > 0:
                raise ValueError(f'it ends {late:.3f} s before the last state')
        self.pending = (msg, arrays)
        self.note('info', 'accepted trajectory', f'trajectory accepted: {len(times)} point(s) '
                  f'for {self.joints}, ending {times[-1]:g} s after its start, ' + (
                      f'starting at its stamp {msg.stamp_ns * 1e-9:.9f} s' if msg.stamp_ns else
                      'starting at the next state'))
        for joint, followed, deviation in mimic_deviation(msg, self.mimic):
            if deviation > MIMIC_TOLERANCE:
                self.note('warning', 'mimic', f'{joint} follows {followed} (a mimic joint): '
                          f'its positions, up to {deviation:.3g} from that, are ignored')

    @staticmethod
    def _identical(a, b):
        return (a.stamp_ns == b.stamp_ns and list(a.joint_names) == list(b.joint_names) and
                all(_same(getattr(a, f), getattr(b, f)) for f in ('times', *cdr.FIELDS)))

    def _start_pending(self, t, q, dq):
        """Start the latest trajectory: a zero stamp starts now, from the measured state."""
        (msg, arrays), self.pending = self.pending, None
        times, positions, velocities, accelerations, effort = arrays
        t0 = t if msg.stamp_ns == 0 else (msg.stamp_ns - self.epoch_ns) * 1e-9
        if t0 + times[-1] < t:
            self.note('error', 'refused trajectory', f'trajectory refused: it ends '
                      f'{t - t0 - times[-1]:.3f} s before this state, keeping the current one')
            return
        self.current = (msg, arrays)
        self.reference = reference.Trajectory(
            times, positions, velocities, accelerations, t0=t0, effort=effort,
            start=reference.Sample(q, dq, np.zeros_like(q)))

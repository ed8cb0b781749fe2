"""
The controller without ROS: the joint_states stream, the trajectories, and the law at each state.

The controller node converts messages and calls a `Tracker`; `arm-control analyze` replays a
recorded bag through one to rebuild the reference the controller followed.

Trajectories follow joint_trajectory_controller's rules; before the first the first measured
position is held:

- a trajectory is checked whole when it arrives (joints, field lengths, times, finite values);
  a refused one leaves no trace;
- one that ends before the last state is refused;
- the latest one accepted starts at the next state: at its header stamp, or at that state if
  the stamp is zero; it is interpolated from the measured state (`signals.Trajectory`'s
  start) and its last point is held; one that would end before that state is refused then, and
  the current one goes on;
- a trajectory names each joint once and no other, but for a mimic joint of the URDF, whose
  values are left out: it follows its joint (a value that disagrees is warned of);
- `hold` (a FollowJointTrajectory goal canceled or aborted: `goal`) drops them and holds a
  measured position from the next state on;
- each one accepted is reported at info (its joints, points and duration); a message identical
  to the trajectory in hand changes nothing and is only counted: it is a latched topic's
  repeat (the reference node sends its trajectory again to each subscriber that joins, while
  no other node publishes trajectories: `resend`).

The stream's own rules (the controller's time is the states' stamps, t = 0 at the first):

- a state's stamp moves time on by at most `max_gap` seconds;
- a state whose stamp does not is taken provisionally: a stamp behind the last one is a
  restarted plant (a new stream: law reset, the current trajectory started again on it), one
  further ahead a jump of the stream. The next state decides: if it goes on from the stream as it
  was, the provisional state was an outlier and everything is as it was before it. So a single
  stray stamp cannot take the stream's clock, and a restarted plant is followed from its first
  state;
- a state sent again (the stamp, positions and velocities of the last: a lockstep plant's, to a
  controller that may have missed it) is answered with the step it had; a stamp repeated with
  other values is a duplicate and skipped;
- no state answered for a timeout of wall time (`timed_out`, the node's state_timeout) is a
  pause: the node commands zero torque once, and the next state answered (`heard`) ends it. The
  integrators are reset at a stamp more than `max_pause` after the last, not by the wait: a
  lockstep stream's time stands still while its states wait, as if there were no pause.
"""

import collections
from typing import NamedTuple

import numpy as np

from ..messages import cdr
from ..reference import signals
from ..control import saturation
from ..reference.sample import Sample
from ..reference.trajectory import Trajectory
from ..messages.joint_messages import all_finite, mimic_deviation, trajectory_arrays

MIMIC_TOLERANCE = 1e-9      # a mimic joint's position this far from what it follows: no warning


class LateError(ValueError):
    """A trajectory that ends before the last state (the action's OLD_HEADER_TIMESTAMP)."""


def _same(a, b):
    return a is b or (a is not None and b is not None and np.array_equal(a, b))


class Step(NamedTuple):
    """
    What the controller does at one state.

    Parameters
    ----------
    t : float
        Time since the stream's first state (s).
    ref : reference.Sample
        The reference sampled at t.
    tau : ndarray, shape (n,) or None
        The law's command before the limit (N m, or V); None without a law.
    command : ndarray, shape (n,) or None
        tau within +-limit, zero where the law failed.
    again : bool
        The step of a state sent again: the one it had, its command to be sent again.

    """

    t: float
    ref: Sample
    tau: np.ndarray
    command: np.ndarray
    again: bool = False


class Tracker:
    """
    Follows the joint_states stream and the trajectories for a law (the module docstrings).

    It keeps the trajectories as (message, arrays) in `pending` (accepted, starting at the
    next state) and `current` (followed now).

    Parameters
    ----------
    joints : sequence of str
        The joint names, in the order of q, q' and the commands.
    law : independent_joint.PD, PDG, PID or computed_torque.CTC, optional
        The law; None to rebuild only the reference (a bag's analysis).
    limit : float or ndarray, shape (n,), optional
        The bound on the commands (N m, or V), a scalar or one per joint.
    max_gap : float, optional
        The most a state's stamp may move time on before it needs the next state to confirm
        it (s).
    max_pause : float, optional
        The longest gap between two stamps over which the integrators go on (s); None: any.
    report : callable, optional
        Called as report(level, kind, text) for what a log should say ('info', 'warning',
        'error'; kind names the event, for throttling); `counts` counts the kinds.
    mimic : sequence of tuple, optional
        (joint, the joint it follows, multiplier, offset) of each mimic joint of the URDF
        (`arms.Arm.mimic`): a trajectory may name them.

    Attributes
    ----------
    counts : collections.Counter
        The events reported, 'states' answered, 'saturated' commands (a joint's clipped to
        the limit) and states 'sent again'.
    reference : reference.Step or reference.Trajectory
        What the controller follows now; None before the first state.
    last_wall_ns : int or None
        The wall time the last state was answered at (`heard`), None before the first (ns).

    """

    def __init__(self, joints, law=None, limit=np.inf, max_gap=1.0, max_pause=None,
                 report=None, mimic=()):
        self.joints, self.law, self.limit, self.mimic = list(joints), law, limit, tuple(mimic)
        self.max_gap_ns = int(max_gap * 1e9)
        self.max_pause_ns = None if max_pause is None else int(max_pause * 1e9)
        self._report = report or (lambda level, kind, text: None)
        self.counts = collections.Counter()
        self.current = self.pending = None      # (message, arrays) of trajectories
        self._saved = self._last = None     # _last: (q, q', step) of the last state
        self._next_law = collections.deque(maxlen=1)    # (law, bumpless) to take over
        self.last_wall_ns, self._waiting = None, False
        self.restart()

    def note(self, level, kind, text):
        """
        Count an event and report it.

        Parameters
        ----------
        level : {'info', 'warning', 'error'}
            How a log should say it.
        kind : str
            The event, for counting and throttling.
        text : str
            The message.

        """
        self.counts[kind] += 1
        self._report(level, kind, text)

    def restart(self):
        """Take the next state as the start of a new stream: new time origin, law reset."""
        self.epoch_ns = self.last_ns = self.reference = None
        self.pending = self.pending or self.current
        if self.law is not None:
            self.law.reset()

    def heard(self, wall_ns):
        """
        Note that a state was answered: the state timeout counts from it (`timed_out`).

        Parameters
        ----------
        wall_ns : int
            The wall time (a steady clock, not the stamps') it was answered at (ns).

        """
        self.last_wall_ns, self._waiting = wall_ns, False

    def timed_out(self, wall_ns, timeout):
        """
        Tell whether the states stopped: none answered for more than `timeout` of wall time.

        True once per pause: the caller commands zero torque and waits, and the next state
        answered (`heard`) ends it; False before the first state. It resets no integrator.

        Parameters
        ----------
        wall_ns : int
            The wall time now, on the clock of `heard` (ns).
        timeout : float
            The longest wait for a state (s).

        Returns
        -------
        bool
            Whether the pause begins now.

        """
        if self.last_wall_ns is None or self._waiting:
            return False
        if (wall_ns - self.last_wall_ns) * 1e-9 <= timeout:
            return False
        self._waiting = True
        return True

    def switch(self, law, bumpless=False):
        """
        Let `law` take over at the next state.

        Its integrators at zero, or with `bumpless` (a law with `match`) set so that its first
        command equals the one the old law gives there. From another thread than `state`'s too
        (the node's parameter worker): the latest law is handed over whole.

        Parameters
        ----------
        law : independent_joint.PD, PDG, PID or computed_torque.CTC
            The new law.
        bumpless : bool, optional
            Match the old law's command.

        """
        if self.law is None or self.last_ns is None:
            law.reset()
            self._next_law.clear()
            self.law = law
        else:
            self._next_law.append((law, bumpless))

    def state(self, t_ns, q, dq):
        """
        Follow the stream to a state and compute the law's step there.

        Parameters
        ----------
        t_ns : int
            The state's stamp (ns).
        q : ndarray, shape (n,)
            Positions in the order of `joints` (rad).
        dq : ndarray, shape (n,)
            Velocities in the order of `joints` (rad/s).

        Returns
        -------
        Step or None
            The step; None for a state that is skipped (a duplicate stamp).

        """
        if t_ns == self.last_ns and self._last is not None and \
                np.array_equal(q, self._last[0]) and np.array_equal(dq, self._last[1]):
            self.counts['sent again'] += 1
            return self._last[2]._replace(again=True)
        if self._saved is not None:
            self._decide(t_ns)
        if self.last_ns is not None and not self._follows(self.last_ns, t_ns):
            if t_ns == self.last_ns:
                self.note('warning', 'duplicate', 'state skipped: the same stamp again')
                return None
            self._saved = self._save(t_ns)
            if t_ns < self.last_ns:
                self.restart()
        if self.max_pause_ns is not None and self.last_ns is not None and self.law is not None \
                and t_ns - self.last_ns > self.max_pause_ns:
            self.law.reset()        # the stream paused: nothing is integrated over the gap
        self.last_ns = t_ns
        if self.epoch_ns is None:
            self.epoch_ns, self.reference = t_ns, signals.Step(q)   # hold the first position
        t = (t_ns - self.epoch_ns) * 1e-9
        if self.pending is not None:
            self._start_pending(t, q, dq)
        ref = self.reference.sample(t)
        if self.law is None:
            return Step(t, ref, None, None)
        self.counts['states'] += 1
        tau = self._update(t, q, dq, ref)
        command = saturation.clip(tau, -self.limit, self.limit)
        if command.tolist() != tau.tolist():    # lists: cheaper than numpy on a joint vector
            self.counts['saturated'] += 1
        self._last = q, dq, Step(t, ref, tau, command)
        return self._last[2]

    @property
    def provisional(self):
        """bool: The last state was taken provisionally (a stamp off the stream: `state`)."""
        return self._saved is not None

    def _follows(self, last_ns, t_ns):
        return last_ns < t_ns <= last_ns + self.max_gap_ns

    def _save(self, t_ns):
        """Save what a provisional state may change, to go back to if it was an outlier."""
        integral = getattr(self.law, 'integral', None)
        fields = {k: getattr(self, k) for k in ('epoch_ns', 'last_ns', 'reference', 'pending',
                                                'current')}
        return fields, None if integral is None else (integral.value, integral._t), t_ns

    def _decide(self, t_ns):
        """Decide at the state after a provisional one: back to the stream before it, or on."""
        (fields, integral, outlier_ns), self._saved = self._saved, None
        jump = (outlier_ns - fields['last_ns']) * 1e-9
        if self._follows(fields['last_ns'], t_ns):
            self.__dict__.update(fields)
            if integral is not None:
                self.law.integral.value, self.law.integral._t = integral
            self.note('warning', 'outlier', f'a state stamped {jump:+.3f} s from the stream was '
                      f'an outlier: skipped, back on the stream')
        elif jump < 0:
            self.note('warning', 'restart', f'joint_states went {-jump:.3f} s back in time and '
                      f'go on from there: the plant restarted, starting over')
        else:
            self.note('warning', 'jump', f'joint_states jumped {jump:.3f} s ahead and go on '
                      f'from there')

    def _update(self, t, q, dq, ref):
        """Compute the law's torque, through a switch of law; zero where the law fails."""
        try:
            if self._next_law:      # only this thread takes it: it is still there
                law, bumpless = self._next_law.popleft()
                old = self.law.update(t, q, dq, ref)
                self.law = law
                if bumpless and hasattr(law, 'match'):
                    law.match(t, q, dq, ref, saturation.clip(old, -self.limit, self.limit))
                else:
                    law.reset()
            tau = self.law.update(t, q, dq, ref)
        except (ValueError, ArithmeticError) as err:    # numpy's LinAlgError is a ValueError
            self.note('error', 'law failed', f'the law failed: {err}: zero torque')
            return np.zeros_like(q)
        if not all_finite(tau):
            self.note('error', 'law failed', f'the law computed {tau.tolist()}: zero torque')
            return np.zeros_like(q)
        return tau

    def trajectory(self, msg):
        """
        Take a trajectory as `take` does, unless it is the one in hand again (a latched repeat).

        Parameters
        ----------
        msg : cdr.JointTrajectory
            The trajectory as read.

        Returns
        -------
        bool
            Whether it was taken: False for a message identical to the latest taken.

        Raises
        ------
        ValueError
            Naming what is wrong (`check`); a refused trajectory leaves no trace.

        """
        latest = self.pending or self.current
        if latest is not None and self._identical(latest[0], msg):
            self.counts['repeated trajectory'] += 1     # the reference node's, to a new
            return False                                # subscriber: nothing to log
        self.take(msg)
        return True

    def check(self, msg):
        """
        Check a trajectory as `take` would take it, changing nothing.

        Parameters
        ----------
        msg : cdr.JointTrajectory
            The trajectory as read.

        Returns
        -------
        tuple
            Its fields in the order of `joints` (`joint_messages.trajectory_arrays`).

        Raises
        ------
        ValueError
            Naming what is wrong: JointNamesError for its joints, LateError for one that ends
            before the last state.

        """
        arrays = trajectory_arrays(msg, self.joints, self.mimic)
        times, positions, velocities, accelerations, effort = arrays
        Trajectory(times, positions, velocities, accelerations, effort=effort)
        if msg.stamp_ns and self.last_ns is not None:   # a zero stamp starts at the next state
            late = (self.last_ns - msg.stamp_ns) * 1e-9 - times[-1]
            if late > 0:
                raise LateError(f'it ends {late:.3f} s before the last state')
        return arrays

    def take(self, msg):
        """
        Take a trajectory, even one identical to the latest; it starts at the next state.

        Parameters
        ----------
        msg : cdr.JointTrajectory
            The trajectory as read; `current` holds it (the object itself) once it started.

        Raises
        ------
        ValueError
            Naming what is wrong (`check`); a refused trajectory leaves no trace.

        """
        arrays = self.check(msg)
        times = arrays[0]
        self.pending = (msg, arrays)
        self.note('info', 'accepted trajectory', f'trajectory accepted: {len(times)} point(s) '
                  f'for {self.joints}, ending {times[-1]:g} s after its start, ' + (
                      f'starting at its stamp {msg.stamp_ns * 1e-9:.9f} s' if msg.stamp_ns else
                      'starting at the next state'))
        for joint, followed, deviation in mimic_deviation(msg, self.mimic):
            if deviation > MIMIC_TOLERANCE:
                self.note('warning', 'mimic', f'{joint} follows {followed} (a mimic joint): '
                          f'its positions, up to {deviation:.3g} from that, are ignored')

    def hold(self, q):
        """
        Hold the position q from the next state on, dropping the trajectories in hand.

        What joint_trajectory_controller does when a goal is canceled or aborted.

        Parameters
        ----------
        q : ndarray, shape (n,)
            The position to hold (rad), in the order of `joints`.

        """
        self.pending = self.current = None
        self.reference = signals.Step(np.array(q, float))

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
        self.reference = Trajectory(
            times, positions, velocities, accelerations, t0=t0, effort=effort,
            start=Sample(q, dq, np.zeros_like(q)))

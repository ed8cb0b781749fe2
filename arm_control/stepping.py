"""
How the simulated arm moves on in time: the plant node's two modes, without ROS.

`Lockstep` takes one step per command, at simulated time k dt; `Realtime` takes as many steps as
wall-clock periods have passed. Both step a `simulate.Plant` through `advance`, which holds a
state that is not finite. The plant node passes them the commands it has converted and the
steady clock's time (ns), publishes the state when a call returns True, and logs what they
report through `report(level, kind, text)` (as `tracking.Tracker` reports: `logs.Throttled`).
"""

import collections

import numpy as np

from .tracking import finite

LATE = 10   # realtime: a tick more periods late than this is logged (the soak's gap bound)


def _silent(level, kind, text):
    pass


class _Stepping:
    """
    The stepping both modes share: the plant, the step count `k`, the command held, `counts`
    for /diagnostics (beside `k` and `misses`), and the hold of a diverged state.
    """

    def __init__(self, plant, dt_ns, joints, timeout, report=None):
        self.plant, self.dt_ns, self.joints, self.timeout = plant, dt_ns, list(joints), timeout
        self.k, self.misses, self.diverged = 0, 0, False
        self.zero = np.zeros(len(self.joints))      # the torque of no command
        self.command, self.command_ns = self.zero, None
        self.counts = collections.Counter()
        self._report = report or _silent

    def take(self, tau, wall_ns):
        """Hold the command tau from wall_ns on (None, all-NaN: no command yet: zero)."""
        self.command = self.zero if tau is None else tau
        self.command_ns = wall_ns

    def advance(self, *spans):
        """
        The steps of each (torque, count) span in turn; True if the state they reach is to be
        published. A state that is not finite is not taken: the plant holds the last finite
        one and says so, and stays held until `reset`.
        """
        if self.diverged:
            return False
        plant = self.plant
        q, dq, dt = plant.q, plant.dq, self.dt_ns * 1e-9
        for tau, count in spans:
            for _ in range(count):
                plant.step(tau, dt)
        if not (finite(plant.q) and finite(plant.dq)):
            plant.q, plant.dq, self.diverged = q, dq, True
            self._report('error', 'diverged', f'integration diverged at step {self.k} (torque '
                         f'{[tau.tolist() for tau, _ in spans]}): holding the last finite '
                         f'state; call ~/reset to go on')
            return False
        self.k += sum(count for _, count in spans)
        if plant.limits is not None and plant.at_limit.any():
            self._report('warning', 'joint limit', f'at their position limits: '
                         f'{[j for j, at in zip(self.joints, plant.at_limit) if at]}')
        return True

    def reset(self):
        """The plant back to its initial state, a diverged one included."""
        self.plant.reset()
        self.diverged = False


class Lockstep(_Stepping):
    """
    One step per command, stamped k dt. Stepping starts once the node has its listeners
    (`watch`); a command must answer the state of the current step (an older one is dropped);
    with no command for `timeout` seconds of wall time, a step under zero torque (a miss).
    """

    answers = True      # commands name the stamp of the state they answer

    def __init__(self, plant, dt_ns, joints, timeout, report=None):
        super().__init__(plant, dt_ns, joints, timeout, report)
        self.started, self.waiting_since = False, None

    def now_ns(self):
        """The simulated time of the current state."""
        return self.k * self.dt_ns

    def on_command(self, tau, answered_ns, wall_ns):
        """A command that answers the state of stamp answered_ns (None: unnamed); True if a
        step was taken and its state is to be published."""
        if answered_ns is not None and answered_ns != self.now_ns():
            self.counts['late commands'] += 1
            self._report('warning', 'late command',
                         f'late command for t = {answered_ns * 1e-9:.3f} s dropped')
            return False
        self.take(tau, wall_ns)
        return self.started and self._published(self.advance((self.command, 1)), wall_ns)

    def watch(self, wall_ns, listening):
        """
        From a wall-clock timer: start once `listening` (the subscribers and the command
        publisher are there), then step under zero torque when no command came for `timeout`
        seconds. True if a state is to be published.
        """
        if self.diverged:
            return False
        if not self.started:
            self.started = listening
            return self._published(listening, wall_ns)
        if (wall_ns - self.waiting_since) * 1e-9 <= self.timeout:
            return False
        self.misses += 1
        self._report('warning', 'missed command', f'no command within {self.timeout} s at step '
                     f'{self.k}: zero torque ({self.misses} missed)')
        return self._published(self.advance((self.zero, 1)), wall_ns)

    def _published(self, publish, wall_ns):
        if publish:
            self.waiting_since = wall_ns    # the wait for the command of this state begins
        return publish


class Realtime(_Stepping):
    """
    As many steps as wall-clock periods have passed, under the latest command while it is
    younger than `timeout` seconds, under zero torque after. A tick that comes late (the
    machine did not run the process) takes the steps of the periods it missed, as a real arm
    moves on under a held command, so the state published is that of its stamp's time.

    Until the first command the arm is held where it is (brakes on) and its state published:
    a plant restarted under a running controller gets that controller's commands only some
    time after its first state (DDS took 1.3-1.8 s to deliver them to a plant started again
    after a SIGKILL), and it would fall under zero torque meanwhile.
    """

    answers = False

    def __init__(self, plant, dt_ns, joints, timeout, report=None):
        super().__init__(plant, dt_ns, joints, timeout, report)
        self.origin_ns = None       # the wall time at which step 0 began, set at the first tick

    @property
    def started(self):
        """Commanded: a command has come."""
        return self.command_ns is not None

    def on_command(self, tau, answered_ns, wall_ns):
        """Hold the command for the next ticks; no step of its own (False)."""
        self.take(tau, wall_ns)
        return False

    def tick(self, wall_ns):
        """The steps of the periods passed since the last tick; True if a state is to be
        published (always, but after a diverged step)."""
        if self.command_ns is None:
            return True
        if self.origin_ns is None:
            self.origin_ns = wall_ns - self.dt_ns * (self.k + 1)     # this tick takes one step
        steps = max(1, (wall_ns - self.origin_ns + self.dt_ns // 2) // self.dt_ns - self.k)
        if steps > 1:
            self.counts['late ticks'] += 1
            self.counts['missed periods'] += steps - 1
        if steps > LATE:
            self._report('warning', 'late tick', f'tick {steps - 1} periods late: took their '
                         f'steps')
        # step j of 1..steps stands for the tick at wall_ns - (steps - j) dt, and holds the
        # command if it had not expired by then
        expires = self.command_ns + int(self.timeout * 1e9)
        held = min(steps, max(0, (expires - wall_ns) // self.dt_ns + steps))
        if held < steps:
            self.counts['zero torque steps'] += steps - held
            self._report('warning', 'old command', f'last command '
                         f'{(wall_ns - self.command_ns) * 1e-9:.3f} s old: zero torque')
        return self.advance((self.command, held), (self.zero, steps - held))

    def reset(self):
        """As `_Stepping.reset`; the next tick takes one step, not those of the time held."""
        super().reset()
        self.origin_ns = None

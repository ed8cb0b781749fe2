"""
How the simulated arm moves on in time: the plant node's two modes, without ROS.

`lockstep.Lockstep` takes one step per command, at simulated time k dt; `Realtime` takes as many
steps as wall-clock periods have passed. Both step an `arm_plant.Plant` through `advance`
(`Stepping`, their base), which holds a state that is not finite. The plant node passes them
the commands it has converted and the steady clock's time (ns), publishes the state when a
call returns True, and logs what they report through `report(level, kind, text)` (as
`tracking.Tracker` reports: `logs.Throttled`).
"""

import collections

import numpy as np

from .joint_messages import finite

LATE = 10   # realtime: a tick more periods late than this is logged (the soak's gap bound)


def _silent(level, kind, text):
    pass


class Stepping:
    """
    Step a plant as both modes do, holding a diverged state: the base of the two modes.

    It keeps the plant, the step count `k`, the command held, `counts` for /diagnostics
    (beside `k` and `misses`), and the hold of a diverged state. `alone` is
    `lockstep.Lockstep`'s (False here).

    Parameters
    ----------
    plant : arm_plant.Plant
        The plant stepped: its q (rad), dq (rad/s), `step(tau, dt)`, `reset()` and position
        limits.
    dt_ns : int
        The step (ns).
    joints : sequence of str
        The joints, in the order of the commands' values.
    timeout : float
        The mode's command timeout (s).
    report : callable, optional
        report(level, kind, text), called with what is to be logged (`logs.Throttled`);
        default none.

    """

    alone = False

    def __init__(self, plant, dt_ns, joints, timeout, report=None):
        self.plant, self.dt_ns, self.joints, self.timeout = plant, dt_ns, list(joints), timeout
        self.k, self.misses, self.diverged = 0, 0, False
        self.zero = np.zeros(len(self.joints))      # the torque of no command
        self.command, self.command_ns = self.zero, None
        self.counts = collections.Counter()
        self._report = report or _silent

    def take(self, tau, wall_ns):
        """
        Hold the command tau from wall_ns on.

        Parameters
        ----------
        tau : ndarray, shape (n,) or None
            The command (N m, or V); None (no command yet) holds zero torque.
        wall_ns : int
            The steady clock's time (ns).

        """
        self.command = self.zero if tau is None else tau
        self.command_ns = wall_ns

    def advance(self, *spans):
        """
        Take the steps of each (torque, count) span in turn.

        A state that is not finite is not taken: the plant holds the last finite one and says
        so, and stays held until `reset`.

        Parameters
        ----------
        *spans : tuple of (ndarray, int)
            Each a torque (N m, or V) and the count of steps under it.

        Returns
        -------
        bool
            True if their state is to be published; False when held diverged.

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

    def reset(self, wall_ns):
        """
        Put the plant back to its initial state, a diverged one included.

        Parameters
        ----------
        wall_ns : int
            The steady clock's time (ns).

        Returns
        -------
        bool
            True if the reset state is to be published now.

        """
        self.plant.reset()
        self.diverged = False
        return False


class Realtime(Stepping):
    """
    Step as many times as wall-clock periods have passed: the plant node's realtime mode.

    The steps are under the latest command while it is younger than `timeout` seconds, under
    zero torque after. A tick that comes late (the machine did not run the process) takes the
    steps of the periods it missed, as a real arm moves on under a held command, so the state
    published is that of its stamp's time.

    Until the first command the arm is held where it is (brakes on) and its state published:
    a plant restarted under a running controller gets that controller's commands only some
    time after its first state (DDS took 1.3-1.8 s to deliver them to a plant started again
    after a SIGKILL), and it would fall under zero torque meanwhile.

    Parameters
    ----------
    plant : arm_plant.Plant
        The plant stepped: its q (rad), dq (rad/s), `step(tau, dt)`, `reset()` and position
        limits.
    dt_ns : int
        The step (ns).
    joints : sequence of str
        The joints, in the order of the commands' values.
    timeout : float
        The age past which a command is no longer held and the torque is zero (s).
    report : callable, optional
        report(level, kind, text), called with what is to be logged (`logs.Throttled`);
        default none.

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
        """
        Hold the command for the next ticks; no step of its own.

        Parameters
        ----------
        tau : ndarray, shape (n,) or None
            The command (N m, or V with voltage commands); None for none yet (zero torque).
        answered_ns : int or None
            The stamp of the state it answers (ns); not used in realtime.
        wall_ns : int
            The steady clock's time (ns), from which the command's age counts.

        Returns
        -------
        bool
            False: the state is published by `tick`.

        """
        self.take(tau, wall_ns)
        return False

    def tick(self, wall_ns):
        """
        Take the steps of the periods passed since the last tick.

        Parameters
        ----------
        wall_ns : int
            The steady clock's time (ns).

        Returns
        -------
        bool
            True if a state is to be published: always (the held state before the first
            command) but when the plant is held diverged.

        """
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

    def reset(self, wall_ns):
        """
        Put the plant back to its initial state; the next tick takes one step, no catch-up.

        Parameters
        ----------
        wall_ns : int
            The steady clock's time (ns).

        Returns
        -------
        bool
            False: the next tick publishes it.

        """
        super().reset(wall_ns)
        self.origin_ns = None
        return False

"""
How the simulated arm moves on in time: the plant node's two modes, without ROS.

`Lockstep` takes one step per command, at simulated time k dt, however long the command takes;
`Realtime` takes as many steps as wall-clock periods have passed. Both step an
`arm_plant.Plant` through `advance` (`Stepping`, their base), which holds a state that is not
finite. The plant node passes them the commands it has converted and the steady clock's time
(ns), publishes the state when a call returns True, and logs what they report through
`report(level, kind, text)` (as `tracking.Tracker` reports: `logs.Throttled`).
"""

import collections

import numpy as np

from ..messages.joint_messages import all_finite

LATE = 10   # realtime: a tick more periods late than this is logged (the soak's gap bound)
RESEND = 1.0    # s: how often a state a controller may lack is sent again


def _silent(level, kind, text):
    pass


class Stepping:
    """
    Step a plant as both modes do, holding a diverged state: the base of the two modes.

    It keeps the plant, the step count `k`, the command held, `counts` for /diagnostics
    (beside `k` and `misses`), and the hold of a diverged state. `alone` is
    `Lockstep`'s (False here).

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
        if not (all_finite(plant.q) and all_finite(plant.dq)):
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


class Lockstep(Stepping):
    """
    Step once per command, stamped k dt: the plant node's lockstep mode.

    Stepping starts once the node has its listeners (`watch`), and a command must answer the
    state of the current step (an older one is dropped). However long the command takes, the
    plant waits for it, so a slow controller never changes the run; with no controller on the
    graph (no command publisher) it waits too, and says so. With `timeout` above 0 (an
    opt-in) a state whose command has not come within `timeout` seconds of wall time is
    stepped under zero torque (a miss) instead.

    A controller that joins while a state waits (one started again, after a kill) never got
    that state: once the graph has changed (the subscribers or the command publishers) since
    the state was sent, and on the first state, which a controller may miss while DDS is still
    matching its publisher, the state is sent again every RESEND seconds until its command
    comes. A controller answers a state sent again with the command it gave it
    (`tracking.Tracker`), and the second answer is dropped.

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
        The wall time after which a state is stepped under zero torque (s); 0: never.
    report : callable, optional
        report(level, kind, text), called with what is to be logged (`logs.Throttled`);
        default none.

    Attributes
    ----------
    listeners : int
        The joint_states subscribers to wait for before the first state.
    alone : bool
        Started, and no controller publishes commands now.

    """

    answers = True      # commands name the stamp of the state they answer

    def __init__(self, plant, dt_ns, joints, timeout, report=None):
        super().__init__(plant, dt_ns, joints, timeout, report)
        self.listeners, self.started, self.alone = 1, False, False
        self.waiting_since = self.sent_ns = self.resent_ns = None
        self._graph = self._graph_sent = None   # (subscribers, publishers): now, at the send
        self._stirred = False       # the graph changed since the current state was sent
        self._told = False          # its wait was logged

    def now_ns(self):
        """
        Give the simulated time of the current state, k dt.

        Returns
        -------
        int
            The time (ns).

        """
        return self.k * self.dt_ns

    def on_command(self, tau, answered_ns, wall_ns):
        """
        Take a command and step under it, if it answers the current state.

        Parameters
        ----------
        tau : ndarray, shape (n,) or None
            The command (N m, or V with voltage commands); None for none yet (zero torque).
        answered_ns : int or None
            The stamp of the state it answers (ns); None for a command that names none.
        wall_ns : int
            The steady clock's time (ns).

        Returns
        -------
        bool
            True if a step was taken and its state is to be published; False for a command
            that answers another state (dropped), before the start or when the plant is held
            diverged.

        """
        if answered_ns is not None and answered_ns != self.now_ns():
            if answered_ns == self.resent_ns:       # the answer to the state sent again
                self.counts['second answers'] += 1
                return False
            self.counts['late commands'] += 1
            self._report('warning', 'late command',
                         f'late command for t = {answered_ns * 1e-9:.3f} s dropped')
            return False
        self.take(tau, wall_ns)
        return self.started and self._published(self.advance((self.command, 1)), wall_ns)

    def watch(self, wall_ns, subscribers, publishers):
        """
        Start once the node has its listeners, then watch the wait for the current command.

        Called from a wall-clock timer. It sends the state again when a controller may not
        have it (class docstring), says when no controller is left and when one is back, and
        with the opt-in `timeout` steps under zero torque when no command came within it.

        Parameters
        ----------
        wall_ns : int
            The steady clock's time (ns).
        subscribers : int
            The joint_states subscribers.
        publishers : int
            The command publishers: the controllers.

        Returns
        -------
        bool
            True if a state is to be published: the first, one sent again, or that of a
            missed command.

        """
        if self.diverged:
            return False
        self._graph = (subscribers, publishers)
        if not self.started:
            self.started = subscribers >= self.listeners and publishers > 0
            return self._published(self.started, wall_ns, stirred=True)
        self._stirred = self._stirred or self._graph != self._graph_sent
        if self.alone != (publishers == 0):
            self.alone = publishers == 0
            self._report(*(('warning', 'controller gone', f'no controller publishes commands: '
                            f'waiting at step {self.k}') if self.alone else
                           ('info', 'controller back', f'a controller publishes commands: '
                            f'going on from step {self.k}')))
        waited = (wall_ns - self.waiting_since) * 1e-9
        if self.timeout and waited > self.timeout:
            self.misses += 1
            self._report('warning', 'missed command', f'no command within {self.timeout} s at '
                         f'step {self.k}: zero torque ({self.misses} missed)')
            return self._published(self.advance((self.zero, 1)), wall_ns)
        if self.alone or (wall_ns - self.sent_ns) * 1e-9 < RESEND:
            return False
        if not self._stirred:
            if not self._told:      # once a state
                self._told = True
                self._report('warning', 'waiting', f'no command for step {self.k} within '
                             f'{waited:.1f} s: waiting for it')
            return False
        self.sent_ns, self.resent_ns = wall_ns, self.now_ns()
        self.counts['states sent again'] += 1
        self._report('info', 'sent again', f'state of step {self.k} sent again: the graph '
                     f'changed while it waited {waited:.1f} s for its command')
        return True

    def reset(self, wall_ns):
        """
        Put the plant back to its initial state, published as the next step's.

        Its time moves on by one step, so that a command for the state before the reset is
        told from one for the reset state, and dropped.

        Parameters
        ----------
        wall_ns : int
            The steady clock's time (ns).

        Returns
        -------
        bool
            True if the state is to be published (once started).

        """
        super().reset(wall_ns)
        if not self.started:
            return False
        self.k += 1
        return self._published(True, wall_ns)

    def _published(self, publish, wall_ns, stirred=False):
        if publish:
            self.waiting_since = self.sent_ns = wall_ns   # the wait for its command begins
            self._stirred, self._graph_sent, self._told = stirred, self._graph, False
        return publish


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

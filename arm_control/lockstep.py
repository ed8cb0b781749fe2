"""
The plant node's lockstep mode without ROS: a step per command, however long it takes.

`Lockstep` is `stepping.Stepping` in simulated time k dt: the node passes it the commands it has
converted, the steady clock's time (ns) and, from a wall-clock timer, the graph's counts; it
publishes the state when a call returns True and logs what it reports.
"""

from .stepping import Stepping

RESEND = 1.0    # s: how often a state a controller may lack is sent again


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

"""The executor of every executable but the plant: rclpy's SingleThreadedExecutor, lean."""

import threading
import time

from rclpy.exceptions import InvalidHandle
from rclpy.executors import (ConditionReachedException, ExternalShutdownException,
                             ShutdownException, SingleThreadedExecutor, TimeoutException,
                             TimeoutObject)
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.utilities import timeout_sec_to_nsec


class LoopExecutor(SingleThreadedExecutor):
    """
    rclpy's SingleThreadedExecutor, its wait set built once and its callbacks' self-wakes left out.

    rclpy's executor builds its wait set at every wait: each subscription, timer, service,
    client, guard condition, waitable and QoS event handler of every node gathered, checked
    against its callback group, entered and counted, in Python, and a new rcl wait set made.
    That was most of the controller's CPU per lockstep step (docs/benchmarks.md). This executor
    builds it when what it waits on may have changed (`_WaitSet`): a node added or removed, an
    entity made or destroyed (each calls `wake`), or, while a task is in progress (a coroutine
    callback awaiting), a callback group taken or freed. Between those, each wait refills the
    same rcl wait set from the lists kept, and what is ready is handed out in rclpy's order.

    rclpy's executor also triggers its own guard condition twice in each callback's handler:
    when the entity is taken and when its callback is done. That is how a MultiThreadedExecutor
    tells its other threads that the entity may be waited on again; in a single thread no one
    else waits, and the trigger only makes the next wait return at once: a second wait per
    message. This executor leaves out those two triggers and nothing else: a task made
    (`create_task`, a future done) still wakes the wait, and a trigger from another thread (the
    controller's parameter worker) still goes through. Anything ready is found by the next
    wait, as before: a subscription with a message, a timer due, a service with a request stay
    ready until taken.

    Parameters
    ----------
    **kwargs : dict
        Passed to SingleThreadedExecutor (context).

    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._quiet = None          # the guard handed to handlers (`_OtherThreads`)
        self._generation = 0        # counts `wake`: an entity made or destroyed
        self._waits = None          # the wait set last built (`_WaitSet`)
        self._takes = {'waitable': self._take_waitable, 'timer': self._take_timer,
                       'subscription': self._take_subscription,
                       'guard_condition': self._take_guard_condition,
                       'client': self._take_client, 'service': self._take_service}

    def wake(self):
        """Wake the wait, which builds its wait set again: an entity was made or destroyed."""
        self._generation += 1       # before the trigger: the woken wait must see it
        super().wake()

    def shutdown(self, timeout_sec=None):
        """
        Shut down as rclpy's executor does, and drop the wait set kept.

        Parameters
        ----------
        timeout_sec : float, optional
            As rclpy's: how long to wait for the callbacks in progress (None: forever).

        Returns
        -------
        bool
            As rclpy's: whether they all finished in time.

        """
        done = super().shutdown(timeout_sec)
        self._waits = None
        return done

    def _wait_for_ready_callbacks(self, timeout_sec=None, nodes=None, condition=lambda: False):
        """
        Yield the handlers of what is ready, as rclpy's executor does, from the wait set kept.

        Tasks in progress first, then what one wait found: waitables, then each node's timers,
        subscriptions, guard conditions, clients and services. If a handler makes or destroys
        an entity, the rest of that wait's findings are left to the next wait, which builds
        its wait set again (they stay ready until taken).

        Parameters
        ----------
        timeout_sec : float or rclpy.executors.TimeoutObject, optional
            Seconds to wait in all: None or negative, forever; 0, not at all.
        nodes : list of rclpy.node.Node, optional
            The nodes waited on (None: all the executor's).
        condition : callable, optional
            Ends the waiting when it returns True.

        Yields
        ------
        tuple
            (handler task, entity, node).

        Raises
        ------
        TimeoutException, ShutdownException, ExternalShutdownException, ConditionReachedException
            As rclpy's executor.

        """
        timeout_nsec = timeout_sec_to_nsec(
            timeout_sec.timeout if isinstance(timeout_sec, TimeoutObject) else timeout_sec)
        deadline = time.monotonic_ns() + timeout_nsec if timeout_nsec > 0 else None
        yielded_work = False
        while not yielded_work and not self._is_shutdown and not condition():
            nodes_to_use = tuple(self.get_nodes() if nodes is None else nodes)
            with self._tasks_lock:
                tasks = list(self._tasks)
            if tasks:
                for task, entity, node in reversed(tasks):
                    if (not task.executing() and not task.done() and
                            (node is None or node in nodes_to_use)):
                        yielded_work = True
                        yield task, entity, node
                with self._tasks_lock:
                    self._tasks = [t for t in self._tasks
                                   if not t[0].done() and not t[0].cancelled()]
            waits, generation = self._waits, self._generation   # read before any gathering
            taken = self._gather(nodes_to_use, self.can_execute) if self._tasks else None
            if (waits is None or waits.nodes != nodes_to_use or
                    waits.generation != generation or waits.taken != taken):
                waits = self._waits = _WaitSet(self, nodes_to_use, generation, taken,
                                               taken or self._gather(nodes_to_use, None))
            if deadline is None:
                wait_nsec = timeout_nsec
            else:
                wait_nsec = max(0, deadline - time.monotonic_ns())
            found = waits.wait(self, wait_nsec)
            if found is None:               # a handle destroyed: build again
                self._waits = None
                continue
            for kind, entity, node in found:
                if self._generation != waits.generation:
                    break                   # made or destroyed: the next wait finds the rest
                if kind == 'timer' and not entity.handle.is_timer_ready():
                    continue                # rcl's cancelled timers
                if kind == 'guard_condition' and not entity._executor_triggered:
                    continue
                if entity.callback_group.can_execute(entity):
                    yielded_work = True
                    yield self._make_handler(entity, node, self._takes[kind]), entity, node
            if timeout_nsec == 0 or (deadline is not None and time.monotonic_ns() >= deadline):
                raise TimeoutException()
        if self._is_shutdown:
            raise ShutdownException()
        if condition():
            raise ConditionReachedException()

    @staticmethod
    def _gather(nodes, can_execute):
        """
        List each node's entities by kind, those `can_execute` lets run (None: all).

        Parameters
        ----------
        nodes : tuple of rclpy.node.Node
            The nodes.
        can_execute : callable or None
            The executor's test of an entity (rclpy's `Executor.can_execute`).

        Returns
        -------
        tuple of tuple
            For each node, its subscriptions, timers, clients, services, guard conditions and
            waitables, each a tuple.

        """
        def kept(entities):
            return tuple(entities if can_execute is None else filter(can_execute, entities))
        return tuple((kept(n.subscriptions), kept(n.timers), kept(n.clients), kept(n.services),
                      kept(n.guards), kept(n.waitables)) for n in nodes)

    def _make_handler(self, entity, node, take_from_wait_list):
        """
        Make rclpy's handler of a ready entity, its guard triggered by other threads only.

        The handler takes the executor's guard condition when it is made (here, in the spinning
        thread); it gets one that passes on the triggers of other threads only.

        Parameters
        ----------
        entity : rclpy entity
            The ready subscription, timer, service, client, guard condition or waitable.
        node : rclpy.node.Node
            Its node.
        take_from_wait_list : callable
            rclpy's take for that kind of entity.

        Returns
        -------
        rclpy.task.Task
            The handler, as rclpy's.

        """
        guard = self._guard
        quiet = self._quiet
        if quiet is None or not quiet.made_here(guard):     # one per spinning thread and guard
            quiet = self._quiet = _OtherThreads(guard)
        self._guard = quiet
        try:
            return super()._make_handler(entity, node, take_from_wait_list)
        finally:
            self._guard = guard


class _OtherThreads:
    """A guard condition whose trigger() does nothing in the thread that made this."""

    def __init__(self, guard):
        self._guard, self._thread = guard, threading.get_ident()

    def made_here(self, guard):
        """Tell whether this passes on `guard` and was made by the calling thread."""
        return self._guard is guard and self._thread == threading.get_ident()

    def trigger(self):
        if threading.get_ident() != self._thread:
            self._guard.trigger()

    def __getattr__(self, name):        # handle, destroy: another thread's, mid-swap
        return getattr(self._guard, name)


class _WaitSet:
    """
    An rcl wait set sized for what one executor waits on, kept and refilled for each wait.

    Parameters
    ----------
    executor : LoopExecutor
        Its executor: the guard conditions and the context waited on with the nodes.
    nodes : tuple of rclpy.node.Node
        The nodes waited on.
    generation : int
        The executor's count of wakes when it was built.
    taken : tuple or None
        The entities that their callback groups let run when it was built while a task was in
        progress (`LoopExecutor._gather`); None if none was: then all were.
    entities : tuple
        The entities waited on, as `LoopExecutor._gather` gives them.

    """

    # the order rclpy hands out what one wait found, after the waitables
    ORDER = ('timer', 'subscription', 'guard_condition', 'client', 'service')

    def __init__(self, executor, nodes, generation, taken, entities):
        self.nodes, self.generation, self.taken = nodes, generation, taken
        by_kind = {kind: [] for kind in self.ORDER}
        self.waitables = []                 # (waitable, node)
        for node, (subs, timers, clients, services, guards, waitables) in zip(nodes, entities):
            for kind, listed in zip(self.ORDER, (timers, subs, guards, clients, services)):
                by_kind[kind] += [(e, node) for e in listed if _usable(e.handle)]
            self.waitables += [(w, node) for w in waitables if _usable(w)]
        self.guards = [gc for gc, _ in by_kind['guard_condition']]     # the nodes' own
        # what a ready pointer stands for, and where rclpy hands it out: node by node, a
        # node's entities in ORDER
        ranked = sorted(((nodes.index(node), self.ORDER.index(kind), k), kind, e, node)
                        for kind in self.ORDER for k, (e, node) in enumerate(by_kind[kind]))
        self.found = [(kind, e, node) for _, kind, e, node in ranked]
        self.rank = {kind: {} for kind in self.ORDER}
        for i, (kind, e, _) in enumerate(self.found):
            self.rank[kind][e.handle.pointer] = i
        self.handles = {kind: [e.handle for e, _ in by_kind[kind]] for kind in self.ORDER}
        self.handles['guard_condition'] += [executor._guard.handle, executor._sigint_gc.handle]
        counts = {kind: len(h) for kind, h in self.handles.items()}
        events = 0
        for w, _ in self.waitables:
            n = w.get_num_entities()
            counts['subscription'] += n.num_subscriptions
            counts['guard_condition'] += n.num_guard_conditions
            counts['timer'] += n.num_timers
            counts['client'] += n.num_clients
            counts['service'] += n.num_services
            events += n.num_events
        self.entered = [h for kind in self.ORDER for h in self.handles[kind]]
        self.entered += [w for w, _ in self.waitables] + [executor._context.handle]
        with executor._context.handle:
            self.wait_set = _rclpy.WaitSet(
                counts['subscription'], counts['guard_condition'], counts['timer'],
                counts['client'], counts['service'], events, executor._context.handle)
        self.add = [(self.wait_set.add_subscription, self.handles['subscription']),
                    (self.wait_set.add_client, self.handles['client']),
                    (self.wait_set.add_service, self.handles['service']),
                    (self.wait_set.add_timer, self.handles['timer']),
                    (self.wait_set.add_guard_condition, self.handles['guard_condition'])]

    def wait(self, executor, timeout_nsec):
        """
        Wait once, the entities entered (not destroyed) for as long as rclpy's executor does.

        A guard condition of a node that was triggered and not handled is triggered again
        first, as rclpy does.

        Parameters
        ----------
        executor : LoopExecutor
            The executor.
        timeout_nsec : int
            The wait's timeout (ns): -1 forever, 0 not at all.

        Returns
        -------
        list of tuple or None
            What is ready, (kind, entity, node), in the order rclpy hands it out; None if an
            entity was destroyed since the build.

        Raises
        ------
        ShutdownException, ExternalShutdownException
            The executor or the context shut down during the wait.

        """
        entered = []
        try:
            try:
                for gc in self.guards:
                    if gc._executor_triggered:
                        gc.trigger()
                for h in self.entered:
                    h.__enter__()
                    entered.append(h)
            except InvalidHandle:
                return None
            ws = self.wait_set
            ws.clear_entities()
            for add, handles in self.add:
                for h in handles:
                    add(h)
            for w, _ in self.waitables:
                w.add_to_wait_set(ws)
            ws.wait(timeout_nsec)
            if executor._is_shutdown:
                raise ShutdownException()
            if not executor._context.ok():
                raise ExternalShutdownException()
            ready = [('waitable', w, node) for w, node in self.waitables if w.is_ready(ws)]
            at = []
            for kind in self.ORDER:
                rank = self.rank[kind]
                pointers = ws.get_ready_entities(kind)
                if kind == 'guard_condition':
                    for p in pointers:
                        if p in rank:
                            self.found[rank[p]][1]._executor_triggered = True
                    at += [rank[gc.handle.pointer] for gc in self.guards
                           if gc._executor_triggered]
                else:
                    at += [rank[p] for p in pointers if p in rank]
            return ready + [self.found[i] for i in sorted(at)]
        finally:
            for h in reversed(entered):
                h.__exit__(None, None, None)


def _usable(entity):
    """Tell whether an entity (a handle or a waitable) can be entered: it is not destroyed."""
    try:
        with entity:
            return True
    except InvalidHandle:
        return False

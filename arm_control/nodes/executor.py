"""The executor of every executable but the plant: rclpy's SingleThreadedExecutor, lean."""

import threading

from rclpy.executors import SingleThreadedExecutor


class LoopExecutor(SingleThreadedExecutor):
    """
    rclpy's SingleThreadedExecutor, minus the wake-ups it gives itself after each callback.

    rclpy's executor triggers its own guard condition twice in each callback's handler: when the
    entity is taken and when its callback is done. That is how a MultiThreadedExecutor tells its
    other threads that the entity may be waited on again; in a single thread no one else waits,
    and the trigger only makes the next wait return at once, so every message costs a second
    build of the wait set (every subscription, timer, service, waitable and QoS event handler
    of the node, entered and checked in Python): 18 % of a bare rclpy loop's CPU per lockstep
    step here (docs/benchmarks.md). This executor leaves out those two triggers and nothing
    else: a task made (`create_task`, a future done) still wakes the wait, and a trigger from
    another thread (the controller's parameter worker) still goes through. Anything ready is
    found by the next wait, as before: a subscription with a message, a timer due, a service
    with a request stay ready until taken.

    Parameters
    ----------
    **kwargs : dict
        Passed to SingleThreadedExecutor (context).

    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._quiet = None          # the guard handed to handlers (`_OtherThreads`)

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

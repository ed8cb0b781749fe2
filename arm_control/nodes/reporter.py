"""A node's /diagnostics: the core's `diagnostics.Status` as a DiagnosticArray, once a period."""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.qos import QoSProfile

from . import convert
from ..runtime import diagnostic_windows


class Reporter:
    """
    Publish a node's status on /diagnostics, named '<node>: <task>' as diagnostic_updater does.

    The node asks `due(now_ns)` from a steady-clock timer it has anyway (a timer of its own
    would cost the executor at every wake-up of the loop), then `take`s the window's counts and
    publishes the status the core makes of them.

    Parameters
    ----------
    node : rclpy.node.Node
        The node reported on.
    task : str
        What it does, the second half of the status's name.
    hardware_id : str
        The status's hardware_id (the joints).
    period : float
        The time between reports (s).
    now_ns : int
        The steady clock now: the first report is due a period from it (ns).

    """

    def __init__(self, node, task, hardware_id, period, now_ns):
        self.node, self.name, self.hardware_id = node, f'{node.get_name()}: {task}', hardware_id
        self.period_ns = int(period * 1e9)
        self.due_ns, self.window = now_ns + self.period_ns, diagnostic_windows.Window(now_ns)
        self.pub = convert.publisher(node, DiagnosticArray, '/diagnostics', QoSProfile(depth=10))

    def due(self, now_ns):
        """
        Tell whether the next report is due.

        One a period on average, whatever the timer's own period, but none in a burst after
        the node stood still.

        Parameters
        ----------
        now_ns : int
            The steady clock now (ns).

        Returns
        -------
        bool
            Whether to report now.

        """
        if now_ns < self.due_ns:
            return False
        self.due_ns += self.period_ns
        if self.due_ns <= now_ns:
            self.due_ns = now_ns + self.period_ns
        return True

    def take(self, now_ns, counts):
        """
        Take the window of counts since the last report (`diagnostic_windows.Window`).

        Parameters
        ----------
        now_ns : int
            The steady clock now (ns).
        counts : dict of str to int
            The node's counts since its start, by name.

        Returns
        -------
        seconds : float
            The time since the last report (s).
        grown : collections.Counter
            Each count's growth since then.

        """
        return self.window.take(now_ns, counts)

    def publish(self, status):
        """
        Publish a status on /diagnostics, stamped with the node's clock.

        Parameters
        ----------
        status : diagnostics.Status
            The status the core made.

        """
        msg = DiagnosticArray(status=[DiagnosticStatus(
            level=bytes([status.level]), name=self.name, message=status.message,
            hardware_id=self.hardware_id,
            values=[KeyValue(key=k, value=v) for k, v in status.values])])
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self.pub.publish(msg)

"""A node's log with one throttle per kind of event, so that one flood hides no other."""

import time


class Throttled:
    """
    Log report(level, kind, text) for `tracking.Tracker` and the nodes, throttled by kind.

    Each kind is logged at most once per `period` seconds, with the number held back since its
    last line. Called as report(level, kind, text), level one of 'info', 'warning', 'error'.

    Parameters
    ----------
    logger : rclpy.impl.rcutils_logger.RcutilsLogger
        The node's logger.
    period : float, optional
        The shortest time between two lines of a kind (s).

    """

    def __init__(self, logger, period=1.0):
        self.logger, self.period, self.last = logger, period, {}

    def __call__(self, level, kind, text):
        now = time.monotonic()
        at, held = self.last.get(kind, (-self.period, 0))
        if now - at < self.period:
            self.last[kind] = (at, held + 1)
            return
        self.last[kind] = (now, 0)
        text += f' ({held} more since the last)' if held else ''
        if level == 'error':        # one call site per level: rclpy refuses a site's change
            self.logger.error(text)
        elif level == 'warning':
            self.logger.warning(text)
        else:
            self.logger.info(text)

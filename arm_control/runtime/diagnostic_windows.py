"""
Count what a node did in a diagnostics window: what its counters grew by, and durations.

A node keeps counts from its start; a report judges the window since the one before it
(`diagnostics`), so `Window` turns the counts into what they grew by in the window, and
`Durations` sums the times measured in the loop (an update's, a state's age) until they are
taken.
"""

import collections


class Window:
    """
    What counters grew by since the last `take`, and the seconds since then.

    A counter that went back (the integrator of a new law counts from zero) grew by its value.

    Parameters
    ----------
    now_ns : int
        The time the window starts at (ns, steady time).

    """

    def __init__(self, now_ns):
        self.at_ns, self.last = now_ns, {}

    def take(self, now_ns, counts):
        """
        Close the window and start the next.

        Parameters
        ----------
        now_ns : int
            The time (ns, steady time).
        counts : dict of str to int
            The counts since start.

        Returns
        -------
        seconds : float
            The time since the last take (s).
        grown : collections.Counter
            What each count grew by since then.

        """
        grown = collections.Counter({k: v - self.last.get(k, 0) if v >= self.last.get(k, 0)
                                     else v for k, v in counts.items()})
        seconds = (now_ns - self.at_ns) * 1e-9
        self.at_ns, self.last = now_ns, dict(counts)
        return seconds, grown


class Durations:
    """Durations in ns added one at a time, in the loop: their count, sum and largest."""

    __slots__ = ('count', 'total', 'longest')

    def __init__(self):
        self.count = self.total = self.longest = 0

    def add(self, ns):
        """
        Add one duration.

        Parameters
        ----------
        ns : int
            The duration (ns).

        """
        self.count += 1
        self.total += ns
        if ns > self.longest:
            self.longest = ns

    def take(self):
        """
        Give the durations since the last take and start again.

        Returns
        -------
        count : int
            How many.
        mean, largest : float or None
            Their mean and the largest (s); None without any.

        """
        count, total, longest = self.count, self.total, self.longest
        self.__init__()
        return (count, total / count * 1e-9, longest * 1e-9) if count else (0, None, None)

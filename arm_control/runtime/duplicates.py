"""
The messages a recorder gets twice: on a volatile and a transient-local subscription of a topic.

A transient-local subscription matches only transient-local publishers (it would never hear
`ros2 topic pub`), and a volatile one matches every publisher but gets no history (it would
miss the reference node's latched trajectory). rosbag2 subscribes once, transient local if
every publisher then offers it (a later `ros2 topic pub` is not recorded) and volatile if the
offers are mixed (the latched message is lost). The recorder subscribes both ways instead:
each message a transient-local publisher sends then comes on both, and its history (what it
sent before the recorder joined) on the transient-local one alone. `Duplicates` lets the first
copy of each message through and recognises the second.

A message is known by a key that is the same on both subscriptions: its source timestamp and
its publisher's sequence number (rclpy's MessageInfo), or, where there is no MessageInfo (the
EventsExecutor of the demo), the hash of its bytes; then two publishers' messages of the same
bytes may be taken one for the other's copy (only the one publisher, the reference node, is
transient local in the demo). Two copies of a message reach the two subscriptions' queues
together, so the second comes at most a queue's depth of messages after the first: a key is
held for at least twice that, and a message of a volatile publisher, which comes once, is
forgotten after it.
"""


def key(data, info=None):
    """
    Give what a message is known by on both subscriptions of its topic.

    Parameters
    ----------
    data : bytes
        The serialized message.
    info : dict, optional
        Its rclpy MessageInfo ('source_timestamp', 'publication_sequence_number'); None
        without one.

    Returns
    -------
    tuple or int
        (source timestamp, sequence number), or without `info` the hash of `data` (64 bits:
        with some thousand keys held, a message meets another's hash with a chance of 1e-15).

    """
    return hash(data) if info is None else (info['source_timestamp'],
                                            info['publication_sequence_number'])


class Duplicates:
    """
    Let the first copy of each message of a topic through, whichever subscription it came on.

    Each side keeps the keys of the first copies still waiting for their second, counted (the
    same bytes may come again, without MessageInfo), in two generations of up to twice the
    depth each: when the newer is full, the older is forgotten.

    Parameters
    ----------
    depth : int
        The subscriptions' history depth: how many messages one may come after the other.

    """

    def __init__(self, depth):
        self.size = 2 * depth
        self.waiting = ([{}, {}], [{}, {}])     # each side's (older, newer) key counts

    def first(self, side, k):
        """
        Tell whether a message is the first of its copies, and remember it if so.

        Parameters
        ----------
        side : {0, 1}
            The subscription it came on (volatile, transient local).
        k : tuple or int
            Its `key`.

        Returns
        -------
        bool
            True to record it; False for the second copy of a message already let through,
            whose key it takes from the older generation first.

        """
        for held in self.waiting[1 - side]:
            count = held.get(k)
            if count:
                if count == 1:
                    del held[k]
                else:
                    held[k] = count - 1
                return False
        mine = self.waiting[side]
        newer = mine[1]
        newer[k] = newer.get(k, 0) + 1
        if len(newer) >= self.size:         # the older ones' copies never came (a volatile
            mine[0], mine[1] = newer, {}    # publisher's), or came already
        return True

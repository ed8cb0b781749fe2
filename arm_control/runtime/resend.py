"""
When the reference node sends its trajectory again: to joiners, unless another node publishes.

Controllers subscribe volatile (to take any publisher, as joint_trajectory_controller does), and a
volatile subscription gets no history: so the reference node publishes its trajectory again
when the graph counts a new subscriber, and once more at the next poll (the graph may count a
subscriber a moment before DDS delivers to it). The subscribers that have it already take the
repeat for what it is.

But a repeat reaches every subscriber, and once another node has published on the topic (a
`ros2 topic pub --once`, a planner, a bag played), the newest trajectory may be that node's: a
repeat would replace it in every controller. So when the graph counts another publisher, the
node steps back: it sends nothing again and drops its latched copy (which a transient-local
subscriber joining later would take for the trajectory in force) until it publishes a reference
of its own again (its parameters change). The graph is asked, not the messages: a node's
publisher is in the graph before its first message can arrive and stays there after it, so a
message the reference node never received (its discovery came a moment too late) still makes
it step back.
"""


class Resend:
    """
    Decide, at each poll of the graph, whether the reference node sends its trajectory again.

    Attributes
    ----------
    stepped_back : bool
        Another publisher was counted since the node last published its own reference.

    """

    def __init__(self):
        self.subscribers, self.joined, self.stepped_back = 0, False, False

    def published(self):
        """Note that the node published its own reference: it is the newest again."""
        self.stepped_back = False

    def poll(self, subscribers, publishers):
        """
        Take the graph's counts on the topic; tell whether to send again, or to step back.

        Parameters
        ----------
        subscribers : int
            The subscriptions matched to the node's publisher.
        publishers : int
            The publishers of the topic, the node's own included.

        Returns
        -------
        again : bool
            Send the trajectory again: a subscriber joined at this poll or the one before, and
            no other node has published since the node's own reference.
        step_back : bool
            True at the poll that first counts another publisher since then: drop the latched
            copy, and say so.

        """
        step_back = publishers > 1 and not self.stepped_back
        self.stepped_back = self.stepped_back or step_back
        joined = subscribers > self.subscribers
        again = not self.stepped_back and (joined or self.joined)
        self.joined, self.subscribers = joined, subscribers
        return again, step_back

"""
Recorder node: writes the loop's topics to a rosbag2 bag (MCAP) as they arrive.

Subscribes each topic of `topics` once its type shows up in the graph: volatile, which every
publisher matches, and transient local as well once a publisher offers it, for its latched
message (`duplicates`: each message a transient-local publisher sends comes on both, and is
recorded once). Stores the serialized messages as received. Ctrl-C or SIGTERM ends the spin
between two callbacks (`spin.main`) and the bag is closed: nothing received is lost.
"""

import sys
import time
from pathlib import Path

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile

from . import ros_params, spin
from ..bags import bag_writer
from ..runtime import duplicates
from ..params import declarations, schema

DEPTH = 1000        # each subscription's history: 0.5 s of a lockstep loop's states


class RecorderNode(Node):
    """
    Record the loop's topics to a bag (module docstring).

    Parameters
    ----------
    message_info : bool, optional
        Messages come with their MessageInfo, whose source timestamp and sequence number tell
        the two copies of a message apart from two messages; rclpy's EventsExecutor (the
        demo's) gives none, so it needs False (copies are then known by their bytes).
    **kwargs : dict
        Passed to rclpy.node.Node (context, parameter_overrides, ...).

    Raises
    ------
    schema.ConfigError
        For a bad parameter or a bag that cannot be written.

    """

    def __init__(self, message_info=True, **kwargs):
        super().__init__('recorder', **kwargs)
        self.message_info, self.duplicates, self.latched = message_info, {}, set()
        self.p = ros_params.declare(self, declarations.RECORDER, lambda built: None).p
        name = self.p.bag_name or time.strftime('arm_control_%Y%m%d_%H%M%S')
        try:
            self.bag = bag_writer.BagWriter(Path(self.p.output_dir) / name)
        except bag_writer.BagError as err:
            raise schema.ConfigError(str(err)) from None
        self.wanted = [self.resolve_topic_name(t) for t in self.p.topics]
        self.create_timer(0.1, self.discover)
        self.discover()
        self.get_logger().info(f'recording {self.wanted} to {self.bag.path}')

    def discover(self):
        """Subscribe to the wanted topics that appeared, and transient local once offered."""
        types = dict(self.get_topic_names_and_types())
        for topic in [t for t in self.wanted if t in types]:
            if topic not in self.bag.connections:
                self.bag.add_topic(topic, types[topic][0])
                self.duplicates[topic] = duplicates.Duplicates(DEPTH)
                self.subscribe(topic, DurabilityPolicy.VOLATILE)
            if topic not in self.latched and any(
                    i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                    for i in self.get_publishers_info_by_topic(topic)):
                self.latched.add(topic)
                self.subscribe(topic, DurabilityPolicy.TRANSIENT_LOCAL)

    def subscribe(self, topic, durability):
        """
        Subscribe to a topic added to the bag, raw; its messages go to `take`.

        The transient-local subscription has no QoS-event handlers: it would warn of every
        volatile publisher, which the volatile one records.

        Parameters
        ----------
        topic : str
            The topic.
        durability : rclpy.qos.DurabilityPolicy
            VOLATILE (side 0 of its `duplicates.Duplicates`) or TRANSIENT_LOCAL (side 1).

        """
        side = int(durability == DurabilityPolicy.TRANSIENT_LOCAL)
        callback = (lambda data, info: self.take(topic, side, data, info)) if \
            self.message_info else (lambda data: self.take(topic, side, data))
        self.create_subscription(
            self.message_class(self.bag.connections[topic].msgtype), topic, callback,
            QoSProfile(depth=DEPTH, durability=durability), raw=True,
            event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=not side))

    def take(self, topic, side, data, info=None):
        """
        Record a message unless it is the second copy of one recorded (`duplicates`).

        Parameters
        ----------
        topic : str
            The topic it came on.
        side : {0, 1}
            The subscription it came on: volatile, transient local.
        data : bytes
            The serialized message, as received.
        info : dict, optional
            Its MessageInfo; None without.

        """
        if self.duplicates[topic].first(side, duplicates.key(data, info)):
            self.record(topic, data)

    @staticmethod
    def message_class(msgtype):
        """
        Import the message class of a type name.

        Parameters
        ----------
        msgtype : str
            The type, 'package/msg/Name'.

        Returns
        -------
        type
            The message class.

        """
        package, _, name = msgtype.split('/')
        return getattr(__import__(f'{package}.msg', fromlist=[name]), name)

    def record(self, topic, data):
        """
        Write a message to the bag, stamped with its time of arrival (the node's clock).

        Parameters
        ----------
        topic : str
            The topic it came on.
        data : bytes
            The serialized message, as received.

        """
        self.bag.write(topic, self.get_clock().now().nanoseconds, data)

    def destroy_node(self):
        """Close the bag, say how many messages it holds, and destroy the node."""
        self.bag.close()
        done = f'closed {self.bag.path} with {self.bag.count} messages'
        if self.context.ok():
            self.get_logger().info(done)
        else:           # the context was shut down first, and /rosout with it
            print(f'[recorder] {done}', file=sys.stderr)
        super().destroy_node()


def main(args=None):
    """
    Run the recorder node as an executable (`spin.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    sys.exit(spin.main(RecorderNode, args))

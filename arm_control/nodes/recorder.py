"""
Recorder node: writes the loop's topics to a rosbag2 bag (MCAP) as they arrive.

Subscribes each topic of `topics` once its type shows up in the graph, with the durability its
publisher offers (so a latched trajectory is recorded too), and stores the serialized messages
as received. Ctrl-C or SIGTERM ends the spin between two callbacks (`run.main`) and the bag is
closed: nothing received is lost.
"""

import sys
import time
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile

from . import ros_params, run
from .. import bag, param_schema, param_table


class RecorderNode(Node):
    """
    Record the loop's topics to a bag (module docstring).

    Parameters
    ----------
    **kwargs : dict
        Passed to rclpy.node.Node (context, parameter_overrides, ...).

    Raises
    ------
    param_schema.ConfigError
        For a bad parameter or a bag that cannot be written.

    """

    def __init__(self, **kwargs):
        super().__init__('recorder', **kwargs)
        self.p = ros_params.declare(self, param_table.RECORDER, lambda p: None)
        name = self.p.bag_name or time.strftime('arm_control_%Y%m%d_%H%M%S')
        try:
            self.bag = bag.BagWriter(Path(self.p.output_dir) / name)
        except bag.BagError as err:
            raise param_schema.ConfigError(str(err)) from None
        self.wanted = [self.resolve_topic_name(t) for t in self.p.topics]
        self.create_timer(0.1, self.discover)
        self.discover()
        self.get_logger().info(f'recording {self.wanted} to {self.bag.path}')

    def discover(self):
        """Subscribe to the wanted topics whose publishers have appeared."""
        types = dict(self.get_topic_names_and_types())
        for topic in [t for t in self.wanted if t in types and t not in self.bag.connections]:
            msgtype = types[topic][0]
            self.bag.add_topic(topic, msgtype)
            latched = any(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                          for i in self.get_publishers_info_by_topic(topic))
            qos = QoSProfile(depth=1000, durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                             else DurabilityPolicy.VOLATILE)
            self.create_subscription(self.message_class(msgtype), topic,
                                     lambda data, topic=topic: self.record(topic, data), qos,
                                     raw=True)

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
    Run the recorder node as an executable (`run.main`); exits with its status.

    Parameters
    ----------
    args : list of str, optional
        The command line for rclpy.init (None: sys.argv).

    """
    sys.exit(run.main(RecorderNode, args))

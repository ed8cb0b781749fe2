"""
rosbag2 bags through the `rosbags` library: writing what the recorder receives, reading a run back.

Bags are MCAP (or sqlite3 from `ros2 bag record -s sqlite3`) with `metadata.yaml`, so
`ros2 bag info` and `ros2 bag play` read what the recorder writes.
"""

import contextlib
import signal
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from .simulate import Run

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


class BagError(ValueError):
    """A bag that cannot be written or does not hold a run; the message says what is missing."""


class BagWriter:
    """
    A new MCAP bag at `path` (refused if it exists); `write` takes serialized CDR messages.

    With `hold_sigint` installed, a Ctrl-C that comes while a record is written takes effect
    when the write is done: a KeyboardInterrupt inside the MCAP writer once cut a chunk in half.
    """

    def __init__(self, path):
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f'bag {self.path} exists already: choose another bag_name')
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.connections, self.count = {}, 0

    def add_topic(self, topic, msgtype):
        """Register `topic` of ROS type `msgtype` (e.g. 'sensor_msgs/msg/JointState')."""
        if msgtype not in TYPESTORE.types:
            raise BagError(f'{topic}: type {msgtype} is not known to the Jazzy typestore')
        with _sigint_held():
            self.connections[topic] = self.writer.add_connection(topic, msgtype,
                                                                 typestore=TYPESTORE)

    def write(self, topic, t_ns, data):
        with _sigint_held():
            self.writer.write(self.connections[topic], t_ns, data)
            self.count += 1

    def close(self):
        """Write the summary and metadata.yaml: the bag is complete only after this."""
        with _sigint_held():
            self.writer.close()


_sigint = {'holding': False, 'pending': False}


def hold_sigint():
    """
    Make Ctrl-C wait for the end of any bag write in progress (`BagWriter`), then raise
    KeyboardInterrupt as usual. Call it from the main thread before rclpy.init, whose own
    SIGINT handler then calls this one after shutting its context down.
    """
    def on_sigint(signum, frame):
        if _sigint['holding']:
            _sigint['pending'] = True
        else:
            raise KeyboardInterrupt
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:   # a background job keeps it off
        signal.signal(signal.SIGINT, on_sigint)


@contextlib.contextmanager
def _sigint_held():
    _sigint['holding'] = True
    try:
        yield
    finally:
        _sigint['holding'] = False
        if _sigint['pending']:
            _sigint['pending'] = False
            raise KeyboardInterrupt


def _stamp(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def read_run(path, tau_max):
    """
    The run recorded in a bag: joint_states joined by stamp with the controller's ~/reference.

    Raises BagError naming a missing, unfinished or incomplete bag.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f'no bag at {path}')
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        raise BagError(f'{path} has no metadata.yaml: the bag was not closed (recorder killed '
                       f'with SIGKILL?)')
    try:
        with AnyReader([path], default_typestore=TYPESTORE) as reader:
            states = [c for c in reader.connections if c.topic == '/joint_states']
            refs = [c for c in reader.connections if c.topic.endswith('/reference')
                    and c.msgtype == 'trajectory_msgs/msg/JointTrajectory']
            missing = [name for name, found in (('/joint_states', states),
                                                ('<controller>/reference', refs)) if not found]
            if missing:
                raise BagError(f'{path} lacks topic(s) {", ".join(missing)}; it has '
                               f'{sorted(c.topic for c in reader.connections)}')
            errors = [c for c in reader.connections if c.topic.endswith('/error')
                      and c.msgtype == 'sensor_msgs/msg/JointState']
            rows, ref_rows, cmd_rows = {}, {}, {}
            for conn, _, raw in reader.messages(connections=states + refs + errors):
                msg = reader.deserialize(raw, conn.msgtype)
                if conn in states:
                    rows[_stamp(msg)] = (msg.position, msg.velocity, msg.effort)
                elif conn in refs:
                    ref_rows[_stamp(msg)] = (msg.points[0].positions, msg.points[0].velocities)
                else:
                    cmd_rows[_stamp(msg)] = msg.effort
    except BagError:
        raise
    except Exception as err:    # rosbags raises several types for damaged bags
        raise BagError(f'cannot read bag {path}: {err}') from None
    return _join(path, rows, ref_rows, cmd_rows, tau_max)


def _join(path, rows, ref_rows, cmd_rows, tau_max):
    """
    One Run row per state that has a reference of its stamp and a next state.

    A state's effort is the torque applied over the step before it, so row k takes the effort of
    the next state; the command before saturation (the controller's ~/error effort) is NaN where
    it was not recorded.
    """
    stamps = sorted(set(rows) & set(ref_rows))
    following = sorted(rows)
    after = {s: following[i + 1] for i, s in enumerate(following[:-1])}
    stamps = [s for s in stamps if s in after]
    if not stamps:
        raise BagError(f'{path}: no joint_states message has a reference of the same stamp')
    nan = [np.nan] * len(rows[stamps[0]][0])
    return Run(t=(np.array(stamps) - stamps[0]) * 1e-9,
               q=np.array([rows[s][0] for s in stamps]),
               dq=np.array([rows[s][1] for s in stamps]),
               q_d=np.array([ref_rows[s][0] for s in stamps]),
               dq_d=np.array([ref_rows[s][1] for s in stamps]),
               tau_command=np.array([cmd_rows.get(s, nan) for s in stamps]),
               tau=np.array([rows[after[s]][2] for s in stamps]), tau_max=tau_max)

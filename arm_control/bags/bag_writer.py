"""
rosbag2 bags through the `rosbags` library: writing what the recorder receives.

Bags are MCAP (or sqlite3 from `ros2 bag record -s sqlite3`) with `metadata.yaml`, so
`ros2 bag info` and `ros2 bag play` read what the recorder writes; `reindex` repairs one its
recorder did not close, and `bag_reader` reads a run back.
"""

import contextlib
import signal
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer

from ..messages.typestore import TYPESTORE


class BagError(ValueError):
    """A bag that cannot be written or does not hold a run; the message says what is missing."""


class BagWriter:
    """
    A new MCAP bag at `path` (refused if it exists); `write` takes serialized CDR messages.

    With `hold_sigint` installed, a Ctrl-C that comes while a record is written takes effect
    when the write is done: a KeyboardInterrupt inside the MCAP writer can cut a chunk in half.

    Parameters
    ----------
    path : str or pathlib.Path
        The bag's directory, created with its parents.

    Raises
    ------
    BagError
        A bag at `path` exists already, or its directory cannot be made (naming the path).

    """

    def __init__(self, path):
        self.path = Path(path)
        if self.path.exists():
            raise BagError(f'bag {self.path} exists already: choose another bag_name')
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
            self.writer.open()
        except OSError as err:      # a parent that is a file, no such device, no permission
            raise BagError(f'cannot write the bag {self.path}: {err.filename}: '
                           f'{err.strerror}') from None
        self.connections, self.count = {}, 0

    def add_topic(self, topic, msgtype):
        """
        Register a topic, whose messages `write` then takes.

        Parameters
        ----------
        topic : str
            The topic's name, e.g. '/joint_states'.
        msgtype : str
            Its ROS type, e.g. 'sensor_msgs/msg/JointState'.

        Raises
        ------
        BagError
            A type the Jazzy typestore does not know, naming the topic.

        """
        if msgtype not in TYPESTORE.types:
            raise BagError(f'{topic}: type {msgtype} is not known to the Jazzy typestore')
        with _sigint_held():
            self.connections[topic] = self.writer.add_connection(topic, msgtype,
                                                                 typestore=TYPESTORE)

    def write(self, topic, t_ns, data):
        """
        Write one serialized message.

        Parameters
        ----------
        topic : str
            A topic registered with `add_topic`.
        t_ns : int
            The message's time in the bag (ns).
        data : bytes
            The message, serialized CDR as DDS delivers it.

        """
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
    Make Ctrl-C wait for the end of any bag write in progress (`BagWriter`).

    Then it raises KeyboardInterrupt as usual. Call it from the main thread before rclpy.init,
    whose own SIGINT handler then calls this one after shutting its context down. A process
    that ignores SIGINT (a background job) keeps ignoring it.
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


def write_run(path, run, joints):
    """
    Write an offline run as the plant publishes it: a bag of joint_states.

    State k has the run's q, q' at t_k and, as effort, the torque applied over the step before
    it (none before the first: 0), as the plant node publishes them.

    Parameters
    ----------
    path : str or pathlib.Path
        The bag's directory, new.
    run : simulate.Run
        A single run.
    joints : sequence of str
        The joints' names.

    """
    types = TYPESTORE.types
    writer, topic, msgtype = BagWriter(path), '/joint_states', 'sensor_msgs/msg/JointState'
    writer.add_topic(topic, msgtype)
    effort = np.vstack([np.zeros(run.tau.shape[1:]), run.tau[:-1]])
    try:
        for t, q, dq, tau in zip(run.t, run.q, run.dq, effort):
            ns = int(round(t * 1e9))
            header = types['std_msgs/msg/Header'](stamp=types['builtin_interfaces/msg/Time'](
                sec=ns // 10**9, nanosec=ns % 10**9), frame_id='')
            msg = types[msgtype](header=header, name=list(joints), position=q, velocity=dq,
                                 effort=tau)
            writer.write(topic, ns, TYPESTORE.serialize_cdr(msg, msgtype))
    finally:
        writer.close()

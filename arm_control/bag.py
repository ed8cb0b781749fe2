"""
rosbag2 bags through the `rosbags` library: writing what the recorder receives, reading a run back.

Bags are MCAP (or sqlite3 from `ros2 bag record -s sqlite3`) with `metadata.yaml`, so
`ros2 bag info` and `ros2 bag play` read what the recorder writes; `reindex` repairs one its
recorder did not close. Also the JointTrajectory of a YAML file (`trajectory_file`), read as the
controller reads one off the wire.
"""

import contextlib
import signal
from pathlib import Path

import numpy as np
import yaml
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from . import cdr, stamps, tracking
from .simulate import Run

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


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
        A bag at `path` exists already.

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


TRAJECTORY = 'trajectory_msgs/msg/JointTrajectory'


def trajectory_file(path):
    """
    Read the JointTrajectory of a YAML file as the controller reads one off the wire.

    The file is in the form `ros2 topic pub` takes and `ros2 topic echo` prints (joint_names;
    points of positions, velocities, accelerations, effort and time_from_start {sec, nanosec};
    header.stamp); its first document is read (echo ends each message with ---). The message
    is serialized and read back with the controller's checks (`cdr.read_joint_trajectory`).

    Parameters
    ----------
    path : str or pathlib.Path
        The YAML file.

    Returns
    -------
    cdr.JointTrajectory
        The trajectory: times (s), positions (rad), velocities (rad/s), accelerations
        (rad/s^2) and effort (N m) of its points.

    Raises
    ------
    ValueError
        An unreadable file or a trajectory the controller refuses, naming the file.

    """
    types = TYPESTORE.types
    try:
        with open(path, encoding='utf-8') as f:
            tree = next(yaml.safe_load_all(f), None)
        if not isinstance(tree, dict) or not all(isinstance(p, dict) for p in
                                                 tree.get('points') or []):
            raise ValueError('expected a map with joint_names and points, each point a map '
                             'of positions (velocities, accelerations, effort) and '
                             'time_from_start')

        def stamp(kind, value):
            value = value or {}
            return types[f'builtin_interfaces/msg/{kind}'](sec=int(value.get('sec', 0)),
                                                           nanosec=int(value.get('nanosec', 0)))

        points = [types['trajectory_msgs/msg/JointTrajectoryPoint'](
            **{f: np.array(point.get(f) or [], float) for f in cdr.FIELDS},
            time_from_start=stamp('Duration', point.get('time_from_start')))
            for point in tree.get('points') or []]
        header = types['std_msgs/msg/Header'](stamp=stamp('Time', (tree.get('header') or {})
                                                          .get('stamp')), frame_id='')
        msg = types[TRAJECTORY](header=header, joint_names=[str(j) for j in tree.get(
            'joint_names') or []], points=points)
        return cdr.read_joint_trajectory(TYPESTORE.serialize_cdr(msg, TRAJECTORY))
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f'trajectory {path}: {getattr(err, "strerror", None) or err}'
                         .splitlines()[0]) from None
    except (ValueError, TypeError, AttributeError, OverflowError) as err:
        raise ValueError(f'trajectory {path}: {err}'.splitlines()[0]) from None


def read_run(path, tau_max, joints=('joint1', 'joint2'), max_gap=1.0):
    """
    Read the run recorded in a bag: joint_states joined by stamp with the reference followed.

    The reference is the controller's ~/reference where the bag has it. A bag of joint_states
    and the trajectories alone (`/joint_trajectory`, or a joint_trajectory_controller's
    `/<name>/joint_trajectory`), as `ros2 bag record` gives for any ros2_control robot, has its
    reference rebuilt: the trajectories and states go through a `tracking.Tracker`, the
    controller's own stream logic, in the order they were recorded. The command before
    saturation is the controller's ~/error effort, NaN where the bag does not have it.

    Parameters
    ----------
    path : str or pathlib.Path
        The bag (a directory with metadata.yaml, MCAP or sqlite3).
    tau_max : float or array_like, shape (n,)
        The torque limit (N m): one, or one per joint (a URDF arm's).
    joints : sequence of str, optional
        The joints, the order of q when the reference is rebuilt from trajectories.
    max_gap : float, optional
        The controller's max_stamp_jump (s), used when the reference is rebuilt.

    Returns
    -------
    simulate.Run
        One row per state that has a reference of its stamp and a next state; t from 0 (s).

    Raises
    ------
    BagError
        A missing, unfinished (no metadata.yaml), unreadable or incomplete bag, saying what is
        missing.

    """
    path, tau_max = Path(path), np.asarray(tau_max, float) if np.ndim(tau_max) else tau_max
    if not path.exists():
        raise BagError(f'no bag at {path}')
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        raise BagError(f'{path} has no metadata.yaml: the bag was not closed (recorder killed '
                       f'with SIGKILL?); `arm-control analyze --reindex` rebuilds it')
    try:
        with AnyReader([path], default_typestore=TYPESTORE) as reader:
            states = [c for c in reader.connections if c.topic == '/joint_states']
            refs = [c for c in reader.connections if c.topic.endswith('/reference')
                    and c.msgtype == TRAJECTORY]
            trajectories = [] if refs else [
                c for c in reader.connections if c.msgtype == TRAJECTORY and (
                    c.topic == '/joint_trajectory' or c.topic.endswith('/joint_trajectory'))]
            missing = [name for name, found in (
                ('/joint_states', states),
                ('<controller>/reference or a joint_trajectory', refs or trajectories))
                if not found]
            if missing:
                raise BagError(f'{path} lacks topic(s) {", ".join(missing)}; it has '
                               f'{sorted(c.topic for c in reader.connections)}')
            if len({c.topic for c in trajectories}) > 1:
                raise BagError(f'{path}: which trajectories did the controller follow? '
                               f'{sorted({c.topic for c in trajectories})}')
            errors = [c for c in reader.connections if c.topic.endswith('/error')
                      and c.msgtype == 'sensor_msgs/msg/JointState']
            tracker = tracking.Tracker(joints, max_gap=max_gap) if trajectories else None
            order = tracking.JointOrder(joints)
            rows, ref_rows, cmd_rows = {}, {}, {}
            for conn, _, raw in reader.messages(connections=states + refs + trajectories +
                                                errors):
                if conn in trajectories:
                    with contextlib.suppress(ValueError):       # the controller refuses it
                        tracker.trajectory(cdr.read_joint_trajectory(raw))
                    continue
                msg = reader.deserialize(raw, conn.msgtype)
                t_ns = stamps.ns(msg.header.stamp)
                if conn in refs:
                    ref_rows[t_ns] = (msg.points[0].positions, msg.points[0].velocities)
                elif conn in errors:
                    cmd_rows[t_ns] = msg.effort
                elif tracker is None:
                    rows[t_ns] = (msg.position, msg.velocity, msg.effort)
                elif (row := _joint_arrays(msg, order)) is not None:
                    rows[t_ns] = row
                    step = tracker.state(t_ns, row[0], row[1])
                    if step is not None:
                        ref_rows[t_ns] = (step.ref.q, step.ref.dq)
    except BagError:
        raise
    except Exception as err:    # rosbags raises several types for damaged bags
        raise BagError(f'cannot read bag {path}: {err}') from None
    return _join(path, rows, ref_rows, cmd_rows, tau_max)


def _joint_arrays(msg, order):
    """
    Give q, q' and the effort of a JointState in the order of the joints (`tracking.JointOrder`).

    None for a state the controller skips. An effort not given is NaN.
    """
    try:
        q, dq = order(list(msg.name), msg.position, msg.velocity)
    except ValueError:
        return None
    effort = order.take(msg.effort) if len(msg.effort) == len(msg.name) else \
        np.full(len(order.joints), np.nan)
    return q, dq, effort


def _join(path, rows, ref_rows, cmd_rows, tau_max):
    """
    Join the rows into a Run: one row per state with a reference of its stamp and a next state.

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

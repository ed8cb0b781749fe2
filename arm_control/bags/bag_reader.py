"""
Read the run recorded in a bag back: joint_states joined by stamp with the reference followed.

The bags are rosbag2's (`bag_writer`: MCAP or sqlite3 with metadata.yaml), read through `rosbags`.
"""

import contextlib
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader

from ..messages import cdr, joint_messages, stamps
from ..runtime import tracking
from .bag_writer import BagError
from ..messages.typestore import TRAJECTORY, TYPESTORE
from ..sim.simulate import Run


def read_run(path, tau_max, joints=('joint1', 'joint2'), max_gap=1.0, mimic=()):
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
    mimic : sequence of tuple, optional
        The URDF's mimic joints (`arms.Arm.mimic`), which trajectories may name.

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
            tracker = tracking.Tracker(joints, max_gap=max_gap, mimic=mimic) if trajectories \
                else None
            order = joint_messages.JointOrder(joints)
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


def read_joint_states(path, joints):
    """
    Read the joint_states of a bag alone: times, positions, velocities and efforts.

    For identification, which needs no reference: states in the joints' order (by name, as the
    controller takes them), one per stamp; an effort not given is NaN.

    Parameters
    ----------
    path : str or pathlib.Path
        The bag (a directory with metadata.yaml, MCAP or sqlite3).
    joints : sequence of str
        The joints, the order of the arrays.

    Returns
    -------
    t : ndarray, shape (N,)
        Times of the states from the first (s).
    q, dq, effort : ndarray, shape (N, n)
        Positions (rad), velocities (rad/s) and efforts (N m) as recorded.

    Raises
    ------
    BagError
        A missing, unfinished or unreadable bag, or one without joint_states of these joints.

    """
    path = Path(path)
    if not path.exists():
        raise BagError(f'no bag at {path}')
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        raise BagError(f'{path} has no metadata.yaml: the bag was not closed (recorder killed '
                       f'with SIGKILL?); `arm-control analyze --reindex` rebuilds it')
    order, rows = joint_messages.JointOrder(joints), {}
    try:
        with AnyReader([path], default_typestore=TYPESTORE) as reader:
            states = [c for c in reader.connections if c.topic == '/joint_states']
            if not states:
                raise BagError(f'{path} lacks topic /joint_states; it has '
                               f'{sorted(c.topic for c in reader.connections)}')
            for conn, _, raw in reader.messages(connections=states):
                msg = reader.deserialize(raw, conn.msgtype)
                row = _joint_arrays(msg, order)
                if row is not None:
                    rows[stamps.ns(msg.header.stamp)] = row
    except BagError:
        raise
    except Exception as err:    # rosbags raises several types for damaged bags
        raise BagError(f'cannot read bag {path}: {err}') from None
    if not rows:
        raise BagError(f'{path}: no joint_states message names the joints {list(joints)}')
    times = sorted(rows)
    return ((np.array(times) - times[0]) * 1e-9,
            *(np.array([rows[k][i] for k in times]) for i in range(3)))


def _joint_arrays(msg, order):
    """
    Give q, q' and the effort of a JointState in the joints' order (`joint_messages.JointOrder`).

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

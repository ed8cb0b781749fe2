"""A JointTrajectory from a YAML file, read as the controller reads one off the wire."""

import numpy as np
import yaml

from . import cdr
from .ros_yaml import Loader
from .typestore import TRAJECTORY, TYPESTORE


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
            tree = next(yaml.load_all(f, Loader=Loader), None)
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


def write_trajectory_file(path, joint_names, times, positions, velocities, accelerations,
                          comment=''):
    """
    Write a JointTrajectory as YAML, the form `trajectory_file` and `ros2 topic pub` take.

    Every value is written with all its digits (repr), so the file reads back as it was.

    Parameters
    ----------
    path : str or pathlib.Path
        The file, replaced if it exists.
    joint_names : sequence of str
        The joints.
    times : array_like, shape (m,)
        Each point's time from start (s), increasing.
    positions, velocities, accelerations : array_like, shape (m, n)
        Each point's q (rad), q' (rad/s) and q'' (rad/s^2).
    comment : str, optional
        Lines written first, each as a YAML comment.

    """
    def row(x):
        return '[' + ', '.join(repr(float(v)) for v in x) + ']'

    lines = [f'# {line}'.rstrip() for line in comment.splitlines()]
    lines.append('joint_names: [' + ', '.join(str(j) for j in joint_names) + ']')
    lines.append('points:')
    for t, q, dq, ddq in zip(times, positions, velocities, accelerations):
        ns = int(round(float(t) * 1e9))
        lines += [f'- positions: {row(q)}', f'  velocities: {row(dq)}',
                  f'  accelerations: {row(ddq)}',
                  f'  time_from_start: {{sec: {ns // 10**9}, nanosec: {ns % 10**9}}}']
    with open(path, 'w', encoding='utf-8') as f:
        f.write('\n'.join(lines) + '\n')

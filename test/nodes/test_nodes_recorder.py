"""
The recorder node's subscriptions: every publisher of a topic, whatever its durability, once.

The bags it writes, read back and analysed, and its signals: test_bag, test_reindex. Which
copy of a message is the second: test_duplicates.
"""

import contextlib

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.studies import analysis
from arm_control.bags import bag_reader
from arm_control.nodes.recorder import RecorderNode
from conftest import overrides, start_loop
from support import mcap_messages

LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def trajectory(*q):
    return JointTrajectory(joint_names=['joint1', 'joint2'], points=[
        JointTrajectoryPoint(positions=list(q))])


def close(ros, rec):
    ros.nodes.remove(rec)
    ros.executor.remove_node(rec)
    rec.destroy_node()                      # closes the bag


@pytest.mark.parametrize('message_info', [True, False])
def test_every_publisher_of_a_topic_is_recorded_once_whatever_its_durability(
        ros, tmp_path, message_info):
    """
    Record a latched publisher's message sent before the recorder, and every later one.

    Those of a transient-local publisher (the reference node's QoS) and of a volatile one (what
    `ros2 topic pub` offers), interleaved: each once, each publisher's in the order sent. With
    and without MessageInfo (the demo's EventsExecutor gives none).
    """
    node = ros.node('publishers')
    latched = node.create_publisher(JointTrajectory, 'joint_trajectory', LATCHED)
    latched.publish(trajectory(0.0, 0.0))                   # before the recorder: latched
    rec = ros.add(RecorderNode(message_info, context=ros.context, parameter_overrides=overrides(
        {'output_dir': str(tmp_path), 'bag_name': 'mixed', 'topics': ['joint_trajectory']})))
    ros.spin_until(lambda: rec.bag.count == 1)
    volatile = node.create_publisher(JointTrajectory, 'joint_trajectory', 10)
    with contextlib.suppress(TimeoutError):     # matched, unless the recorder refuses it
        ros.spin_until(lambda: volatile.get_subscription_count() and
                       latched.get_subscription_count() == 2, timeout=5)
    sent = {latched: [(0.0, 0.0)], volatile: []}
    for k in range(1, 9):       # each sends some of its own messages again (the same bytes)
        pub = latched if k % 2 else volatile
        sent[pub].append(sent[pub][-2] if k in (5, 8) else (0.1 * k, -0.1 * k))
        pub.publish(trajectory(*sent[pub][-1]))
    with contextlib.suppress(TimeoutError):
        ros.spin_until(lambda: rec.bag.count >= 9, timeout=5)
    ros.spin_for(0.3)                                       # and no more come
    close(ros, rec)
    got = [tuple(m.points[0].positions) for _, _, _, m in mcap_messages(tmp_path / 'mixed')]
    assert sorted(got) == sorted(sent[latched] + sent[volatile])
    for mine in sent.values():                              # each publisher's in order
        assert [g for g in got if g in mine] == mine


def test_a_trajectory_sent_by_hand_mid_run_is_recorded_and_analysed(ros, tmp_path):
    """
    Analyse a run whose trajectory was sent by hand: the reference rebuilt is the one followed.

    The reference node's trajectory is latched, and a volatile one arrives mid-run (the
    plant held while it reaches every node, so each node has it before the same state).
    `analyze` of the bag of /joint_states and /joint_trajectory alone gives the reference and
    every metric of the full bag, which has the controller's own ~/reference: a run that holds
    its new target reports no steady-state error.
    """
    recorders = [ros.add(RecorderNode(context=ros.context, parameter_overrides=overrides(
        {'output_dir': str(tmp_path), 'bag_name': name, **topics}))) for name, topics in (
        ('full', {}), ('two', {'topics': ['joint_states', 'joint_trajectory']}))]
    _, ctl, plant, _ = start_loop(
        ros, 'pdg', {'kind': 'step'}, listeners=4,
        ready=lambda: [len(r.bag.connections) for r in recorders] == [5, 2] and all(
            r.bag.count for r in recorders))
    pub = ros.node('cli').create_publisher(JointTrajectory, 'joint_trajectory', 10)
    with contextlib.suppress(TimeoutError):     # the controller and the two recorders
        ros.spin_until(lambda: pub.get_subscription_count() >= 3, timeout=10)
    ros.spin_until(lambda: plant.stepper.k >= 1000, timeout=240)
    ros.executor.remove_node(plant)             # no state until every node has it
    counts = [r.bag.count for r in recorders]
    pub.publish(trajectory(0.45, 0.45))
    ros.spin_until(lambda: (ctl.tracker.pending or ctl.tracker.current)[1][1].tolist() == [
        [0.45, 0.45]])
    with contextlib.suppress(TimeoutError):
        ros.spin_until(lambda: all(r.bag.count > c for r, c in zip(recorders, counts)),
                       timeout=5)
    ros.executor.add_node(plant)
    ros.spin_until(lambda: plant.stepper.k >= 2500, timeout=240)
    for rec in recorders:
        close(ros, rec)
    full, two = (bag_reader.read_run(tmp_path / name, 1.18) for name in ('full', 'two'))
    assert np.all(full.q_d[-1] == [0.45, 0.45])             # the controller followed it
    assert len(full.t) == len(two.t) >= 2490
    for key in ('t', 'q', 'q_d', 'dq_d', 'tau'):
        assert np.max(np.abs(getattr(full, key) - getattr(two, key))) < 1e-9, key
    got, want = analysis.metrics(two), analysis.metrics(full)
    for key in want:
        assert np.allclose(np.array(got[key], float), np.array(want[key], float), rtol=0,
                           atol=1e-9, equal_nan=True), key
    assert np.max(np.abs(got['steady_state_error'])) < 1e-3

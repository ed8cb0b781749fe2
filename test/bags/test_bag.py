"""Recording runs to rosbag2 bags, reading them back, and analysing them."""

import os
import shutil
import signal
import threading
import time

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer

from arm_control.studies import analysis, offline, scenarios
from arm_control.bags import bag_reader, bag_writer
from arm_control.cli import command_line
from arm_control.params import declarations, schema
from arm_control.reference.trajectory import Trajectory
from arm_control.reference.sample import Sample
from arm_control.messages.typestore import TYPESTORE
from arm_control.nodes.recorder import RecorderNode
from conftest import (Ros, bag_joint_state, bag_trajectory, overrides, start_loop,
                      write_bag)
from support import TYPES, mcap_messages, recorder_process


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """
    Record a 1.5 s PD+G step in lockstep once a process; give (bag path, states seen).

    In-process, on the EventsExecutor: the bag, not the executables' executor, is what its
    tests judge, and they read the bag and write nothing into it.
    """
    ros, out = Ros(events=True), tmp_path_factory.mktemp('recorded')
    try:
        rec = ros.add(RecorderNode(message_info=False, context=ros.context,
                                   parameter_overrides=overrides({'output_dir': str(out),
                                                                  'bag_name': 'run'})))
        _, _, plant, states = start_loop(ros, 'pdg', {'kind': 'step'}, listeners=3,
                                         ready=lambda: len(rec.bag.connections) == 5)
        ros.spin_until(lambda: plant.stepper.k >= 1500, timeout=240)
        ros.nodes.remove(rec)
        ros.executor.remove_node(rec)
        rec.destroy_node()                      # closes the bag
        return out / 'run', list(states)
    finally:
        ros.close()


@pytest.mark.events
@pytest.mark.slow
@pytest.mark.parametrize('law, kind', [('pdg', 'waypoints'), ('ctc', 'sine')])
def test_a_bag_of_joint_states_and_trajectories_gives_the_metrics_of_the_full_bag(
        ros, tmp_path, law, kind):
    """
    Analyse what `ros2 bag record /joint_states /joint_trajectory` gives as the full bag.

    The reference rebuilt from the recorded trajectories (waypoints: positions only, linear
    from the measured state at (0.3, -0.2); sine: quintic) equals the controller's own
    ~/reference of the same run, and so do the metrics.
    """
    recorders = [ros.add(RecorderNode(
        message_info=not ros.events, context=ros.context, parameter_overrides=overrides(
            {'output_dir': str(tmp_path), 'bag_name': name, **topics})))
        for name, topics in (
        ('full', {}), ('two', {'topics': ['joint_states', 'joint_trajectory']}))]
    _, _, plant, _ = start_loop(
        ros, law, {'kind': kind}, {'initial_position': [0.3, -0.2]}, listeners=4,
        ready=lambda: [len(r.bag.connections) for r in recorders] == [5, 2] and all(
            r.bag.count for r in recorders))       # the trajectory is recorded before a state
    ros.spin_until(lambda: plant.stepper.k >= 1500, timeout=240)
    for rec in recorders:
        ros.nodes.remove(rec)
        ros.executor.remove_node(rec)
        rec.destroy_node()
    with AnyReader([tmp_path / 'two']) as reader:
        assert {c.topic for c in reader.connections} == {'/joint_states', '/joint_trajectory'}
    full, two = (bag_reader.read_run(tmp_path / name, 1.18) for name in ('full', 'two'))
    assert len(full.t) == len(two.t) >= 1490
    for key in ('t', 'q', 'q_d', 'dq_d', 'tau'):
        assert np.max(np.abs(getattr(full, key) - getattr(two, key))) < 1e-9, key
    assert np.ptp(full.q_d[:, 0]) > 0.5                 # the reference moves
    got, want = analysis.metrics(two), analysis.metrics(full)
    for key in want:
        assert np.allclose(np.array(got[key], float), np.array(want[key], float), rtol=0,
                           atol=1e-9, equal_nan=True), key


def test_recorded_trajectories_are_replayed_in_recorded_order(tmp_path, capsys):
    """
    Start each trajectory at the first state recorded after it.

    It starts from that measured state, at its stamp if it has one; a refused one changes
    nothing; joints are matched by name.
    """
    joints, names = ['joint1', 'joint2'], ['joint2', 'gripper', 'joint1']
    epoch, n = 5 * 10**9, 1000
    t = np.arange(n) * 10**6 * 1e-9      # as the stamps give it
    q = np.column_stack([0.3 + 0.2 * np.sin(3 * t), -0.2 + 0.1 * np.cos(2 * t)])
    dq = np.column_stack([0.6 * np.cos(3 * t), -0.2 * np.sin(2 * t)])
    state_type, traj_type = 'sensor_msgs/msg/JointState', TYPES['/joint_trajectory']

    def state(k):
        row = [q[k, 1], 0.0, q[k, 0]], [dq[k, 1], 0.0, dq[k, 0]], [0.0] * 3
        return ('/joint_states', state_type, epoch + k * 10**6,
                bag_joint_state(epoch + k * 10**6, names, *row))

    def trajectory(before, stamp, *fields, names=joints):
        return ('/joint_trajectory', traj_type, epoch + before * 10**6 - 1,
                bag_trajectory(stamp, names, *fields))
    linear = ([0.5], [[1.0, -1.0]])
    cubic = ([0.2, 0.4], [[0.5, 0.5], [0.0, 0.2]], [[0.0, 1.0], [0.0, 0.0]])
    stamped = ([0.05], [[-0.3, 0.4]])
    write_bag(tmp_path / 'replay', [trajectory(0, 0, *linear)] + [state(k) for k in range(400)] +
              [trajectory(400, 0, *cubic)] + [state(k) for k in range(400, 600)] +
              [trajectory(600, 0, *linear, names=['a', 'b'])] +        # refused: other joints
              [state(k) for k in range(600, 700)] +
              [trajectory(700, epoch + 900 * 10**6, *stamped)] +       # starts at t = 0.9 s
              [state(k) for k in range(700, n)])

    def started(k, t0, times, positions, velocities=None):
        return Trajectory(times, positions, velocities, t0=t0, start=Sample(
            q[k], dq[k], np.zeros(2)))
    a, b, c = started(0, 0.0, *linear), started(400, 0.4, *cubic), started(700, 0.9, *stamped)
    want = [(a if k < 400 else b if k < 700 else c).sample(t[k]) for k in range(n - 1)]
    run = bag_reader.read_run(tmp_path / 'replay', 1.18, joints)
    np.testing.assert_array_equal(run.t, t[:-1])
    np.testing.assert_array_equal(run.q, q[:-1])
    np.testing.assert_allclose(run.q_d, [w.q for w in want], rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.dq_d, [w.dq for w in want], rtol=0, atol=1e-12)
    assert np.ptp(run.q_d[400:700, 1]) > 0.3                   # the cubic moves
    assert np.all(run.q_d[700:901] == q[700]) and np.all(run.q_d[950:] == [-0.3, 0.4])
    assert command_line.main(['analyze', str(tmp_path / 'replay')]) == 0   # the command too


def test_bag_holds_every_message_in_order_with_types_and_stamps(recorded):
    """An independent reader (mcap) finds each published state, in order, with its stamp."""
    path, states = recorded
    assert (path / 'metadata.yaml').exists()
    messages = mcap_messages(path)
    for type_name, topic, _, _ in messages:
        assert TYPES[topic] == type_name.replace('/msg/', '/msg/')
    assert {t for _, t, _, _ in messages} == set(TYPES)
    recorded_states = [m for _, t, _, m in messages if t == '/joint_states']
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in recorded_states]
    seen = [s.header.stamp.sec * 10**9 + s.header.stamp.nanosec for s in states]
    assert stamps == seen[:len(stamps)] and len(stamps) >= 1500
    assert stamps == list(range(0, 10**6 * len(stamps), 10**6))    # none lost, in order
    assert [list(m.position) for m in recorded_states] == [
        list(s.position) for s in states[:len(stamps)]]
    log_times = [lt for _, _, lt, _ in messages]
    assert log_times == sorted(log_times)
    commands = [m for _, t, _, m in messages if t == '/effort_controller/commands']
    assert len(commands) >= len(stamps) - 1                        # one answer per state


def test_metrics_from_bag_equal_the_offline_run(recorded):
    """Metrics of the recorded run equal those of the offline simulation of the same run."""
    path, _ = recorded
    run = bag_reader.read_run(path, 1.18)
    base = [schema.defaults(s)
            for s in (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE)]
    scenario = next(s for s in scenarios.SECTION_7 if s.name == 'pdg_step')
    same = offline.run(*scenarios.parameters(scenario, *base), duration=len(run.t) / 1000.0)
    assert np.max(np.abs(run.q - same.q)) < 1e-9
    assert np.max(np.abs(run.tau - same.tau)) < 1e-9
    got, want = analysis.metrics(run), analysis.metrics(same)
    for key in want:
        assert np.allclose(np.array(got[key], float), np.array(want[key], float), atol=1e-9,
                           equal_nan=True), key


def test_analyze_reads_sqlite3_bags_and_names_what_is_missing(recorded, tmp_path, capsys):
    """
    Analyse a sqlite3 copy (as `ros2 bag record -s sqlite3` writes) the same.

    Bad bags fail with one clear line.
    """
    path, _ = recorded
    sqlite = tmp_path / 'sqlite_run'
    with AnyReader([path]) as reader:
        writer = Writer(sqlite, version=9, storage_plugin=StoragePlugin.SQLITE3)
        writer.open()
        conns = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=TYPESTORE)
                 for c in reader.connections}
        for c, t, raw in reader.messages():
            writer.write(conns[c.id], t, raw)
        writer.close()
    assert command_line.main(['analyze', str(path), str(sqlite), '--json']) == 0
    import json
    both = json.loads(capsys.readouterr().out)
    assert both['run'] == both['sqlite_run']

    unfinished = tmp_path / 'unfinished'
    shutil.copytree(path, unfinished)
    (unfinished / 'metadata.yaml').unlink()
    assert command_line.main(['analyze', str(unfinished)]) == 2
    assert 'metadata.yaml' in capsys.readouterr().err

    partial = tmp_path / 'partial'
    with AnyReader([path]) as reader:
        writer = Writer(partial, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        keep = [c for c in reader.connections if c.topic == '/joint_states']
        out = writer.add_connection('/joint_states', keep[0].msgtype, typestore=TYPESTORE)
        for _, t, raw in reader.messages(connections=keep):
            writer.write(out, t, raw)
        writer.close()
    assert command_line.main(['analyze', str(partial)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and '<controller>/reference' in err


@pytest.mark.events
def test_recorder_refuses_to_overwrite(ros, recorded):
    """A bag that exists is never overwritten: the recorder stops with a ConfigError."""
    path, _ = recorded
    with pytest.raises(schema.ConfigError, match='exists'):
        RecorderNode(context=ros.context, parameter_overrides=overrides(
            {'output_dir': str(path.parent), 'bag_name': path.name}))


@pytest.mark.events
def test_recorder_refuses_a_directory_it_cannot_make_naming_it(ros, tmp_path):
    """output_dir below a file: a ConfigError naming the path, not a NotADirectoryError."""
    (tmp_path / 'a_file').write_text('')
    with pytest.raises(schema.ConfigError, match=r'cannot write the bag .*a_file/runs/bag: '
                                                 r'.*a_file/runs: Not a directory'):
        RecorderNode(context=ros.context, parameter_overrides=overrides(
            {'output_dir': str(tmp_path / 'a_file' / 'runs'), 'bag_name': 'bag'}))


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_recorder_stopped_by_a_signal_leaves_a_complete_bag(ros, tmp_path, sig):
    """SIGINT or SIGTERM mid-run: the bag is closed, readable, and holds every message received."""
    proc = recorder_process(ros, tmp_path, 'signalled')
    try:
        _, _, plant, states = start_loop(ros, 'pd', {'kind': 'step'}, listeners=3)
        ros.spin_until(lambda: plant.stepper.k >= 1000, timeout=240)
        proc.send_signal(sig)
        ros.spin_until(lambda: proc.poll() is not None, timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    log = proc.communicate()[0]
    assert proc.returncode == 0 and 'Traceback' not in log, log
    written = int(log.split(' with ')[-1].split()[0])
    messages = mcap_messages(tmp_path / 'signalled')
    assert len(messages) == written > 2000
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
              for _, t, _, m in messages if t == '/joint_states'][5:]
    # from the 6th state on: the plant starts once it counts the recorder as matched, and for
    # the first milliseconds the DDS match may still be completing (1 run in about 25 lost the
    # state at 1 ms); the signal at the end is what this test is about
    assert stamps == list(range(stamps[0], stamps[0] + 10**6 * len(stamps), 10**6))


def test_a_sigint_during_a_write_comes_after_it(tmp_path, monkeypatch):
    """
    Hold a Ctrl-C that arrives during a record's write until the write is done.

    With hold_sigint (the recorder's) it takes effect once the write is done, also with other
    threads running (DDS has many): a KeyboardInterrupt inside the MCAP writer can leave a
    chunk cut in half.
    """
    events = []
    write = Writer.write

    def interrupted_write(self, *args):
        os.kill(os.getpid(), signal.SIGINT)     # the signal lands in the middle of the write
        time.sleep(0.05)                        # long enough for Python to take it
        write(self, *args)
        events.append('written')
    monkeypatch.setattr(Writer, 'write', interrupted_write)
    other = threading.Thread(target=time.sleep, args=(2.0,), daemon=True)
    other.start()                               # a thread the kernel may deliver SIGINT to
    previous = signal.getsignal(signal.SIGINT)
    try:
        bag_writer.hold_sigint()
        writer = bag_writer.BagWriter(tmp_path / 'held')
        writer.add_topic('/x', 'std_msgs/msg/String')
        with pytest.raises(KeyboardInterrupt):
            writer.write('/x', 7, TYPESTORE.serialize_cdr(
                TYPESTORE.types['std_msgs/msg/String'](data='hi'), 'std_msgs/msg/String'))
            events.append('not interrupted')
        events.append('signal')
    finally:
        signal.signal(signal.SIGINT, previous)
    assert events == ['written', 'signal'] and writer.count == 1
    writer.close()
    with AnyReader([tmp_path / 'held']) as reader:
        assert [t for _, t, _ in reader.messages()] == [7]

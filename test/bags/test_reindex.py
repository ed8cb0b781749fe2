"""Bags their recorder did not close, made readable again (`reindex`, `analyze --reindex`)."""

import json
import shutil
import signal
import time

import numpy as np
import pytest
from mcap import records as mcap_records
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.highlevel import AnyReader

from arm_control.bags import bag_reader, bag_writer, reindex
from arm_control.cli import command_line
from arm_control.messages.typestore import TYPESTORE
from conftest import start_loop
from support import TYPES, mcap_messages, recorder_process


def whole_chunks(file):
    """
    Read the messages (channel id, log time, data) of each whole chunk of an MCAP file.

    Read with the mcap library: a cut chunk's data comes back short of its size (the recorder
    writes uncompressed chunks).
    """
    chunks = []
    with open(file, 'rb') as f:
        try:
            for record in StreamReader(f, emit_chunks=True).records:
                if isinstance(record, mcap_records.Chunk):
                    assert record.compression == ''
                    if len(record.data) < record.uncompressed_size:
                        break
                    chunks.append([(m.channel_id, m.log_time, m.data)
                                   for m in breakup_chunk(record)
                                   if isinstance(m, mcap_records.Message)])
        except Exception:       # the file ends inside a record
            pass
    return chunks


@pytest.mark.slow
@pytest.mark.events
def test_a_recorder_killed_by_sigkill_leaves_a_bag_reindex_recovers(ros, tmp_path, capsys):
    """
    Rebuild with `analyze --reindex` the metadata.yaml and MCAP footer a SIGKILL leaves out.

    As `ros2 bag reindex` does: every message of every whole chunk written before the kill is
    read back, in order; the bag then analyses, each state as the plant published it.
    """
    proc = recorder_process(ros, tmp_path, 'killed')
    try:
        _, _, plant, states = start_loop(ros, 'pd', {'kind': 'step'}, listeners=3)
        ros.spin_until(lambda: plant.stepper.k >= 4000, timeout=240)
        mcap = tmp_path / 'killed' / 'killed.mcap'     # the recorder may lag behind the loop
        end = time.monotonic() + 120
        while mcap.stat().st_size < 2.2 * 2**20 and time.monotonic() < end:
            time.sleep(0.05)
    finally:
        proc.kill()
        proc.communicate(timeout=30)
    path = tmp_path / 'killed'
    assert proc.returncode == -signal.SIGKILL and not (path / 'metadata.yaml').exists()
    code = command_line.main(['analyze', str(path)])
    assert code == 2 and '--reindex' in capsys.readouterr().err
    chunks = whole_chunks(path / 'killed.mcap')
    assert len(chunks) >= 2, len(chunks)        # about 1 MiB each

    assert command_line.main(['analyze', '--reindex', str(path), '--json']) == 0
    out, err = capsys.readouterr()
    written = [m for chunk in chunks for m in chunk]
    assert f'reindexed {path}: {len(written)} messages' in err
    with AnyReader([path]) as reader:
        assert {c.topic for c in reader.connections} == set(TYPES)
        read = sorted((t, bytes(raw)) for _, t, raw in reader.messages())
    assert read == sorted((t, bytes(data)) for _, t, data in written)
    messages = mcap_messages(path)
    assert len(messages) == len(written)                # the independent reader agrees

    def stamp(m):
        return m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
    published = {stamp(s): list(s.position) for s in states}
    recorded = {stamp(m): list(m.position) for _, t, _, m in messages if t == '/joint_states'}
    assert all(published[s] == q for s, q in recorded.items())
    assert np.isfinite(json.loads(out)['rms_error']).all()
    # a row for every state the bag has with its reference, but the last (no next state)
    referenced = set(recorded) & {stamp(m) for _, t, _, m in messages if t.endswith('reference')}
    assert len(bag_reader.read_run(path, 1.18).t) >= len(referenced) - 1 > 2000   # of 4000


def string_bag(path, n):
    """Write a closed bag of n std_msgs/String messages on /x, log times 0 .. n - 1."""
    writer = bag_writer.BagWriter(path)
    writer.add_topic('/x', 'std_msgs/msg/String')
    String = TYPESTORE.types['std_msgs/msg/String']
    for i in range(n):
        data = TYPESTORE.serialize_cdr(String(data=f'{i:0200d}'), 'std_msgs/msg/String')
        writer.write('/x', i, data)
    writer.close()
    return path / f'{path.name}.mcap'


def test_reindex_drops_a_half_written_chunk_and_leaves_closed_bags_alone(tmp_path, capsys):
    """
    Keep the two whole chunks of a file cut inside its third (what a kill mid-write leaves).

    A closed bag is not touched by --reindex; a bag without MCAP file is refused.
    """
    closed = string_bag(tmp_path / 'closed', 12000)          # about 2.6 MiB: 3 chunks
    cut = tmp_path / 'cut'
    cut.mkdir()
    data = closed.read_bytes()
    (cut / 'cut.mcap').write_bytes(data[:int(2.5 * 2**20)])
    chunks = whole_chunks(cut / 'cut.mcap')
    assert len(chunks) == 2
    count, dropped = reindex.reindex(cut)
    assert count == sum(map(len, chunks)) and 0 < dropped < 2**20
    with AnyReader([cut]) as reader:
        assert [t for _, t, _ in reader.messages()] == list(range(count))
    assert reindex.reindex(cut) == (count, 0) and not reindex.unfinished(cut)   # it has its footer

    # `ros2 bag reindex` writes metadata.yaml alone, and rosbags needs the footer too
    (tmp_path / 'ros2_reindexed').mkdir()
    (tmp_path / 'ros2_reindexed' / 'cut.mcap').write_bytes(data[:int(2.5 * 2**20)])
    shutil.copy(cut / 'metadata.yaml', tmp_path / 'ros2_reindexed')
    assert reindex.unfinished(tmp_path / 'ros2_reindexed')
    command_line.main(['analyze', '--reindex', str(tmp_path / 'ros2_reindexed')])
    assert f'reindexed {tmp_path / "ros2_reindexed"}: {count} messages' in (
        capsys.readouterr().err)

    before = (closed.read_bytes(), (closed.parent / 'metadata.yaml').read_text())
    assert command_line.main(['analyze', '--reindex', str(closed.parent)]) == 2     # no run in it
    assert 'reindexed' not in capsys.readouterr().err
    assert (closed.read_bytes(), (closed.parent / 'metadata.yaml').read_text()) == before

    (tmp_path / 'empty').mkdir()
    assert command_line.main(['analyze', '--reindex', str(tmp_path / 'empty')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'no MCAP file' in err

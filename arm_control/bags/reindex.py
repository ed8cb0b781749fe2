"""
Make a bag its recorder did not close (SIGKILL, power loss) readable again.

As `ros2 bag reindex` does: the MCAP files cut after their last whole record and ended,
metadata.yaml rebuilt from them.
"""

import collections
import struct
from pathlib import Path

import yaml
from mcap import records
from mcap.stream_reader import StreamReader
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos

from .bag_writer import BagError
from ..messages.typestore import TYPESTORE


MAGIC = b'\x89MCAP0\r\n'
DATA_END = struct.pack('<BQI', 0x0F, 4, 0)              # data section CRC 0: not computed
FOOTER = struct.pack('<BQQQI', 0x02, 20, 0, 0, 0)       # no summary section


def reindex(path):
    """
    Rebuild the metadata.yaml of an MCAP bag whose recorder did not close it.

    As `ros2 bag reindex` does after a SIGKILL or a power loss: topics, types, QoS, message
    counts and times, read from the MCAP files themselves. An MCAP file cut short also lacks its
    footer, which rosbags needs: it is cut after its last whole record (a chunk the kill left
    half written is dropped) and ended with a data end record and a footer without summary, as
    the MCAP format allows; readers then scan it. The whole chunks keep their bytes.

    Parameters
    ----------
    path : str or pathlib.Path
        The bag's directory; its metadata.yaml is written (over any there).

    Returns
    -------
    count : int
        The messages found in the bag.
    dropped : int
        The bytes cut from the ends of its MCAP files.

    Raises
    ------
    BagError
        No MCAP file in `path` (a sqlite3 bag keeps nothing before its transaction commits),
        or a file that is not MCAP.

    """
    path = Path(path)
    files = sorted(path.glob('*.mcap')) if path.is_dir() else []
    if not files:
        raise BagError(f'{path}: no MCAP file to reindex (a sqlite3 bag keeps nothing before its '
                       f'transaction commits)')
    dropped = sum(_end_mcap(f) for f in files)
    infos = [_scan_mcap(f) for f in files]
    topics, counts = {}, collections.Counter()
    for channels, file_counts, _ in infos:
        for cid, (topic, msgtype, encoding, qos) in channels.items():
            topics.setdefault(topic, (msgtype, encoding, qos))
            counts[topic] += file_counts[cid]
    times = [t for _, _, span in infos if span for t in span]
    start = min(times, default=0)
    duration = max(times, default=0) - start
    total = sum(counts.values())
    info = {
        'version': 9, 'storage_identifier': 'mcap',
        'relative_file_paths': [f.name for f in files],
        'duration': {'nanoseconds': duration}, 'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': total,
        'topics_with_message_count': [{'topic_metadata': {
            'name': topic, 'type': msgtype, 'serialization_format': encoding,
            'offered_qos_profiles': dump_qos_v9(parse_qos(qos)),
            'type_description_hash': (TYPESTORE.hash_rihs01(msgtype)
                                      if msgtype in TYPESTORE.types else '')},
            'message_count': counts[topic]} for topic, (msgtype, encoding, qos) in topics.items()],
        'compression_format': '', 'compression_mode': '',
        'files': [{'path': f.name,
                   'starting_time': {'nanoseconds_since_epoch': span[0] if span else 0},
                   'duration': {'nanoseconds': span[1] - span[0] if span else 0},
                   'message_count': sum(file_counts.values())}
                  for f, (_, file_counts, span) in zip(files, infos)],
        'custom_data': {}, 'ros_distro': 'jazzy',
    }
    (path / 'metadata.yaml').write_text(
        yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False))
    return total, dropped


def unfinished(path):
    """
    Tell whether a bag lacks its metadata.yaml or an MCAP file of it its footer (`reindex`).

    Parameters
    ----------
    path : str or pathlib.Path
        The bag.

    Returns
    -------
    bool
        True for a bag directory `reindex` would repair; False for a closed one or a path that
        is not a directory.

    Raises
    ------
    BagError
        A .mcap file that is not MCAP in a bag that has its metadata.yaml.

    """
    path = Path(path)
    return path.is_dir() and (not (path / 'metadata.yaml').exists() or not all(
        _closed(f) for f in path.glob('*.mcap')))


def _closed(file):
    """Tell whether an MCAP file ends with its footer; BagError if it is no MCAP file."""
    with open(file, 'rb') as f:
        size = f.seek(0, 2)
        f.seek(0)
        if f.read(len(MAGIC)) != MAGIC:
            raise BagError(f'{file} is not an MCAP file')
        tail = len(FOOTER) + len(MAGIC)
        f.seek(max(0, size - tail))
        return size >= len(MAGIC) + tail and f.read(9) == FOOTER[:9] and f.read()[-8:] == MAGIC


def _end_mcap(file):
    """End an MCAP file cut before its footer after its last whole record; give bytes dropped."""
    if _closed(file):
        return 0
    with open(file, 'r+b') as f:
        size = f.seek(0, 2)
        end = len(MAGIC)                # records from here: opcode (1 byte), length (8), content
        while end + 9 <= size:
            f.seek(end)
            opcode, length = struct.unpack('<BQ', f.read(9))
            if opcode == DATA_END[0] or end + 9 + length > size:
                break                   # the summary the kill interrupted, or a cut record
            end += 9 + length
        f.truncate(end)
        f.seek(end)
        f.write(DATA_END + FOOTER + MAGIC)
        return size - end


def _scan_mcap(file):
    """
    Read the channels of an MCAP file, its messages per channel and its span of log times.

    The channels as {id: (topic, type, encoding, QoS text)}, the span as (first, last) log time
    (ns), or None without messages.
    """
    schemas, channels, counts, span = {}, {}, collections.Counter(), None
    with open(file, 'rb') as f:
        for record in StreamReader(f).records:
            if isinstance(record, records.Schema):
                schemas[record.id] = record.name
            elif isinstance(record, records.Channel):
                channels[record.id] = (record.topic, schemas.get(record.schema_id, ''),
                                       record.message_encoding,
                                       record.metadata.get('offered_qos_profiles', ''))
            elif isinstance(record, records.Message):
                counts[record.channel_id] += 1
                t = record.log_time
                span = (min(span[0], t), max(span[1], t)) if span else (t, t)
    return channels, counts, span

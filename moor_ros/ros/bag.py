# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""rosbag2 bag directories (``metadata.yaml`` + MCAP), written and read without rosbag2.

A bag is what ``ros2 bag record -s mcap`` (Jazzy) leaves behind::

    DIR/metadata.yaml       rosbag2_bagfile_information, version 8
    DIR/<DIRNAME>_0.mcap    profile ros2, cdr messages, ros2msg schemas

:class:`BagWriter` writes one. It is built for a recorder that may be killed: messages go into
small chunks that are flushed to the file at least every ``flush_period`` seconds (and whenever
a chunk grows past ``chunk_size``), and ``metadata.yaml`` is written at open and rewritten
(atomically) as chunks land, so a SIGKILLed recorder leaves a directory whose complete chunks a
streaming MCAP reader recovers. :meth:`BagWriter.finish` writes the summary (statistics, chunk
and message indexes), the ``rosbag2`` metadata record and the final ``metadata.yaml``.

:class:`BagReader` reads a bag back (message bytes, types, recorded QoS), including a bag whose
MCAP file was cut short: it then plays what is readable and says where it stopped.

This module imports neither rclpy nor any message package; QoS profiles are duck-typed.
"""

from dataclasses import dataclass, field
import functools
import io
import json
import os
from pathlib import Path
import re
import struct
import sys
import threading
import time
from typing import Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

from mcap._chunk_builder import ChunkBuilder
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import Channel, Message, MessageIndex, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, IndexType, LIBRARY_IDENTIFIER, Writer
import yaml

from moor_ros.model.errors import BagError  # noqa: F401 - raised here, imported from here

ROS_DISTRO = 'jazzy'
METADATA_VERSION = 8
STORAGE_IDENTIFIER = 'mcap'
METADATA_FILE = 'metadata.yaml'
PROFILE = 'ros2'
MESSAGE_ENCODING = 'cdr'
SEPARATOR = '=' * 80

DEFAULT_CHUNK_SIZE = 256 * 1024
DEFAULT_FLUSH_PERIOD = 0.5
DEFAULT_METADATA_PERIOD = 1.0

# rmw_time_t of RMW_DURATION_INFINITE, as rosbag2 writes it.
_NS_PER_S = 1_000_000_000
_INFINITE_NS = 9223372036854775807

_PRIMITIVE_TYPES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string'))
# Same expressions as rosbag2_storage_mcap's message_definition_cache.
_MSG_FIELD_TYPE_RE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_IDL_INCLUDE_RE = re.compile(r'(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)')
_TYPE_NAME_RE = re.compile(
    r'^([a-zA-Z][a-zA-Z0-9_]*)/(?:(msg|srv|action)/)?([a-zA-Z][a-zA-Z0-9_]*)$')

_MAGIC = b'\x89MCAP0\r\n'

_COMPRESSION = {
    '': CompressionType.NONE,
    'none': CompressionType.NONE,
    'zstd': CompressionType.ZSTD,
    'lz4': CompressionType.LZ4,
}


# --------------------------------------------------------------------------------------------
# Message definitions (MCAP schemas) and type hashes
# --------------------------------------------------------------------------------------------

def split_type_name(msg_type: str) -> Tuple[str, str, str]:
    """Split ``pkg/msg/Type`` (or ``pkg/Type``) into package, namespace and type name.

    Args:
        msg_type: The type name.

    Returns:
        ``(package, namespace, name)``; the namespace defaults to ``msg``.

    Raises:
        BagError: The name is not a ROS interface type name.
    """
    match = _TYPE_NAME_RE.match(msg_type)
    if not match:
        raise BagError(f'not a ROS message type name: {msg_type!r}')
    return match.group(1), match.group(2) or 'msg', match.group(3)


def _share_directories(package: str) -> List[Path]:
    """Candidate ``share/<package>`` directories: the ament index first, then sys.prefix."""
    candidates = []
    if os.environ.get('AMENT_PREFIX_PATH'):
        try:
            from ament_index_python.packages import get_package_share_directory
            candidates.append(Path(get_package_share_directory(package)))
        except Exception:  # noqa: B902 - not indexed there: fall back below
            pass
    for prefix in (sys.prefix, sys.base_prefix):
        candidates.append(Path(prefix) / 'share' / package)
    unique = []
    for candidate in candidates:
        if candidate not in unique:
            unique.append(candidate)
    return unique


def find_interface_file(msg_type: str, extension: str) -> Optional[Path]:
    """Find the installed interface file of a type.

    Args:
        msg_type: ``pkg/msg/Type`` or ``pkg/Type``.
        extension: ``'.msg'``, ``'.idl'`` or ``'.json'``.

    Returns:
        The path, or None when the file is not installed.
    """
    package, namespace, name = split_type_name(msg_type)
    for share in _share_directories(package):
        path = share / namespace / (name + extension)
        if path.is_file():
            return path
    return None


def _msg_dependencies(text: str, package: str) -> List[str]:
    deps = set()
    for match in _MSG_FIELD_TYPE_RE.finditer(text):
        name = match.group(1)
        if name in _PRIMITIVE_TYPES:
            continue
        deps.add(name if '/' in name else package + '/' + name)
    return sorted(deps)


def _idl_dependencies(text: str) -> List[str]:
    return sorted({match.group(1) for match in _IDL_INCLUDE_RE.finditer(text)})


def _full_text(root: str, extension: str) -> str:
    """Concatenate a definition and, depth first, its dependencies, as rosbag2 does."""
    seen = set()

    def append(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise BagError(f'message definition of {root} nests too deeply')
        path = find_interface_file(type_name, extension)
        if path is None:
            raise FileNotFoundError(type_name)
        text = path.read_text(encoding='utf-8')
        package = split_type_name(type_name)[0]
        deps = _msg_dependencies(text, package) if extension == '.msg' else \
            _idl_dependencies(text)
        result = text
        for dep in deps:
            if dep in seen:
                continue
            seen.add(dep)
            kind = 'MSG' if extension == '.msg' else 'IDL'
            result += '\n' + SEPARATOR + '\n' + f'{kind}: {dep}\n' + append(dep, depth - 1)
        return result

    return append(root, 50)


@functools.lru_cache(maxsize=None)
def message_definition(msg_type: str) -> Tuple[str, str]:
    """Return the MCAP schema of a type: its encoding and its full definition text.

    The text is the type's ``.msg`` file followed, for each dependency (depth first, each
    once), by a line of 80 ``=``, a line ``MSG: pkg/Type`` and that type's ``.msg`` text --
    the layout rosbag2_storage_mcap writes and mcap-ros2-support, rosbags and Foxglove parse.
    When no ``.msg`` is installed the ``.idl`` files are used (encoding ``ros2idl``).

    Args:
        msg_type: ``pkg/msg/Type``.

    Returns:
        ``(encoding, text)``; ``('', '')`` when no definition is installed.
    """
    try:
        return 'ros2msg', _full_text(msg_type, '.msg')
    except FileNotFoundError:
        pass
    try:
        body = _full_text(msg_type, '.idl')
        return 'ros2idl', SEPARATOR + '\n' + f'IDL: {msg_type}\n' + body
    except FileNotFoundError:
        return '', ''


@functools.lru_cache(maxsize=None)
def type_description_hash(msg_type: str) -> str:
    """Return the type's RIHS01 hash from its installed ``.json`` type description.

    Args:
        msg_type: ``pkg/msg/Type``.

    Returns:
        ``RIHS01_<hex>``, or ``''`` when unknown.
    """
    try:
        path = find_interface_file(msg_type, '.json')
    except BagError:
        return ''
    if path is None:
        return ''
    try:
        hashes = json.loads(path.read_text(encoding='utf-8')).get('type_hashes', [])
    except (OSError, ValueError):
        return ''
    package, namespace, name = split_type_name(msg_type)
    full = f'{package}/{namespace}/{name}'
    for entry in hashes:
        if entry.get('type_name') == full:
            return str(entry.get('hash_string', ''))
    return ''


# --------------------------------------------------------------------------------------------
# QoS profiles (offered_qos_profiles, metadata version 8: enums as integers)
# --------------------------------------------------------------------------------------------

def _duration_ns(value) -> int:
    if value is None:
        return 0
    if isinstance(value, Mapping):
        return int(value.get('sec', 0)) * _NS_PER_S + int(value.get('nsec', 0))
    if hasattr(value, 'nanoseconds'):
        return int(value.nanoseconds)
    return int(value)


def _rmw_time(ns: int) -> Dict[str, int]:
    ns = max(0, min(int(ns), _INFINITE_NS))
    sec, nsec = divmod(ns, _NS_PER_S)
    return {'sec': sec, 'nsec': nsec}


def qos_profile_to_dict(profile) -> Dict:
    """Convert a QoS profile to rosbag2's version-8 dictionary.

    Args:
        profile: An ``rclpy.qos.QoSProfile`` (or anything with its attributes), or a dict
            already in rosbag2's layout.

    Returns:
        ``{history, depth, reliability, durability, deadline, lifespan, liveliness,
        liveliness_lease_duration, avoid_ros_namespace_conventions}`` with integer policies and
        ``{sec, nsec}`` durations.
    """
    def get(name, default=0):
        if isinstance(profile, Mapping):
            return profile.get(name, default)
        return getattr(profile, name, default)

    return {
        'history': int(get('history', 3)),
        'depth': int(get('depth', 0)),
        'reliability': int(get('reliability', 0)),
        'durability': int(get('durability', 0)),
        'deadline': _rmw_time(_duration_ns(get('deadline', None))),
        'lifespan': _rmw_time(_duration_ns(get('lifespan', None))),
        'liveliness': int(get('liveliness', 0)),
        'liveliness_lease_duration': _rmw_time(
            _duration_ns(get('liveliness_lease_duration', None))),
        'avoid_ros_namespace_conventions': bool(get('avoid_ros_namespace_conventions', False)),
    }


def qos_profiles_to_yaml(profiles: Union[str, Iterable, None]) -> str:
    """Serialise offered QoS profiles as rosbag2 Jazzy does (block YAML, no final newline).

    Args:
        profiles: QoS profiles (see :func:`qos_profile_to_dict`), or an already serialised
            string (returned unchanged), or None.

    Returns:
        The YAML text; ``''`` for no profiles.
    """
    if profiles is None:
        return ''
    if isinstance(profiles, str):
        return profiles
    blocks = []
    for profile in profiles:
        qos = qos_profile_to_dict(profile)
        lines = [f'- history: {qos["history"]}', f'  depth: {qos["depth"]}',
                 f'  reliability: {qos["reliability"]}', f'  durability: {qos["durability"]}']
        for key in ('deadline', 'lifespan'):
            lines += [f'  {key}:', f'    sec: {qos[key]["sec"]}',
                      f'    nsec: {qos[key]["nsec"]}']
        lease = qos['liveliness_lease_duration']
        lines += [f'  liveliness: {qos["liveliness"]}', '  liveliness_lease_duration:',
                  f'    sec: {lease["sec"]}', f'    nsec: {lease["nsec"]}',
                  '  avoid_ros_namespace_conventions: '
                  + ('true' if qos['avoid_ros_namespace_conventions'] else 'false')]
        blocks.append('\n'.join(lines))
    return '\n'.join(blocks)


def qos_profiles_from_yaml(text: Optional[str]) -> List[Dict]:
    """Parse ``offered_qos_profiles`` text (version 8 integers or version 9 names).

    Args:
        text: The YAML text; empty or None gives no profiles.

    Returns:
        A list of dicts in the layout of :func:`qos_profile_to_dict` (integer policies).
    """
    if not text:
        return []
    try:
        items = yaml.safe_load(text)
    except yaml.YAMLError:
        return []
    if not isinstance(items, list):
        return []
    names = {
        'history': {'system_default': 0, 'keep_last': 1, 'keep_all': 2, 'unknown': 3},
        'reliability': {'system_default': 0, 'reliable': 1, 'best_effort': 2, 'unknown': 3,
                        'best_available': 4},
        'durability': {'system_default': 0, 'transient_local': 1, 'volatile': 2, 'unknown': 3,
                       'best_available': 4},
        'liveliness': {'system_default': 0, 'automatic': 1, 'manual_by_node': 2,
                       'manual_by_topic': 3, 'unknown': 4, 'best_available': 5},
    }
    result = []
    for item in items:
        if not isinstance(item, Mapping):
            continue
        entry = dict(item)
        for key, table in names.items():
            value = entry.get(key, 0)
            if isinstance(value, str):
                entry[key] = table.get(value.lower(), 0)
        result.append(qos_profile_to_dict(entry))
    return result


# --------------------------------------------------------------------------------------------
# Topic patterns
# --------------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=256)
def _pattern_regex(pattern: str) -> 're.Pattern':
    out = []
    i = 0
    while i < len(pattern):
        if pattern.startswith('**', i):
            out.append('.*')
            i += 2
        elif pattern[i] == '*':
            out.append('[^/]*')
            i += 1
        elif pattern[i] == '?':
            out.append('[^/]')
            i += 1
        else:
            out.append(re.escape(pattern[i]))
            i += 1
    return re.compile(''.join(out) + r'\Z')


def topic_matches(pattern: str, topic: str) -> bool:
    """Match a topic name against a glob pattern.

    ``**`` matches any run of characters (across ``/``), ``*`` any run within one name
    segment, ``?`` one character; anything else is literal.

    Args:
        pattern: The pattern, e.g. ``/moor/**``.
        topic: A fully qualified topic name.

    Returns:
        True when the whole name matches.
    """
    return _pattern_regex(pattern).match(topic) is not None


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------

class _UnbufferedFile:
    """A write-through file for mcap's Writer: every write reaches the OS at once."""

    def __init__(self, path: Path):
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._offset = 0

    def write(self, data) -> int:
        view = memoryview(data).cast('B')
        total = len(view)
        while view:
            written = os.write(self._fd, view)
            view = view[written:]
        self._offset += total
        return total

    def tell(self) -> int:
        return self._offset

    def flush(self) -> None:
        """Nothing is buffered here."""

    def fsync(self) -> None:
        os.fsync(self._fd)

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1


class _FastMessageIndex(MessageIndex):
    """A MessageIndex record whose entries are written with one ``struct.pack`` call."""

    def write(self, stream: RecordBuilder):
        records = self.records
        stream.start_record(Opcode.MESSAGE_INDEX)
        stream.write2(self.channel_id)
        stream.write4(len(records) * 16)
        flat = [value for entry in records for value in entry]
        stream.write(struct.pack(f'<{len(flat)}Q', *flat))
        stream.finish_record()


_MESSAGE_HEADER = struct.Struct('<BQHIQQ')  # opcode, record length, channel, sequence, times
_MESSAGE_FIXED = 2 + 4 + 8 + 8  # record length without the data
_MESSAGE_OVERHEAD = _MESSAGE_HEADER.size  # bytes of a message record besides its data
_OP_MESSAGE = int(Opcode.MESSAGE)


class _ChunkAppender:
    """Appends many messages straight into the current chunk of an ``mcap.writer.Writer``.

    ``Writer.add_message`` costs about ten microseconds of Python per message (a dataclass, a
    dozen small writes, statistics); a recorder at tens of thousands of messages per second
    spends most of its time there. This appends the same Message records (one ``struct.pack``
    and one write per message), the same chunk message index entries and the same statistics
    into the writer's own chunk builder, so everything else -- chunk, index and summary
    writing -- stays the mcap library's, and the file is byte for byte what ``add_message``
    would have written (a test checks that). It relies on the writer's private attributes
    (mcap 1.x); :meth:`attach` returns None when they are not as expected, and the caller then
    uses ``add_message``.
    """

    def __init__(self, builder: ChunkBuilder, statistics):
        self._builder = builder
        self._statistics = statistics

    @classmethod
    def attach(cls, writer: Writer) -> Optional['_ChunkAppender']:
        """Return an appender for ``writer``, or None when its internals are not as expected."""
        builder = getattr(writer, '_Writer__chunk_builder', None)
        statistics = getattr(writer, '_Writer__statistics', None)
        if not isinstance(builder, ChunkBuilder) or statistics is None:
            return None
        record_writer = getattr(builder, 'record_writer', None)
        if not (isinstance(record_writer, RecordBuilder)
                and isinstance(getattr(record_writer, '_buffer', None), io.BytesIO)
                and isinstance(getattr(builder, 'message_indices', None), dict)
                and isinstance(getattr(builder, 'num_messages', None), int)
                and isinstance(getattr(statistics, 'message_count', None), int)
                and hasattr(statistics, 'channel_message_counts')):
            return None
        return cls(builder, statistics)

    def append(self, channel_id: int, sequence: int, items) -> int:
        """Append ``items`` (``(data, log_time, publish_time)`` tuples, at least one).

        Returns:
            The sequence number of the last message (each message gets the next one, mod 2^32).
        """
        builder = self._builder
        buffer = builder.record_writer._buffer  # replaced whenever a chunk is finished
        indices = builder.message_indices
        index = indices.get(channel_id)
        if index is None:
            index = indices[channel_id] = _FastMessageIndex(channel_id=channel_id, records=[])
        add_entry = index.records.append
        write = buffer.write
        pack = _MESSAGE_HEADER.pack
        opcode = _OP_MESSAGE
        offset = buffer.tell()
        first = items[0][1]
        low = high = first
        for data, log_time, publish_time in items:
            sequence = (sequence + 1) & 0xFFFFFFFF
            add_entry((log_time, offset))
            size = len(data)
            write(pack(opcode, _MESSAGE_FIXED + size, channel_id, sequence, log_time,
                       publish_time))
            write(data)
            offset += _MESSAGE_OVERHEAD + size
            if log_time < low:
                low = log_time
            elif log_time > high:
                high = log_time
        count = len(items)
        if builder.num_messages == 0:
            builder.message_start_time = low
            builder.message_end_time = high
        else:
            builder.message_start_time = min(builder.message_start_time, low)
            builder.message_end_time = max(builder.message_end_time, high)
        builder.num_messages += count
        statistics = self._statistics
        if statistics.message_count == 0:
            statistics.message_start_time = low
            statistics.message_end_time = high
        else:
            statistics.message_start_time = min(statistics.message_start_time, low)
            statistics.message_end_time = max(statistics.message_end_time, high)
        statistics.channel_message_counts[channel_id] += count
        statistics.message_count += count
        return sequence


@dataclass
class TopicInfo:
    """One topic of a bag, as listed in ``metadata.yaml``."""

    name: str
    type: str  # noqa: A003 - the field of metadata.yaml
    serialization_format: str = MESSAGE_ENCODING
    offered_qos_profiles: str = ''
    type_description_hash: str = ''
    message_count: int = 0

    def qos_profiles(self) -> List[Dict]:
        """Return the offered QoS profiles parsed (see :func:`qos_profiles_from_yaml`)."""
        return qos_profiles_from_yaml(self.offered_qos_profiles)


class _QuotedStr(str):
    """A string dumped double-quoted (offered_qos_profiles, as yaml-cpp does)."""


class _MetadataDumper(yaml.SafeDumper):
    """Block YAML with indented sequences, close to what yaml-cpp writes."""

    def increase_indent(self, flow=False, indentless=False):
        return super().increase_indent(flow, False)


_MetadataDumper.add_representer(
    _QuotedStr, lambda dumper, data: dumper.represent_scalar('tag:yaml.org,2002:str', str(data),
                                                             style='"'))
_MetadataDumper.add_representer(
    type(None), lambda dumper, data: dumper.represent_scalar('tag:yaml.org,2002:null', '~'))


def _dump_yaml(data) -> str:
    return yaml.dump(data, Dumper=_MetadataDumper, sort_keys=False, default_flow_style=False,
                     allow_unicode=True, width=1 << 30)


def _atomic_write_text(path: Path, text: str, fsync: bool = False) -> None:
    tmp = path.with_name('.' + path.name + '.tmp')
    with open(tmp, 'w', encoding='utf-8') as stream:
        stream.write(text)
        if fsync:
            stream.flush()
            os.fsync(stream.fileno())
    os.replace(tmp, path)


class BagWriter:
    """Write a rosbag2 bag directory (``metadata.yaml`` + one MCAP file).

    Thread-safe. Typical use::

        with BagWriter('out_bag') as bag:
            bag.add_topic('/moor/state', 'std_msgs/msg/Float64MultiArray', qos_profiles)
            bag.write('/moor/state', cdr_bytes, log_time=time.time_ns())

    Args:
        path: The bag directory to create; it must not exist or be empty.
        chunk_size: A chunk is flushed once its messages exceed this many bytes.
        flush_period: A chunk holding messages is flushed after at most this many seconds
            (wall time), on the next :meth:`write` or :meth:`poll`.
        metadata_period: The partial ``metadata.yaml`` is rewritten at most this often [s].
        compression: Chunk compression, ``''`` (none, the rosbag2 default), ``'zstd'`` or
            ``'lz4'``.
        custom_data: ``custom_data`` of ``metadata.yaml`` (string to string).
        ros_distro: Written as ``ros_distro`` and as the MCAP ``ROS_DISTRO`` metadata.
        library: The MCAP header's library string.

    Raises:
        BagError: The directory exists and is not empty, or cannot be created.
    """

    def __init__(self, path: Union[str, os.PathLike], *, chunk_size: int = DEFAULT_CHUNK_SIZE,
                 flush_period: float = DEFAULT_FLUSH_PERIOD,
                 metadata_period: float = DEFAULT_METADATA_PERIOD, compression: str = '',
                 custom_data: Optional[Mapping[str, str]] = None,
                 ros_distro: str = ROS_DISTRO, library: Optional[str] = None):
        self._path = Path(path).absolute()
        if compression not in _COMPRESSION:
            raise BagError(f'unknown compression {compression!r} (none, zstd or lz4)')
        if chunk_size <= 0 or flush_period <= 0 or metadata_period <= 0:
            raise BagError('chunk_size, flush_period and metadata_period must be positive')
        if self._path.exists() and (not self._path.is_dir() or any(self._path.iterdir())):
            raise BagError(f'{self._path} exists and is not an empty directory')
        try:
            self._path.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise BagError(f'cannot create bag directory {self._path}: {err.strerror}') from None
        self._file_name = f'{self._path.name}_0.mcap'
        self._mcap_path = self._path / self._file_name
        self._metadata_path = self._path / METADATA_FILE
        self._chunk_size = int(chunk_size)
        self._flush_period = float(flush_period)
        self._metadata_period = float(metadata_period)
        self._compression = 'zstd' if compression == 'zstd' else \
            ('lz4' if compression == 'lz4' else '')
        self._custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._ros_distro = ros_distro
        self._lock = threading.RLock()
        self._topics: Dict[str, TopicInfo] = {}
        self._channels: Dict[str, int] = {}
        self._schemas: Dict[str, int] = {}
        self._sequence: Dict[str, int] = {}
        self._counts: Dict[str, int] = {}
        self._start = None
        self._end = None
        self._durable = ({}, None, None)  # counts, start, end as of the last flushed chunk
        self._pending_bytes = 0
        self._pending_messages = 0
        self._last_flush = time.monotonic()
        self._last_metadata = 0.0
        self._metadata_dirty = False
        self._finished = False
        self._file = _UnbufferedFile(self._mcap_path)
        # mcap's own size trigger is set well above ours so that every chunk boundary is ours
        # and we always know which messages are on disk.
        self._writer = Writer(self._file, chunk_size=4 * self._chunk_size + (1 << 20),
                              compression=_COMPRESSION[self._compression],
                              index_types=IndexType.ALL, repeat_channels=True,
                              repeat_schemas=True, use_chunking=True, use_statistics=True,
                              use_summary_offsets=True, enable_crcs=True)
        self._writer.start(profile=PROFILE,
                           library=library or f'moor_ros bag.py ({LIBRARY_IDENTIFIER})')
        self._appender = _ChunkAppender.attach(self._writer)
        self._writer.add_metadata('rosbag2', self._mcap_metadata_record(final=False))
        self._write_metadata_file(final=False)

    # -- properties ---------------------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The bag directory."""
        return self._path

    @property
    def mcap_path(self) -> Path:
        """The MCAP file inside the bag directory."""
        return self._mcap_path

    @property
    def finished(self) -> bool:
        """True once :meth:`finish` has run."""
        return self._finished

    @property
    def message_count(self) -> int:
        """Number of messages written so far."""
        with self._lock:
            return sum(self._counts.values())

    def message_counts(self) -> Dict[str, int]:
        """Return the number of messages written per topic (topics without any included).

        Returns:
            Topic name to count.
        """
        with self._lock:
            return dict(self._counts)

    def topics(self) -> List[TopicInfo]:
        """Return the registered topics with their current message counts.

        Returns:
            One :class:`TopicInfo` per topic, in registration order.
        """
        with self._lock:
            return [TopicInfo(t.name, t.type, t.serialization_format, t.offered_qos_profiles,
                              t.type_description_hash, self._counts[t.name])
                    for t in self._topics.values()]

    # -- writing ------------------------------------------------------------------------------

    def add_topic(self, name: str, msg_type: str, offered_qos_profiles=None, *,
                  type_description_hash: Optional[str] = None,
                  serialization_format: str = MESSAGE_ENCODING) -> None:
        """Register a topic (an MCAP channel, and its type's schema on first use).

        Registering a topic again with the same type does nothing.

        Args:
            name: Fully qualified topic name.
            msg_type: ``pkg/msg/Type``.
            offered_qos_profiles: The publishers' QoS profiles (rclpy ``QoSProfile`` objects,
                rosbag2 dicts, or a serialised string), recorded for replay.
            type_description_hash: ``RIHS01_...``; looked up from the installed type
                description when None.
            serialization_format: Message encoding, ``cdr``.

        Raises:
            BagError: The bag is finished, or the topic exists with another type.
        """
        split_type_name(msg_type)
        with self._lock:
            self._check_open()
            existing = self._topics.get(name)
            if existing is not None:
                if existing.type != msg_type:
                    raise BagError(f'topic {name} is already recorded as {existing.type}, '
                                   f'not {msg_type}')
                return
            type_description_hash = type_description_hash_or_lookup(type_description_hash,
                                                                    msg_type)
            qos_text = qos_profiles_to_yaml(offered_qos_profiles)
            schema_id = self._schemas.get(msg_type)
            if schema_id is None:
                encoding, text = message_definition(msg_type)
                schema_id = self._writer.register_schema(msg_type, encoding,
                                                         text.encode('utf-8'))
                self._schemas[msg_type] = schema_id
            channel_id = self._writer.register_channel(
                name, serialization_format, schema_id,
                {'offered_qos_profiles': qos_text, 'topic_type_hash': type_description_hash})
            self._channels[name] = channel_id
            self._topics[name] = TopicInfo(name, msg_type, serialization_format, qos_text,
                                           type_description_hash)
            self._counts[name] = 0
            self._sequence[name] = 0
            self._metadata_dirty = True

    def has_topic(self, name: str) -> bool:
        """Return True when the topic is registered."""
        with self._lock:
            return name in self._topics

    def write(self, topic: str, data: bytes, log_time: int,
              publish_time: Optional[int] = None) -> None:
        """Append one serialised message.

        Args:
            topic: A registered topic.
            data: The CDR-serialised message.
            log_time: Receive time [ns].
            publish_time: Publish time [ns]; the receive time when None.

        Raises:
            BagError: The bag is finished or the topic is not registered.
        """
        log_time = int(log_time)
        publish_time = log_time if publish_time is None else int(publish_time)
        self.write_batch(topic, [(bytes(data), log_time, publish_time)])

    def write_batch(self, topic: str, items: Sequence[Tuple[bytes, int, int]]) -> None:
        """Append several serialised messages of one topic, in order.

        The same as calling :meth:`write` for each, at a fraction of the cost per message.

        Args:
            topic: A registered topic.
            items: ``(data, log_time, publish_time)`` tuples: CDR bytes (``bytes``), receive
                and publish times [ns] (``int``).

        Raises:
            BagError: The bag is finished or the topic is not registered.
        """
        if not items:
            return
        with self._lock:
            self._check_open()
            channel_id = self._channels.get(topic)
            if channel_id is None:
                raise BagError(f'topic {topic} is not registered (call add_topic first)')
            start = 0
            while start < len(items):
                # cut the batch where the chunk in progress reaches chunk_size
                room = self._chunk_size - self._pending_bytes
                stop = start
                size = 0
                while stop < len(items) and (size < room or stop == start):
                    size += len(items[stop][0]) + _MESSAGE_OVERHEAD
                    stop += 1
                self._append_locked(topic, channel_id, items[start:stop] if start or
                                    stop < len(items) else items)
                self._pending_bytes += size
                self._pending_messages += stop - start
                start = stop
                if self._pending_bytes >= self._chunk_size:
                    self._flush_locked()
            self._poll_locked()

    def _append_locked(self, topic: str, channel_id: int, items) -> None:
        sequence = self._sequence[topic]
        if self._appender is not None:
            sequence = self._appender.append(channel_id, sequence, items)
        else:
            add = self._writer.add_message
            for data, log_time, publish_time in items:
                sequence = (sequence + 1) & 0xFFFFFFFF
                add(channel_id, log_time, data, publish_time, sequence=sequence)
        self._sequence[topic] = sequence
        self._counts[topic] += len(items)
        low = min(item[1] for item in items)
        high = max(item[1] for item in items)
        self._start = low if self._start is None else min(self._start, low)
        self._end = high if self._end is None else max(self._end, high)

    def poll(self) -> None:
        """Flush the chunk in progress and rewrite ``metadata.yaml`` when they are due.

        Call this now and then (e.g. from a timer) so that data reaches the disk even when no
        message arrives.
        """
        with self._lock:
            if not self._finished:
                self._poll_locked()

    def flush(self) -> None:
        """Flush the chunk in progress to the file now."""
        with self._lock:
            if not self._finished:
                self._flush_locked()

    def finish(self) -> None:
        """Write the summary, the ``rosbag2`` metadata record and the final ``metadata.yaml``.

        Safe to call more than once; later calls do nothing.
        """
        with self._lock:
            if self._finished:
                return
            self._finished = True
            try:
                self._writer.flush()
                self._writer.add_metadata('rosbag2', self._mcap_metadata_record(final=True))
                self._writer.finish()
                self._file.fsync()
            finally:
                self._file.close()
            self._write_metadata_file(final=True)

    close = finish

    def __enter__(self) -> 'BagWriter':
        """Return the writer (already open)."""
        return self

    def __exit__(self, exc_type, exc, traceback) -> bool:
        """Finish the bag, also when the block raised."""
        self.finish()
        return False

    # -- internals ----------------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._finished:
            raise BagError(f'bag {self._path} is already finished')

    def _poll_locked(self) -> None:
        now = time.monotonic()
        if self._pending_messages and now - self._last_flush >= self._flush_period:
            self._flush_locked()
        elif self._metadata_dirty and now - self._last_metadata >= self._metadata_period:
            self._write_metadata_file(final=False)

    def _flush_locked(self) -> None:
        self._writer.flush()
        self._pending_bytes = 0
        self._pending_messages = 0
        self._last_flush = time.monotonic()
        self._durable = (dict(self._counts), self._start, self._end)
        self._metadata_dirty = True
        if self._last_flush - self._last_metadata >= self._metadata_period:
            self._write_metadata_file(final=False)

    def _metadata(self, final: bool) -> Dict:
        if final:
            counts, start, end = dict(self._counts), self._start, self._end
        else:
            counts, start, end = self._durable
        total = sum(counts.get(name, 0) for name in self._topics)
        start_ns = int(start) if start is not None else 0
        duration_ns = int(end - start) if start is not None and end is not None else 0
        topics = [{
            'topic_metadata': {
                'name': info.name,
                'type': info.type,
                'serialization_format': info.serialization_format,
                'offered_qos_profiles': _QuotedStr(info.offered_qos_profiles),
                'type_description_hash': info.type_description_hash,
            },
            'message_count': counts.get(info.name, 0),
        } for info in self._topics.values()]
        return {
            'version': METADATA_VERSION,
            'storage_identifier': STORAGE_IDENTIFIER,
            'duration': {'nanoseconds': duration_ns},
            'starting_time': {'nanoseconds_since_epoch': start_ns},
            'message_count': total,
            'topics_with_message_count': topics,
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self._file_name],
            'files': [{
                'path': self._file_name,
                'starting_time': {'nanoseconds_since_epoch': start_ns},
                'duration': {'nanoseconds': duration_ns},
                'message_count': total,
            }],
            'custom_data': dict(self._custom_data) if self._custom_data else None,
            'ros_distro': self._ros_distro,
        }

    def _mcap_metadata_record(self, final: bool) -> Dict[str, str]:
        return {'serialized_metadata': _dump_yaml(self._metadata(final)),
                'ROS_DISTRO': self._ros_distro}

    def _write_metadata_file(self, final: bool) -> None:
        text = _dump_yaml({'rosbag2_bagfile_information': self._metadata(final)})
        _atomic_write_text(self._metadata_path, text, fsync=final)
        self._last_metadata = time.monotonic()
        self._metadata_dirty = False


def type_description_hash_or_lookup(given: Optional[str], msg_type: str) -> str:
    """Return ``given`` when it is a RIHS hash, else the installed type's hash (or ``''``).

    Args:
        given: A hash from the graph (may be None or empty).
        msg_type: ``pkg/msg/Type``.

    Returns:
        The hash string.
    """
    if given and given.startswith('RIHS'):
        return given
    return type_description_hash(msg_type)


# --------------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------------

@dataclass
class BagMessage:
    """One message read from a bag."""

    topic: str
    msg_type: str
    data: bytes
    log_time: int
    publish_time: int


@dataclass
class ReadStatus:
    """How far reading a bag got."""

    complete: bool = True
    messages: int = 0
    file: Optional[str] = None
    offset: Optional[int] = None
    size: Optional[int] = None
    reason: str = ''
    first_log_time: Optional[int] = None
    last_log_time: Optional[int] = None

    def describe(self) -> str:
        """Return a one-line description of where reading stopped (empty when complete)."""
        if self.complete:
            return ''
        where = ''
        if self.offset is not None:
            where = f' at byte {self.offset} of {self.size} (end of the last complete record)'
        last = ''
        if self.last_log_time is not None and self.first_log_time is not None:
            last = f', the last {(self.last_log_time - self.first_log_time) / 1e9:.3f} s ' \
                'after the first'
        return (f'bag truncated or corrupt: stopped reading {self.file}{where} after '
                f'{self.messages} messages{last} ({self.reason})')


@dataclass
class _FileIndex:
    path: Path
    indexed: bool
    schemas: Dict[int, Schema] = field(default_factory=dict)
    channels: Dict[int, Channel] = field(default_factory=dict)
    counts: Optional[Dict[int, int]] = None


def _one_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f'{type(err).__name__}: {text[0]}' if text else type(err).__name__


class BagReader:
    """Read a rosbag2 bag directory (or a single ``.mcap`` file) recorded with MCAP storage.

    Opening checks the directory, ``metadata.yaml`` and each MCAP file's header; it reads the
    summary where there is one, and otherwise (a recorder was killed, the file was cut) scans
    the file for the schemas and channels it holds.

    Args:
        path: The bag directory or an ``.mcap`` file.

    Raises:
        BagError: The bag is missing or unreadable (one-line reason).
    """

    def __init__(self, path: Union[str, os.PathLike]):
        self._path = Path(path)
        self.metadata: Optional[Dict] = None
        self.status = ReadStatus()
        if not self._path.exists():
            raise BagError(f'bag {self._path} does not exist')
        if self._path.is_file():
            files = [self._path]
        else:
            files = self._files_from_directory()
        self._files = [self._open_file(path) for path in files]
        self._topics = self._collect_topics()

    @property
    def path(self) -> Path:
        """The bag directory or file."""
        return self._path

    @property
    def files(self) -> List[Path]:
        """The MCAP files, in order."""
        return [entry.path for entry in self._files]

    @property
    def indexed(self) -> bool:
        """True when every file has a summary (a finished recording)."""
        return all(entry.indexed for entry in self._files)

    def topics(self) -> Dict[str, TopicInfo]:
        """Return the bag's topics, with message counts from the summary or metadata.yaml.

        Returns:
            Topic name to :class:`TopicInfo`.
        """
        return dict(self._topics)

    def _files_from_directory(self) -> List[Path]:
        meta_path = self._path / METADATA_FILE
        if meta_path.is_file():
            try:
                loaded = yaml.safe_load(meta_path.read_text(encoding='utf-8'))
                info = loaded['rosbag2_bagfile_information']
                names = [str(name) for name in info['relative_file_paths']]
            except (OSError, yaml.YAMLError, KeyError, TypeError) as err:
                raise BagError(f'{meta_path} is not a rosbag2 metadata file '
                               f'({_one_line(err)})') from None
            if info.get('storage_identifier', STORAGE_IDENTIFIER) != STORAGE_IDENTIFIER:
                raise BagError(f'{self._path} uses storage {info.get("storage_identifier")!r}, '
                               'only mcap is supported')
            if info.get('compression_mode'):
                raise BagError(f'{self._path} uses rosbag2 {info.get("compression_mode")} '
                               'compression, which is not supported')
            self.metadata = info
            files = [self._path / Path(name).name for name in names]
            missing = [str(path) for path in files if not path.is_file()]
            if missing:
                raise BagError(f'bag file missing: {", ".join(missing)}')
            if not files:
                raise BagError(f'{meta_path} lists no files')
            return files
        files = sorted(self._path.glob('*.mcap'))
        if not files:
            raise BagError(f'{self._path} holds neither {METADATA_FILE} nor an .mcap file')
        return files

    def _open_file(self, path: Path) -> _FileIndex:
        try:
            with open(path, 'rb') as stream:
                records = StreamReader(stream).records
                header = next(records)
                if getattr(header, 'profile', None) is None:
                    raise BagError(f'{path} does not start with an MCAP header')
                if header.profile != PROFILE:
                    raise BagError(f'{path} has MCAP profile {header.profile!r}, not ros2')
        except BagError:
            raise
        except OSError as err:
            raise BagError(f'cannot read {path}: {err.strerror}') from None
        except Exception as err:  # noqa: B902 - any parse failure means "not an MCAP file"
            raise BagError(f'{path} is not an MCAP file ({_one_line(err)})') from None
        entry = _FileIndex(path, indexed=False)
        try:
            with open(path, 'rb') as stream:
                stream.seek(-len(_MAGIC), io.SEEK_END)
                if stream.read(len(_MAGIC)) == _MAGIC:
                    stream.seek(0)
                    summary = SeekingReader(stream).get_summary()
                    if summary is not None and summary.statistics is not None:
                        entry.indexed = True
                        entry.schemas = dict(summary.schemas)
                        entry.channels = dict(summary.channels)
                        entry.counts = dict(summary.statistics.channel_message_counts)
        except Exception:  # noqa: B902 - no usable summary: scan below
            entry.indexed = False
            entry.schemas, entry.channels, entry.counts = {}, {}, None
        if not entry.indexed:
            for record in self._scan(path, status=None):
                if isinstance(record, Schema):
                    entry.schemas[record.id] = record
                elif isinstance(record, Channel):
                    entry.channels[record.id] = record
        return entry

    def _scan(self, path: Path, status: Optional[ReadStatus]) -> Iterator:
        """Yield the records of a file in order, stopping quietly where it breaks."""
        size = path.stat().st_size
        with open(path, 'rb') as stream:
            reader = StreamReader(stream, record_size_limit=max(size, 1))
            good = 0
            try:
                for record in reader.records:
                    good = stream.tell()
                    yield record
            except Exception as err:  # noqa: B902 - truncated or corrupt: stop here
                if status is not None:
                    status.complete = False
                    status.file = str(path)
                    status.offset = good
                    status.size = size
                    status.reason = _one_line(err)

    def _collect_topics(self) -> Dict[str, TopicInfo]:
        topics: Dict[str, TopicInfo] = {}
        meta_topics = {}
        if self.metadata:
            for entry in self.metadata.get('topics_with_message_count') or []:
                meta = entry.get('topic_metadata', {})
                meta_topics[meta.get('name')] = (meta, int(entry.get('message_count', 0)))
        indexed = self.indexed
        counted: Dict[str, int] = {}
        for entry in self._files:
            for channel in entry.channels.values():
                if indexed:
                    counted[channel.topic] = counted.get(channel.topic, 0) + \
                        int((entry.counts or {}).get(channel.id, 0))
        for entry in self._files:
            for channel in entry.channels.values():
                if channel.topic in topics:
                    continue
                schema = entry.schemas.get(channel.schema_id)
                msg_type = schema.name if schema is not None else ''
                meta, count = meta_topics.get(channel.topic, ({}, 0))
                count = counted.get(channel.topic, count)
                if not msg_type:
                    msg_type = meta.get('type', '')
                topics[channel.topic] = TopicInfo(
                    channel.topic, msg_type, channel.message_encoding,
                    channel.metadata.get('offered_qos_profiles',
                                         meta.get('offered_qos_profiles', '')) or '',
                    channel.metadata.get('topic_type_hash',
                                         meta.get('type_description_hash', '')) or '',
                    count)
        for name, (meta, count) in meta_topics.items():
            if name and name not in topics and meta.get('type'):
                topics[name] = TopicInfo(name, meta['type'],
                                         meta.get('serialization_format', MESSAGE_ENCODING),
                                         meta.get('offered_qos_profiles', '') or '',
                                         meta.get('type_description_hash', '') or '', count)
        return topics

    def messages(self, topics: Optional[Sequence[str]] = None) -> Iterator[BagMessage]:
        """Yield the bag's messages: log-time order for indexed files, file order otherwise.

        After the iterator is exhausted, :attr:`status` tells whether everything was read and,
        if not, where reading stopped.

        Args:
            topics: Only these topic names (all when None).

        Yields:
            :class:`BagMessage` items.
        """
        wanted = set(topics) if topics is not None else None
        self.status = status = ReadStatus()
        for entry in self._files:
            if not status.complete:
                break
            if entry.indexed:
                iterator = self._indexed_messages(entry, wanted, status)
            else:
                iterator = self._streamed_messages(entry, wanted, status)
            for message in iterator:
                status.messages += 1
                if status.first_log_time is None:
                    status.first_log_time = message.log_time
                status.last_log_time = max(status.last_log_time or 0, message.log_time)
                yield message

    def _indexed_messages(self, entry: _FileIndex, wanted, status: ReadStatus):
        size = entry.path.stat().st_size
        with open(entry.path, 'rb') as stream:
            reader = SeekingReader(stream)
            try:
                for schema, channel, message in reader.iter_messages(
                        topics=list(wanted) if wanted is not None else None,
                        log_time_order=True):
                    yield BagMessage(channel.topic, schema.name if schema else '',
                                     message.data, message.log_time, message.publish_time)
            except Exception as err:  # noqa: B902 - corrupt chunk: stop here
                status.complete = False
                status.file = str(entry.path)
                status.offset = None
                status.size = size
                status.reason = _one_line(err)

    def _streamed_messages(self, entry: _FileIndex, wanted, status: ReadStatus):
        schemas: Dict[int, Schema] = {}
        channels: Dict[int, Channel] = {}
        for record in self._scan(entry.path, status):
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Message):
                channel = channels.get(record.channel_id)
                if channel is None or (wanted is not None and channel.topic not in wanted):
                    continue
                schema = schemas.get(channel.schema_id)
                yield BagMessage(channel.topic, schema.name if schema else '', record.data,
                                 record.log_time, record.publish_time)


def read_mcap_records(path: Union[str, os.PathLike]) -> Tuple[List, Optional[str]]:
    """Read every record of an MCAP file that a streaming reader can reach.

    Args:
        path: The ``.mcap`` file (possibly cut short).

    Returns:
        ``(records, error)``: the records in file order and a one-line reason when reading
        stopped early (None when the file ended properly).
    """
    records = []
    try:
        with open(path, 'rb') as stream:
            for record in StreamReader(stream).records:
                records.append(record)
    except Exception as err:  # noqa: B902 - McapError, struct.error, ... on a cut record
        return records, _one_line(err)
    return records, None

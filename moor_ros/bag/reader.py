# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Reading a rosbag2 bag directory (or one ``.mcap`` file) back, also when it was cut short.

Owns :class:`BagReader` (topics with types and recorded QoS, messages as bytes), the
:class:`ReadStatus` that says whether everything was read and where reading stopped, and
:func:`read_mcap_records` (every record a streaming reader reaches). A finished file is read
through its summary in log-time order; a file without a usable summary (a killed recorder, a
cut copy) is scanned in file order up to its last complete record. Public mcap API only.
"""

from dataclasses import dataclass, field
import io
import os
from pathlib import Path
from typing import Dict, Iterator, List, Optional, Sequence, Tuple, Union

from mcap.reader import SeekingReader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader

from moor_ros.bag.metadata import (MESSAGE_ENCODING, METADATA_FILE, one_line_reason, PROFILE,
                                   read_metadata_file, TopicInfo)
from moor_ros.model.errors import BagError

_MAGIC = b'\x89MCAP0\r\n'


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
        if (self._path / METADATA_FILE).is_file():
            self.metadata, files = read_metadata_file(self._path)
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
            raise BagError(f'{path} is not an MCAP file ({one_line_reason(err)})') from None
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
                    status.reason = one_line_reason(err)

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
                status.reason = one_line_reason(err)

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
        return records, one_line_reason(err)
    return records, None

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Writing a rosbag2 bag directory (``metadata.yaml`` + one MCAP file), built to survive a kill.

Owns :class:`BagWriter`: messages go into small chunks that are flushed to the file at least
every ``flush_period`` seconds (and whenever a chunk grows past ``chunk_size``) through a
write-through file, and ``metadata.yaml`` is written at open and rewritten (atomically) as
chunks land, counting only what is on disk, so a SIGKILLed recorder leaves a directory whose
complete chunks a streaming MCAP reader recovers. :meth:`BagWriter.finish` writes the summary
(statistics, chunk and message indexes), the ``rosbag2`` metadata record and the final
``metadata.yaml``. Only the public ``mcap.writer`` API is used here; the fast message path that
needs mcap's internals is in :mod:`moor_ros.bag._mcap_internals`.
"""

import os
from pathlib import Path
import threading
import time
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

from mcap.writer import CompressionType, IndexType, LIBRARY_IDENTIFIER, Writer

from moor_ros.bag._mcap_internals import ChunkAppender, MESSAGE_OVERHEAD
from moor_ros.bag.definitions import (message_definition, split_type_name,
                                      type_description_hash_or_lookup)
from moor_ros.bag.metadata import (bagfile_information, mcap_metadata_record, MESSAGE_ENCODING,
                                   METADATA_FILE, PROFILE, ROS_DISTRO, TopicInfo,
                                   write_metadata_file)
from moor_ros.bag.qos import qos_profiles_to_yaml
from moor_ros.model.errors import BagError

DEFAULT_CHUNK_SIZE = 256 * 1024
DEFAULT_FLUSH_PERIOD = 0.5
DEFAULT_METADATA_PERIOD = 1.0

_COMPRESSION = {
    '': CompressionType.NONE,
    'none': CompressionType.NONE,
    'zstd': CompressionType.ZSTD,
    'lz4': CompressionType.LZ4,
}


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
                           library=library or f'moor_ros.bag ({LIBRARY_IDENTIFIER})')
        self._appender = ChunkAppender.attach(self._writer)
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
                    size += len(items[stop][0]) + MESSAGE_OVERHEAD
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
        return bagfile_information(self._topics.values(), counts, start, end, self._file_name,
                                   self._custom_data, self._ros_distro)

    def _mcap_metadata_record(self, final: bool) -> Dict[str, str]:
        return mcap_metadata_record(self._metadata(final), self._ros_distro)

    def _write_metadata_file(self, final: bool) -> None:
        write_metadata_file(self._metadata_path, self._metadata(final), fsync=final)
        self._last_metadata = time.monotonic()
        self._metadata_dirty = False

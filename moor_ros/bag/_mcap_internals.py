# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The one module that touches mcap's private internals: the writer's fast message path.

``mcap.writer.Writer.add_message`` costs about ten microseconds of Python per message; a
recorder at tens of thousands of messages per second would spend most of its time there.
:class:`ChunkAppender` appends the same Message records, chunk message index entries and
statistics straight into the writer's own chunk builder. It relies on private attributes of
mcap 1.x (checked against mcap 1.6): the name-mangled ``Writer.__chunk_builder`` (an
``mcap._chunk_builder.ChunkBuilder``) and ``Writer.__statistics``, the builder's
``record_writer._buffer``, ``message_indices``, ``num_messages``, ``message_start_time`` and
``message_end_time``, and the statistics' counts and times. :func:`missing_internals` names
whatever of that is not as expected; then :meth:`ChunkAppender.attach` returns None and the
writer falls back to ``add_message`` (same bytes, slower). ``test/test_bag_internals.py`` fails
when anything listed here is missing, so an mcap upgrade that changes them fails in a test.
"""

from collections import defaultdict
import io
import struct
from typing import List, Optional

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import MessageIndex
from mcap.writer import Writer

try:
    from mcap._chunk_builder import ChunkBuilder
except ImportError:  # another mcap layout: missing_internals() says so, add_message is used
    ChunkBuilder = None

MESSAGE_HEADER = struct.Struct('<BQHIQQ')  # opcode, record length, channel, sequence, times
MESSAGE_FIXED = 2 + 4 + 8 + 8  # record length without the data
MESSAGE_OVERHEAD = MESSAGE_HEADER.size  # bytes of a message record besides its data
_OP_MESSAGE = int(Opcode.MESSAGE)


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


def missing_internals(writer: Writer) -> List[str]:
    """Name the private mcap internals :class:`ChunkAppender` needs that ``writer`` lacks.

    Args:
        writer: A started ``mcap.writer.Writer`` with chunking.

    Returns:
        One description per missing or changed attribute; empty when all are as expected.
    """
    if ChunkBuilder is None:
        return ['mcap._chunk_builder.ChunkBuilder (module or class gone)']
    missing = []
    builder = getattr(writer, '_Writer__chunk_builder', None)
    statistics = getattr(writer, '_Writer__statistics', None)
    if not isinstance(builder, ChunkBuilder):
        missing.append('Writer.__chunk_builder (a ChunkBuilder)')
        builder = None
    if statistics is None:
        missing.append('Writer.__statistics')
    if builder is not None:
        record_writer = getattr(builder, 'record_writer', None)
        if not isinstance(record_writer, RecordBuilder):
            missing.append('ChunkBuilder.record_writer (a RecordBuilder)')
        elif not isinstance(getattr(record_writer, '_buffer', None), io.BytesIO):
            missing.append('RecordBuilder._buffer (a BytesIO)')
        if not isinstance(getattr(builder, 'message_indices', None), dict):
            missing.append('ChunkBuilder.message_indices (a dict)')
        for name in ('num_messages', 'message_start_time', 'message_end_time'):
            if not isinstance(getattr(builder, name, None), int):
                missing.append(f'ChunkBuilder.{name} (an int)')
    if statistics is not None:
        for name in ('message_count', 'message_start_time', 'message_end_time'):
            if not isinstance(getattr(statistics, name, None), int):
                missing.append(f'Statistics.{name} (an int)')
        counts = getattr(statistics, 'channel_message_counts', None)
        if not (isinstance(counts, defaultdict) and counts.default_factory is int):
            missing.append('Statistics.channel_message_counts (a defaultdict(int))')
    return missing


class ChunkAppender:
    """Appends many messages straight into the current chunk of an ``mcap.writer.Writer``.

    One ``struct.pack`` and one write per message, the same chunk message index entries and
    the same statistics as ``add_message``; everything else -- chunk, index and summary
    writing -- stays the mcap library's, and the file is byte for byte what ``add_message``
    would have written (``test/test_bench.py`` checks that).
    """

    def __init__(self, builder, statistics):
        self._builder = builder
        self._statistics = statistics

    @classmethod
    def attach(cls, writer: Writer) -> Optional['ChunkAppender']:
        """Return an appender for ``writer``, or None when its internals are not as expected."""
        if missing_internals(writer):
            return None
        return cls(getattr(writer, '_Writer__chunk_builder'),
                   getattr(writer, '_Writer__statistics'))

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
        pack = MESSAGE_HEADER.pack
        opcode = _OP_MESSAGE
        offset = buffer.tell()
        first = items[0][1]
        low = high = first
        for data, log_time, publish_time in items:
            sequence = (sequence + 1) & 0xFFFFFFFF
            add_entry((log_time, offset))
            size = len(data)
            write(pack(opcode, MESSAGE_FIXED + size, channel_id, sequence, log_time,
                       publish_time))
            write(data)
            offset += MESSAGE_OVERHEAD + size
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

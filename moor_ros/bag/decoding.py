# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Reading a bag's messages decoded, for offline analyses of a recording (``moor report``).

Owns :class:`DecodingReader`: it opens a bag with :class:`~moor_ros.bag.reader.BagReader`,
counts every topic's messages, decodes those of the topics it is given (when the recorded type
is the expected one) and turns a truncated or undecodable bag into a completeness flag and a
one-line problem, or into a :class:`BagError` when nothing at all is readable. The caller
passes the deserialiser (``rclpy.serialization.deserialize_message``), so this package imports
no rclpy.
"""

from collections import Counter
from dataclasses import dataclass
import os
from typing import Any, Callable, Iterator, Mapping, Tuple, Union

from moor_ros.bag.reader import BagReader
from moor_ros.model.errors import BagError


@dataclass(frozen=True)
class DecodedMessage:
    """One decoded message of a bag."""

    topic: str
    log_time: int  # receive time [ns]
    message: Any


class DecodingReader:
    """Read a bag and decode the messages of chosen topics.

    After :meth:`messages` is exhausted, :attr:`counts` holds every topic's number of messages
    read (decoded or not), :attr:`complete` whether the whole bag was read and decoded, and
    :attr:`problem` a one-line reason when not.

    Args:
        path: The bag directory or an ``.mcap`` file.
        decoders: Topic name to ``(type name, message class)``; a message is decoded only when
            its recorded type is that name, the others are only counted.
        deserialize: ``(bytes, message class) -> message``.

    Raises:
        BagError: ``'<path>: unreadable bag (<reason>)'`` when the bag cannot be opened.
    """

    def __init__(self, path: Union[str, os.PathLike],
                 decoders: Mapping[str, Tuple[str, type]],
                 deserialize: Callable[[bytes, type], Any]):
        self._path = path
        self._decoders = dict(decoders)
        self._deserialize = deserialize
        try:
            self._reader = BagReader(path)
        except BagError as err:
            raise BagError(f'{path}: unreadable bag ({err})') from None
        self.counts: Counter = Counter()
        self.complete = True
        self.problem = ''

    def messages(self) -> Iterator[DecodedMessage]:
        """Yield the decoded messages, in the order :meth:`BagReader.messages` gives.

        Decoding stops at the first message that does not decode; reading stops where the
        file breaks.

        Yields:
            :class:`DecodedMessage` items.

        Raises:
            BagError: Nothing could be read (``'<path>: unreadable bag (<reason>)'``), raised
                once the readable part is exhausted.
        """
        for item in self._reader.messages():
            topic = item.topic
            self.counts[topic] += 1
            type_name, cls = self._decoders.get(topic, ('', None))
            if cls is None or item.msg_type != type_name:
                continue
            try:
                message = self._deserialize(item.data, cls)
            except Exception as err:  # noqa: B902 - a corrupt message ends the readable part
                self.complete, self.problem = False, f'{topic}: undecodable message ({err})'
                break
            yield DecodedMessage(topic, item.log_time, message)
        status = self._reader.status
        if self.complete and not status.complete:
            self.complete, self.problem = False, status.describe()
        if not any(self.counts.values()) and not self.complete:
            raise BagError(f'{self._path}: unreadable bag ({self.problem})')

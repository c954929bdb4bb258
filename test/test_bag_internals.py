# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The mcap internals the bag writer's fast path relies on: there, pinned, and used in one place.

An mcap release that renames them must fail here, not make recorders silently slower (the
writer would fall back to ``Writer.add_message``). That the fast path writes the very bytes
``add_message`` writes is checked in ``test_bench.py``.
"""

import io
from pathlib import Path
import re

import mcap
from mcap.writer import Writer

from moor_ros.bag import _mcap_internals, BagWriter
from moor_ros.bag._mcap_internals import ChunkAppender, missing_internals

ROOT = Path(__file__).resolve().parents[1]


def _started_writer(**options) -> Writer:
    writer = Writer(io.BytesIO(), **options)
    writer.start(profile='ros2', library='test')
    schema = writer.register_schema('std_msgs/msg/String', 'ros2msg', b'string data')
    writer.register_channel('/a', 'cdr', schema)
    return writer


def test_the_installed_mcap_is_the_major_version_setup_py_pins():
    pin = re.search(r"'mcap>=([0-9.]+),<([0-9]+)'", (ROOT / 'setup.py').read_text())
    assert pin, 'setup.py no longer pins mcap as >=X.Y,<N'
    installed = tuple(int(part) for part in mcap.__version__.split('.')[:2])
    lower = tuple(int(part) for part in pin.group(1).split('.')[:2])
    assert installed >= lower and installed[0] == int(pin.group(2)) - 1, \
        (mcap.__version__, pin.group(0))


def test_every_private_mcap_attribute_the_fast_path_uses_is_there(tmp_path):
    writer = _started_writer(chunk_size=1 << 20)
    assert missing_internals(writer) == []
    appender = ChunkAppender.attach(writer)
    assert appender is not None
    assert appender.append(1, 0, [(b'\x00\x01', 10, 9), (b'\x02', 5, 4)]) == 2
    writer.flush()  # a finished chunk replaces the builder's buffer: still as expected
    assert missing_internals(writer) == []
    assert appender.append(1, 2, [(b'\x03', 20, 19)]) == 3
    writer.finish()
    with BagWriter(tmp_path / 'bag') as bag:
        assert bag._appender is not None  # the recorder's writer takes the fast path


def test_missing_internals_names_what_is_gone():
    assert missing_internals(_started_writer(use_chunking=False)) == [
        'Writer.__chunk_builder (a ChunkBuilder)']
    writer = _started_writer()
    del writer._Writer__chunk_builder.record_writer._buffer
    writer._Writer__statistics.channel_message_counts = {}
    assert missing_internals(writer) == [
        'RecordBuilder._buffer (a BytesIO)',
        'Statistics.channel_message_counts (a defaultdict(int))']
    assert ChunkAppender.attach(writer) is None


def test_only_the_internals_module_touches_mcap_private_names():
    private = re.compile(r'mcap\._|_Writer__|\._buffer\b|_chunk_builder')
    package = ROOT / 'moor_ros'
    offenders = [str(path.relative_to(ROOT)) for path in sorted(package.rglob('*.py'))
                 if path != Path(_mcap_internals.__file__).resolve()
                 and private.search(path.read_text(encoding='utf-8'))]
    assert offenders == []
    assert private.search(Path(_mcap_internals.__file__).read_text(encoding='utf-8'))

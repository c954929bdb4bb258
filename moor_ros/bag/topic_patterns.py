# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Topic name glob patterns (which topics a recorder records and a replay plays).

``**`` matches any run of characters (across ``/``), ``*`` any run within one name segment,
``?`` one character; anything else is literal.
"""

import functools
import re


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

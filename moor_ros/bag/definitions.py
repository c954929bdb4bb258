# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Message definitions for MCAP schemas, and type description hashes, from installed files.

Owns how a ROS interface type name (``pkg/msg/Type``) is found on disk (the ament index, then
``share/`` under ``sys.prefix``), the full definition text rosbag2_storage_mcap writes as an MCAP
schema (``ros2msg``, or ``ros2idl`` when only ``.idl`` files are installed), and the RIHS01
type hash from the installed ``.json`` type description. Imports neither rclpy nor mcap.
"""

import functools
import json
import os
from pathlib import Path
import re
import sys
from typing import List, Optional, Tuple

from moor_ros.model.errors import BagError

SEPARATOR = '=' * 80

_PRIMITIVE_TYPES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string'))
# Same expressions as rosbag2_storage_mcap's message_definition_cache.
_MSG_FIELD_TYPE_RE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_IDL_INCLUDE_RE = re.compile(r'(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)')
_TYPE_NAME_RE = re.compile(
    r'^([a-zA-Z][a-zA-Z0-9_]*)/(?:(msg|srv|action)/)?([a-zA-Z][a-zA-Z0-9_]*)$')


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

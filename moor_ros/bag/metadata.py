# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The rosbag2 side of a bag directory: ``metadata.yaml`` and the format's constants.

Owns the layout of ``rosbag2_bagfile_information`` (version 8, as ``ros2 bag record -s mcap``
writes it on Jazzy): building it from the recorded topics and counts, dumping it as yaml-cpp
does (block style, indented sequences, ``offered_qos_profiles`` double-quoted), writing
``metadata.yaml`` atomically, and reading it back (which MCAP files the bag holds). Also the
:class:`TopicInfo` of a topic and the one-line form of a reading error. Imports no mcap.
"""

from dataclasses import dataclass
import os
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Tuple

from moor_ros.bag.qos import qos_profiles_from_yaml
from moor_ros.model.errors import BagError, one_line
import yaml

ROS_DISTRO = 'jazzy'
METADATA_VERSION = 8
STORAGE_IDENTIFIER = 'mcap'
METADATA_FILE = 'metadata.yaml'
PROFILE = 'ros2'
MESSAGE_ENCODING = 'cdr'


@dataclass
class TopicInfo:
    """One topic of a bag, as listed in ``metadata.yaml``."""

    name: str
    type: str  # noqa: A003 - the field name metadata.yaml uses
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


def bagfile_information(topics: Iterable[TopicInfo], counts: Mapping[str, int],
                        start: Optional[int], end: Optional[int], file_name: str,
                        custom_data: Mapping[str, str], ros_distro: str) -> Dict:
    """Return the ``rosbag2_bagfile_information`` of a one-file bag.

    Args:
        topics: The recorded topics, in registration order.
        counts: Messages per topic name (missing: none).
        start: The earliest receive time [ns], None when no message.
        end: The latest receive time [ns], None when no message.
        file_name: The MCAP file's name inside the bag directory.
        custom_data: ``custom_data`` (string to string; empty is written as ``~``).
        ros_distro: ``ros_distro``.

    Returns:
        The mapping, in rosbag2's key order.
    """
    topics = list(topics)
    total = sum(counts.get(info.name, 0) for info in topics)
    start_ns = int(start) if start is not None else 0
    duration_ns = int(end - start) if start is not None and end is not None else 0
    entries = [{
        'topic_metadata': {
            'name': info.name,
            'type': info.type,
            'serialization_format': info.serialization_format,
            'offered_qos_profiles': _QuotedStr(info.offered_qos_profiles),
            'type_description_hash': info.type_description_hash,
        },
        'message_count': counts.get(info.name, 0),
    } for info in topics]
    return {
        'version': METADATA_VERSION,
        'storage_identifier': STORAGE_IDENTIFIER,
        'duration': {'nanoseconds': duration_ns},
        'starting_time': {'nanoseconds_since_epoch': start_ns},
        'message_count': total,
        'topics_with_message_count': entries,
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [{
            'path': file_name,
            'starting_time': {'nanoseconds_since_epoch': start_ns},
            'duration': {'nanoseconds': duration_ns},
            'message_count': total,
        }],
        'custom_data': dict(custom_data) if custom_data else None,
        'ros_distro': ros_distro,
    }


def mcap_metadata_record(information: Mapping, ros_distro: str) -> Dict[str, str]:
    """Return the MCAP ``rosbag2`` metadata record of a bag's information.

    Args:
        information: From :func:`bagfile_information`.
        ros_distro: Written as ``ROS_DISTRO``.

    Returns:
        ``{serialized_metadata, ROS_DISTRO}``.
    """
    return {'serialized_metadata': _dump_yaml(information), 'ROS_DISTRO': ros_distro}


def write_metadata_file(path: Path, information: Mapping, fsync: bool = False) -> None:
    """Write ``metadata.yaml`` atomically (a temporary file, then a rename).

    Args:
        path: The ``metadata.yaml`` path.
        information: From :func:`bagfile_information`.
        fsync: Sync the file to disk before the rename.
    """
    _atomic_write_text(path, _dump_yaml({'rosbag2_bagfile_information': information}),
                       fsync=fsync)


def read_metadata_file(directory: Path) -> Tuple[Dict, List[Path]]:
    """Read a bag directory's ``metadata.yaml``.

    Args:
        directory: The bag directory; its ``metadata.yaml`` must exist.

    Returns:
        ``(information, files)``: the ``rosbag2_bagfile_information`` mapping and the paths of
        the MCAP files it lists, in order.

    Raises:
        BagError: The file is not rosbag2 metadata, names another storage or rosbag2
            compression, lists no file or a file that is missing (one-line reason).
    """
    meta_path = directory / METADATA_FILE
    try:
        loaded = yaml.safe_load(meta_path.read_text(encoding='utf-8'))
        info = loaded['rosbag2_bagfile_information']
        names = [str(name) for name in info['relative_file_paths']]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as err:
        raise BagError(f'{meta_path} is not a rosbag2 metadata file '
                       f'({one_line_reason(err)})') from None
    if info.get('storage_identifier', STORAGE_IDENTIFIER) != STORAGE_IDENTIFIER:
        raise BagError(f'{directory} uses storage {info.get("storage_identifier")!r}, '
                       'only mcap is supported')
    if info.get('compression_mode'):
        raise BagError(f'{directory} uses rosbag2 {info.get("compression_mode")} '
                       'compression, which is not supported')
    files = [directory / Path(name).name for name in names]
    missing = [str(path) for path in files if not path.is_file()]
    if missing:
        raise BagError(f'bag file missing: {", ".join(missing)}')
    if not files:
        raise BagError(f'{meta_path} lists no files')
    return info, files


def one_line_reason(err: BaseException) -> str:
    """Return ``ErrorType: first line of the message`` (the reason a reading error gives)."""
    return one_line(err, named=True, first_line=True)

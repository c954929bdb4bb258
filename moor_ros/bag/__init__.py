# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""rosbag2 bag directories (``metadata.yaml`` + MCAP), written and read without rosbag2.

A bag is what ``ros2 bag record -s mcap`` (Jazzy) leaves behind::

    DIR/metadata.yaml       rosbag2_bagfile_information, version 8
    DIR/<DIRNAME>_0.mcap    profile ros2, cdr messages, ros2msg schemas

The modules: :mod:`~moor_ros.bag.writer` (:class:`BagWriter`, crash-safe writing),
:mod:`~moor_ros.bag.reader` (:class:`BagReader`, also of a truncated bag),
:mod:`~moor_ros.bag.decoding` (decoded messages for offline analyses),
:mod:`~moor_ros.bag.metadata` (``metadata.yaml`` and the format's constants),
:mod:`~moor_ros.bag.definitions` (MCAP schemas and type hashes), :mod:`~moor_ros.bag.qos`
(``offered_qos_profiles``), :mod:`~moor_ros.bag.topic_patterns` (topic globs) and
:mod:`~moor_ros.bag._mcap_internals`, the only one that touches mcap's private internals.
The package imports neither rclpy nor any message package (QoS profiles are duck-typed) and,
of the rest of moor_ros, only :mod:`moor_ros.model.errors`; errors are
:class:`~moor_ros.model.errors.BagError`.
"""

from moor_ros.bag.decoding import DecodedMessage, DecodingReader
from moor_ros.bag.definitions import (find_interface_file, message_definition, SEPARATOR,
                                      split_type_name, type_description_hash,
                                      type_description_hash_or_lookup)
from moor_ros.bag.metadata import (MESSAGE_ENCODING, METADATA_FILE, METADATA_VERSION, PROFILE,
                                   ROS_DISTRO, STORAGE_IDENTIFIER, TopicInfo)
from moor_ros.bag.qos import qos_profile_to_dict, qos_profiles_from_yaml, qos_profiles_to_yaml
from moor_ros.bag.reader import BagMessage, BagReader, read_mcap_records, ReadStatus
from moor_ros.bag.topic_patterns import topic_matches
from moor_ros.bag.writer import (BagWriter, DEFAULT_CHUNK_SIZE, DEFAULT_FLUSH_PERIOD,
                                 DEFAULT_METADATA_PERIOD)
from moor_ros.model.errors import BagError

__all__ = [
    'BagError', 'BagMessage', 'BagReader', 'BagWriter', 'DecodedMessage', 'DecodingReader',
    'DEFAULT_CHUNK_SIZE', 'DEFAULT_FLUSH_PERIOD', 'DEFAULT_METADATA_PERIOD',
    'find_interface_file', 'message_definition', 'MESSAGE_ENCODING', 'METADATA_FILE',
    'METADATA_VERSION', 'PROFILE', 'qos_profile_to_dict', 'qos_profiles_from_yaml',
    'qos_profiles_to_yaml', 'read_mcap_records', 'ReadStatus', 'ROS_DISTRO', 'SEPARATOR',
    'split_type_name', 'STORAGE_IDENTIFIER', 'topic_matches', 'TopicInfo',
    'type_description_hash', 'type_description_hash_or_lookup',
]

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Offered QoS profiles as a bag records them (``offered_qos_profiles``).

Owns the conversion between QoS profiles (rclpy ``QoSProfile`` objects, duck-typed, or rosbag2
dicts) and the text rosbag2 Jazzy writes into ``metadata.yaml`` and the MCAP channel metadata:
metadata version 8, policies as integers, durations as ``{sec, nsec}``. Reading also accepts
version 9's policy names. Imports neither rclpy nor mcap.
"""

from typing import Dict, Iterable, List, Mapping, Optional, Union

import yaml

# rmw_time_t of RMW_DURATION_INFINITE, as rosbag2 writes it.
_NS_PER_S = 1_000_000_000
_INFINITE_NS = 9223372036854775807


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

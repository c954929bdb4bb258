# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Keep DDS discovery and traffic on this machine (loopback only).

The package ships a Fast DDS profile (``moor_ros/config/fastdds_localhost.xml``) whose only
transport is UDPv4 whitelisted to ``127.0.0.1``. Tests, CI and ``moor demo`` point
``FASTRTPS_DEFAULT_PROFILES_FILE`` at it, unless the user already set that variable.

The environment must be set before the middleware is loaded, i.e. before ``rclpy.init()``
(setting it before ``import rclpy`` is safest).
"""

import os
from pathlib import Path
import random
from typing import Mapping, MutableMapping, Optional

PROFILES_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'
RMW_ENV = 'RMW_IMPLEMENTATION'
RMW_FASTRTPS = 'rmw_fastrtps_cpp'

_PROFILE_PATH = Path(__file__).resolve().parent.parent / 'config' / 'fastdds_localhost.xml'


def loopback_profile_path() -> Path:
    """Return the path of the packaged loopback-only Fast DDS profile.

    Returns:
        Absolute path of ``fastdds_localhost.xml``.
    """
    return _PROFILE_PATH


def _set_defaults(env: MutableMapping[str, str]) -> None:
    """Set the loopback defaults in ``env`` where they are not already set (non-empty)."""
    if not env.get(PROFILES_ENV):
        env[PROFILES_ENV] = str(loopback_profile_path())
    if not env.get(RMW_ENV):
        env[RMW_ENV] = RMW_FASTRTPS


def loopback_environment(env: Optional[Mapping[str, str]] = None) -> dict:
    """Return a copy of an environment that keeps DDS on loopback.

    ``FASTRTPS_DEFAULT_PROFILES_FILE`` is set to the packaged profile and
    ``RMW_IMPLEMENTATION`` to ``rmw_fastrtps_cpp``, each only if not already set.

    Args:
        env: Environment to start from; ``os.environ`` when None. It is not modified.

    Returns:
        A new dict, suitable for ``subprocess`` ``env=``.
    """
    result = dict(os.environ if env is None else env)
    _set_defaults(result)
    return result


def apply_loopback_environment() -> None:
    """Apply the defaults of :func:`loopback_environment` to ``os.environ`` in place."""
    _set_defaults(os.environ)


def random_domain_id() -> int:
    """Return a random ROS domain id in [1, 100] (never 0, the shared default).

    Returns:
        The domain id.
    """
    return random.SystemRandom().randint(1, 100)


def child_environment() -> dict:
    """Environment of a child process: loopback DDS and a random domain id of its own."""
    env = loopback_environment()
    env['ROS_DOMAIN_ID'] = str(random_domain_id())
    env.setdefault('MPLBACKEND', 'Agg')
    return env

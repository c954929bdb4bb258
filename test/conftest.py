# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Test-wide set-up: every test (and every process it starts) stays on loopback DDS.

This runs at import time, before any test module imports rclpy, so the middleware reads the
loopback-only Fast DDS profile and a random ``ROS_DOMAIN_ID`` (values already set by the user
or by colcon are kept).
"""

import os

from moor_ros.ros.dds import apply_loopback_environment, random_domain_id

apply_loopback_environment()
if not os.environ.get('ROS_DOMAIN_ID'):
    os.environ['ROS_DOMAIN_ID'] = str(random_domain_id())

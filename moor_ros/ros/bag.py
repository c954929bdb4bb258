# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Transitional alias of :mod:`moor_ros.bag` (the bag code moved there): re-exports only.

Kept for importers not yet moved (``moor_ros/tools/bench_recorder.py``); delete it once none
imports ``moor_ros.ros.bag``.
"""

from moor_ros.bag import *  # noqa: F401,F403 - the same public names
from moor_ros.bag import __all__  # noqa: F401

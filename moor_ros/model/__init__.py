# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The physics of a spread mooring with subsurface buoys (numpy/scipy only, no ROS)."""

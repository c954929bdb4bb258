# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""ROS 2 adapters (nodes, message conversion)."""

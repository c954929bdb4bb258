# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The stability monitor's logic, free of ROS: the node (moor_ros.ros) adapts it."""

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Live stability monitoring of a buoy-supported spread mooring for ROS 2 Jazzy."""

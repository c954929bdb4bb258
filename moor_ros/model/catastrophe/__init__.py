# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Catastrophe sets over two parameters, and distances to the boundary."""

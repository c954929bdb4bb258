# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Mooring lines: the elastic catenary, a line of segments and buoys, its statics."""

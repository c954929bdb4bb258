# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Offline command line (`moor`), reports and plots."""

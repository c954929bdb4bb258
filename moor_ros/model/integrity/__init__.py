# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Mooring integrity: damage conditions, signatures, the identifier, the field vessel."""

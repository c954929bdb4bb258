# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Hull models: the contract, the registry by name, the models."""

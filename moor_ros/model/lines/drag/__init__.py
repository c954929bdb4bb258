# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Line-drag formulations: the contract, the registry by name, the formulations."""

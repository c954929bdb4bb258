# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""``python -m moor_ros.cli``: the same as `moor`."""

import sys

from moor_ros.cli.main import main

if __name__ == '__main__':
    sys.exit(main())

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Hold what the `moor` subcommands run.

Results, reports, plots, sweeps, the demo; the command line itself is :mod:`moor_ros.cli`.
"""

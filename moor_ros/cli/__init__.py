# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The offline command line `moor`: one module per subcommand, registered in :mod:`.main`.

Each subcommand module has ``DESCRIPTION``, ``add_arguments(parser)`` and ``main(args) -> int``
(the exit status); the work is done in :mod:`moor_ros.tools`, :mod:`moor_ros.bench` and
:mod:`moor_ros.model`.
"""

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Options every `moor` subcommand that reads a scenario shares."""

from moor_ros.model.parameters import keys_text
from moor_ros.model.scenario import builtin_names, DEFAULT_SCENARIO


def add_common(parser):
    """``--scenario``, repeated ``--set`` and ``--json``."""
    parser.add_argument('--scenario', default=DEFAULT_SCENARIO,
                        help=f'built-in scenario ({", ".join(builtin_names())}) or a YAML file '
                             f'(default {DEFAULT_SCENARIO})')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help=f'override, repeatable; keys: {keys_text()}')
    parser.add_argument('--json', action='store_true', help='print results as JSON')

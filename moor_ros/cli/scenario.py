# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor scenario check FILE` and `moor scenario show NAME` (docs/scenario.md §1)."""

import json
from pathlib import Path

from moor_ros.model.errors import UsageError
from moor_ros.model.scenario import builtin_names

DESCRIPTION = ('Check a scenario file against the schema and the plausibility checks (exit 0: '
               'valid, no error; 1: invalid or an error-severity check), or print a built-in '
               'scenario as a commented YAML to start from. Every key: docs/scenario.md.')


def add_arguments(parser):
    """Add the actions of `moor scenario`: ``check FILE`` and ``show NAME``."""
    actions = parser.add_subparsers(dest='action', metavar='ACTION')
    check = actions.add_parser('check', help='validate a scenario file, then the plausibility '
                                             'checks',
                               description='Validate a scenario file (or built-in) against '
                                           'the schema, then run the plausibility checks.')
    check.add_argument('file', metavar='FILE', help='scenario YAML file or built-in name')
    check.add_argument('--json', action='store_true', help='print the report as JSON')
    show = actions.add_parser('show', help='print a built-in scenario as a commented YAML',
                              description='Print a built-in scenario as YAML, every key '
                                          'commented with its unit and description.')
    show.add_argument('name', metavar='NAME', help=f'built-in scenario '
                                                   f'({", ".join(builtin_names())})')


def main(args) -> int:
    """Run `moor scenario`; returns the exit status (check: 1 when not ok)."""
    from moor_ros.tools.scenario import check, show
    if args.action is None:
        raise UsageError('give an action: check FILE or show NAME')
    if args.action == 'show':
        if args.name not in builtin_names():
            raise UsageError(f'unknown built-in scenario {args.name!r} (built-ins: '
                             f'{", ".join(builtin_names())})')
        print(show(args.name), end='')
        return 0
    if args.file not in builtin_names() and not Path(args.file).exists():
        raise UsageError(f'{args.file}: no such file (and not a built-in scenario)')
    report = check(args.file)
    print(json.dumps(report.as_dict(), indent=2, default=float) if args.json else
          report.text())
    return 0 if report.ok else 1

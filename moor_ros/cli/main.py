# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The `moor` command line: offline analysis of a spread mooring with subsurface buoys.

Every subcommand takes ``--scenario NAME|FILE`` and repeated ``--set key=value``; bad input ends
with exit status 2 and one line on stderr.
"""

import argparse
import sys

from moor_ros.cli import (bench, catastrophe, corner_study, demo, equilibrium, export_moordyn,
                          field_eval, import_moordyn, report, scenario, sensitivity, simulate)
from moor_ros.model.errors import MoorError, one_line, UsageError

COMMANDS = (
    ('equilibrium', equilibrium, 'principal equilibrium and its stability'),
    ('simulate', simulate, 'time-domain simulation to CSV'),
    ('demo', demo, 'simulator + monitor + recorder, recorded to a bag'),
    ('report', report, 'plots and summary of a recorded bag'),
    ('catastrophe', catastrophe, 'catastrophe sets (region boundaries) over two parameters'),
    ('sensitivity', sensitivity, 'how the regions move within published coefficient ranges '
                                 '(Dask sweep)'),
    ('corner-study', corner_study, 'the sag point at the corner of the design square, '
                                   'candidate by candidate'),
    ('bench', bench, 'performance table (monitor update vs MoorPy, simulation, Figure 4, '
                     'recorder, scaling, memory)'),
    ('field-eval', field_eval, 'offline evaluation of the failure identification (no ROS)'),
    ('scenario', scenario, 'check a scenario file; print a built-in as a commented YAML'),
    ('import', import_moordyn, 'a MoorDyn v2 input file as a scenario (moor import moordyn)'),
    ('export', export_moordyn, 'a scenario as a MoorDyn v2 input file (moor export moordyn)'),
)
"""The subcommands, in the order of `moor --help`: (name, module, one-line help). Each module
has ``DESCRIPTION``, ``add_arguments(parser)`` and ``main(args) -> int``."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line instead of exiting with a usage block."""

    def error(self, message):
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    """Build the parser of `moor` with every subcommand of :data:`COMMANDS`."""
    parser = _Parser(prog='moor', description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='command', metavar='COMMAND', parser_class=_Parser)
    for name, module, text in COMMANDS:
        module.add_arguments(sub.add_parser(name, help=text, description=module.DESCRIPTION))
    return parser


def main(argv=None) -> int:
    """Run `moor` and return the exit status.

    The entry point of `moor` and the one error boundary of the command line: every expected
    error ends with one line on stderr and exit status 2.
    """
    parser = build_parser()
    name = 'moor'
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        name = f'moor {args.command}'
        module = next(m for command, m, _ in COMMANDS if command == args.command)
        return module.main(args)
    except MoorError as err:  # every expected error: bad input, unreadable bag, output
        print(f'{name}: error: {one_line(err)}', file=sys.stderr)
        return 2
    except OSError as err:  # a path of the user's that cannot be read or written
        where = f': {err.filename}' if err.filename else ''
        print(f'{name}: error: {err.strerror or one_line(err)}{where}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'{name}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())

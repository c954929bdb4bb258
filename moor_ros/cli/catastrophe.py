# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Define `moor catastrophe`: catastrophe sets over two design parameters.

The run: :mod:`moor_ros.tools.catastrophe_run`.
"""

import json
import sys

from moor_ros.cli.arguments import add_sweep
from moor_ros.model.scenario import DEFAULT_SCENARIO
from moor_ros.tools.catastrophe_run import DEFAULT_RESOLUTION

DESCRIPTION = ('Trace where the principal equilibrium loses stability (static: I <-> II, '
               'dynamic: I <-> III) over two design parameters, for one or more water '
               "depths; write boundary CSVs, region shares and a PNG like the paper's "
               'Figure 4.')


def add_arguments(parser):
    """Add the options of `moor catastrophe`."""
    add_sweep(parser, f'{DEFAULT_SCENARIO}; all go on one chart', "the scenario's",
              DEFAULT_RESOLUTION, 'moor_catastrophe')
    parser.add_argument('--no-plot', action='store_true', help='skip the PNG')


def main(args) -> int:
    """Run `moor catastrophe`; returns the exit status (130: interrupted, finished sets kept)."""
    from moor_ros.tools.catastrophe_run import run_catastrophe, summary_text
    from moor_ros.tools.sweep import choose_cluster
    run = run_catastrophe(args, *choose_cluster(args.workers, args.scheduler))
    doc = run.doc
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(summary_text(doc))
        print(f'{len(doc["results"])} of {run.sets} sets in {doc["wall_s"]:.1f} s wall '
              f'({doc["workers"]} workers); files in {run.out}')
    if doc['interrupted']:
        print(f'moor catastrophe: interrupted; {len(doc["results"])} of {run.sets} sets '
              f'finished and written to {run.out}', file=sys.stderr)
        return 130
    return 0

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Define `moor catastrophe`: catastrophe sets over two design parameters.

The run: :mod:`moor_ros.tools.catastrophe_run`.
"""

import json
from pathlib import Path
import sys

from moor_ros.cli.arguments import (add_sweep, overrides, parse_axis, parse_depths,
                                    parse_resolution, resolution_text, scenario_names)
from moor_ros.model.errors import UsageError
from moor_ros.model.scenario import DEFAULT_SCENARIO
from moor_ros.tools.catastrophe_run import DEFAULT_RESOLUTION

DESCRIPTION = ('Trace where the principal equilibrium loses stability (static: I <-> II, '
               'dynamic: I <-> III) over two design parameters, for one or more water '
               "depths; write boundary CSVs, region shares and a PNG like the paper's "
               'Figure 4.')


def add_arguments(parser):
    """Add the options of `moor catastrophe`."""
    add_sweep(parser, f'{DEFAULT_SCENARIO}; all go on one chart', "the scenario's",
              resolution_text(DEFAULT_RESOLUTION), 'moor_catastrophe')
    parser.add_argument('--no-plot', action='store_true', help='skip the PNG')


def plane_options(args) -> dict:
    """Parse the plane options of `moor catastrophe`.

    Returns:
        The keyword arguments of :func:`moor_ros.tools.catastrophe_run.build_specs`.
    """
    nx, ny = parse_resolution(args.resolution, DEFAULT_RESOLUTION)
    x = parse_axis(args.x, '--x', nx)
    y = parse_axis(args.y, '--y', ny)
    if x.name == y.name:
        raise UsageError(f'--x and --y are both {x.name}: choose two parameters')
    depths = parse_depths(args.depths)
    given = overrides(args.set)
    for axis, option in ((x, '--x'), (y, '--y')):
        if axis.name in given:
            raise UsageError(f'--set {axis.name} conflicts with {option} {axis.name}')
    on_axis = 'water_depth' in (x.name, y.name)
    if depths is not None and (on_axis or 'water_depth' in given):
        raise UsageError('--depths cannot be combined with water_depth as an axis or in --set')
    return {'scenarios': scenario_names(args.scenario, (DEFAULT_SCENARIO,)), 'x': x, 'y': y,
            'depths': depths, 'overrides': given}


def main(args) -> int:
    """Run `moor catastrophe`; returns the exit status (130: interrupted, finished sets kept)."""
    from moor_ros.tools.catastrophe_run import build_specs, run_catastrophe, summary_text
    from moor_ros.tools.sweep import choose_cluster
    workers, scheduler = choose_cluster(args.workers, args.scheduler)
    specs = build_specs(**plane_options(args))
    run = run_catastrophe(specs, Path(args.out), workers, scheduler, plot=not args.no_plot,
                          force=args.force)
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

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Define `moor sensitivity`: the coefficient sensitivity study of the regions.

A sweep on Dask (the study: :mod:`moor_ros.tools.sensitivity`).
"""

import json
from pathlib import Path

from moor_ros.cli.arguments import (add_sweep, overrides, parse_axis, parse_depths,
                                    parse_resolution, resolution_text, scenario_names)
from moor_ros.model.errors import UsageError
from moor_ros.tools.sensitivity import DEFAULT_DEPTHS, DEFAULT_RESOLUTION, DEFAULT_SCENARIOS

DESCRIPTION = ('Vary, one at a time, every coefficient the linearised dynamics depends on to '
               'both ends of its published range, then all at their destabilising ends, on a '
               'coarse grid of two design parameters at several depths; report the smallest '
               'dynamic (Hopf) and static margins and the region shares, and how far a few '
               'knobs must go for a Hopf point. Writes sensitivity.csv and sensitivity.json.')


def add_arguments(parser):
    """Add the options of `moor sensitivity`."""
    add_sweep(parser, ','.join(DEFAULT_SCENARIOS), ','.join(f'{h:g}' for h in DEFAULT_DEPTHS),
              resolution_text(DEFAULT_RESOLUTION), 'moor_sensitivity')


def main(args) -> int:
    """Run `moor sensitivity`; returns the exit status (130: interrupted)."""
    from moor_ros.tools.sensitivity import run_sensitivity, sensitivity_text
    from moor_ros.tools.sweep import choose_cluster
    workers, scheduler = choose_cluster(args.workers, args.scheduler)
    nx, ny = parse_resolution(args.resolution, DEFAULT_RESOLUTION)
    x, y = parse_axis(args.x, '--x', nx), parse_axis(args.y, '--y', ny)
    depths = parse_depths(args.depths) or DEFAULT_DEPTHS
    if 'water_depth' in (x.name, y.name):
        raise UsageError('moor sensitivity runs at given depths: water_depth cannot be an axis')
    given = overrides(args.set)
    names = scenario_names(args.scenario, DEFAULT_SCENARIOS)
    doc = run_sensitivity(names, x, y, Path(args.out), workers, scheduler, depths=depths,
                          overrides=given, force=args.force)
    print(json.dumps(doc, indent=2, default=str) if args.json else sensitivity_text(doc))
    return 130 if doc['interrupted'] else 0

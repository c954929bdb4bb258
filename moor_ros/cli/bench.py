# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor bench`: the performance table (the harness: :mod:`moor_ros.bench`)."""

import json
import sys

DESCRIPTION = ("Measure, on this machine, the live monitor update against MoorPy's "
               're-equilibrate + stiffness, the simulation speed, the Figure 4 catastrophe '
               "sets, the recorder's throughput, how the monitor scales with system size and "
               "the demo's memory; medians after warm-up. Takes a few minutes (--quick: about "
               'a minute).')


def add_arguments(parser):
    """Add the options of `moor bench`."""
    parser.add_argument('--json', action='store_true', help='print results as JSON')
    parser.add_argument('--quick', action='store_true',
                        help='shorter runs and a coarse catastrophe grid (labelled as such)')


def main(args) -> int:
    """Run `moor bench`; returns the exit status (1: a step failed)."""
    from moor_ros.bench.harness import Progress
    from moor_ros.bench.run import KEYS, run_bench
    from moor_ros.bench.table import bench_text
    doc = run_bench(args.quick, Progress())
    print(json.dumps(doc, indent=2) if args.json else bench_text(doc))
    failed = [key for key in KEYS if isinstance(doc[key], dict) and 'error' in doc[key]]
    if failed:
        print(f'moor bench: failed steps: {", ".join(failed)}', file=sys.stderr)
        return 1
    return 0

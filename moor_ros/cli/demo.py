# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor demo`: simulator, stability monitor and recorder in one process, recorded to a bag."""

import json
import math
import sys

from moor_ros.cli.arguments import (add_common, check_seconds, equilibrium_start, overrides,
                                    scenario_system)
from moor_ros.model.errors import UsageError
from moor_ros.model.integrity.conditions import Condition

DESCRIPTION = ('Run the simulator, the stability monitor and the MCAP recorder in one process '
               '(loopback DDS) for DURATION simulated seconds, faster than real time, and '
               'print a summary of the recording.')


def add_arguments(parser):
    """Add the options of `moor demo`."""
    add_common(parser)
    parser.add_argument('--duration', type=float, default=600.0, help='simulated time [s]')
    parser.add_argument('--output', default='moor_run', help='bag directory to write')
    parser.add_argument('--time-scale', type=float, default=100.0,
                        help='simulated seconds per wall second (best effort)')
    parser.add_argument('--monitor-rate', type=float, default=5.0, metavar='HZ',
                        help='analyses of the monitor per simulated second (its update_rate '
                             'and integrity_rate); lower it for a large mooring at a high '
                             'time scale')
    parser.add_argument('--perturb', action='append', default=[], metavar='LABEL=VALUE',
                        help='initial perturbation of the equilibrium (default vessel.y=5)')
    parser.add_argument('--force', action='store_true', help='replace an existing bag')
    parser.add_argument('--field', action='store_true',
                        help='the simulator plays a real vessel: only noisy odometry, current '
                             'and fairlead tensions, the nominal scenario (no perturbation '
                             'unless --perturb)')
    parser.add_argument('--fail', action='append', default=[],
                        metavar=f'{Condition.SPEC_METAVAR}@SECONDS',
                        help=f'with --field: {Condition.SPEC_HELP} at that simulated time; '
                             f'repeatable')


def main(args) -> int:
    """Run `moor demo`; returns the exit status (1: the simulation stopped, 130: Ctrl-C)."""
    from moor_ros.tools.demo import run_demo
    from moor_ros.tools.demo_field import integrity_text, parse_failures
    from moor_ros.tools.report import summary_text
    check_seconds(args.duration, '--duration')
    if not (math.isfinite(args.time_scale) and 0.01 <= args.time_scale <= 1e5):
        raise UsageError(f'--time-scale {args.time_scale}: must lie in [0.01, 1e5]')
    if not (math.isfinite(args.monitor_rate) and 0.01 <= args.monitor_rate <= 100.0):
        raise UsageError(f'--monitor-rate {args.monitor_rate}: must lie in [0.01, 100] Hz')
    if args.fail and not args.field:
        raise UsageError('--fail needs --field (failures are injected into the field vessel)')
    changes = overrides(args.set)
    # bad input fails here, before any node starts or any file is written
    system = scenario_system(args)
    equilibrium_start(system, args.perturb)
    failures = parse_failures(args.fail, system.scenario, args.duration)
    perturb = args.perturb or ([] if args.field else ['vessel.y=5'])
    doc = run_demo(args.scenario, changes, args.duration, args.output, args.time_scale,
                   args.force, perturb, progress=None if args.json else sys.stderr,
                   field=args.field, failures=failures, monitor_rate=args.monitor_rate)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(f"moor demo: {args.scenario}, {doc.get('simulated_s', 0.0):.0f} s simulated in "
              f"{doc['wall_s']:.1f} s wall; bag {doc['bag']}")
        # the demo's integrity entry is its own (injected against identified), not the
        # recorded-bag summary that summary_text renders: each is printed by its own renderer
        print(summary_text({k: v for k, v in doc.items() if k != 'integrity'}))
        if 'integrity' in doc:
            print(integrity_text(doc['integrity']))
    if doc.get('failure'):
        print(f"moor demo: simulation stopped: {doc['failure']}", file=sys.stderr)
        return 1
    return 130 if doc.get('interrupted') else 0

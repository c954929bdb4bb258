# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor simulate`: a time-domain run from the equilibrium (plus a perturbation) to CSV."""

import json
import sys

from moor_ros.cli.arguments import (add_common, check_seconds, equilibrium_start, perturbation,
                                    scenario_system)

DESCRIPTION = ('Integrate the slow-motion dynamics from the equilibrium (plus a perturbation) '
               'and write the state over time.')


def add_arguments(parser):
    """Add the options of `moor simulate`."""
    add_common(parser)
    parser.add_argument('--duration', type=float, default=600.0, help='simulated time [s]')
    parser.add_argument('--interval', type=float, default=1.0, help='output interval [s]')
    parser.add_argument('--perturb', action='append', default=[], metavar='LABEL=VALUE',
                        help='add VALUE to a state entry at the start, e.g. vessel.y=2 or '
                             'vessel.psi=0.01 (labels as in the CSV header); repeatable')
    parser.add_argument('--start', choices=('equilibrium', 'initial'), default='equilibrium',
                        help='start from the equilibrium (default) or the initial pose with '
                             'buoys at their static positions')
    parser.add_argument('--output', default='moor_simulation.csv', help='CSV file to write')
    parser.add_argument('--force', action='store_true', help='overwrite an existing output')


def main(args) -> int:
    """Run `moor simulate`; returns the exit status (1: the integration stopped early)."""
    import numpy as np

    from moor_ros.model.equilibrium import default_start
    from moor_ros.model.integrate import simulate
    from moor_ros.tools.outputs import check_writable, write_csv
    check_seconds(args.duration, '--duration')
    check_seconds(args.interval, '--interval')
    check_writable(args.output, args.force)
    system = scenario_system(args)
    if args.start == 'equilibrium':
        start = equilibrium_start(system, args.perturb)
    else:
        start = default_start(system) + np.array(perturbation(system, args.perturb))
    result = simulate(system, start, args.duration, args.interval)
    write_csv(args.output, ['t'] + system.labels(),
              np.column_stack((result.times, result.states)), args.force)
    summary = {'success': result.success, 'message': result.message,
               'output': args.output, 'samples': int(len(result.times)),
               'simulated_s': float(result.times[-1]), 'steps': result.n_steps,
               'rhs_evaluations': result.n_rhs}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f'{args.output}: {summary["samples"]} samples over {summary["simulated_s"]:g} s '
              f'({result.message}; {result.n_steps} steps)')
    if not result.success:
        print(f'moor simulate: {result.message}', file=sys.stderr)
        return 1
    return 0

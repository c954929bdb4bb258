# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The `moor` command line: offline analysis of a spread mooring with subsurface buoys.

Every subcommand takes ``--scenario NAME|FILE`` and repeated ``--set key=value``; bad input ends
with exit status 2 and one line on stderr.
"""

import argparse
import json
import math
import sys

from moor_ros.model.conditions import SAFETY_FACTORS
from moor_ros.model.errors import ModelError, MoorError, UsageError
from moor_ros.model.scenario import CANONICAL, load, parse_override
from moor_ros.tools.arguments import add_common
from moor_ros.tools.bench import add_parser as add_bench_parser, cmd_bench
from moor_ros.tools.catastrophe_cli import add_parser as add_catastrophe_parser, cmd_catastrophe
from moor_ros.tools.field_eval_cli import add_parser as add_field_eval_parser, cmd_field_eval
from moor_ros.tools.outputs import OutputError


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line instead of exiting with a usage block."""

    def error(self, message):
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog='moor', description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='command', metavar='COMMAND', parser_class=_Parser)
    eq = sub.add_parser('equilibrium', help='principal equilibrium and its stability',
                        description='Find the principal equilibrium, its stability (region, '
                                    'margin, eigenvalues) and, in region II, the two mirror '
                                    'equilibria.')
    add_common(eq)
    eq.add_argument('--distances', action='store_true',
                    help='continue the equilibrium in each parameter, both ways, to the first '
                         'region change (distance to the stability boundary)')
    eq.add_argument('--parameters', default=','.join(CANONICAL), metavar='A,B,...',
                    help=f'parameters of --distances (default all: {", ".join(CANONICAL)})')
    eq.add_argument('--damaged', action='store_true',
                    help='also the one-line-damaged check: equilibrium, offset, line '
                         'utilisation and stability with each line failed and each buoy lost')
    eq.add_argument('--safety-factors', default=','.join(f'{f:g}' for f in SAFETY_FACTORS),
                    metavar='INTACT,DAMAGED',
                    help='factors on the breaking strength of --damaged; the allowed '
                         'utilisation is their inverse (default %(default)s)')
    sim = sub.add_parser('simulate', help='time-domain simulation to CSV',
                         description='Integrate the slow-motion dynamics from the equilibrium '
                                     '(plus a perturbation) and write the state over time.')
    add_common(sim)
    sim.add_argument('--duration', type=float, default=600.0, help='simulated time [s]')
    sim.add_argument('--interval', type=float, default=1.0, help='output interval [s]')
    sim.add_argument('--perturb', action='append', default=[], metavar='LABEL=VALUE',
                     help='add VALUE to a state entry at the start, e.g. vessel.y=2 or '
                          'vessel.psi=0.01 (labels as in the CSV header); repeatable')
    sim.add_argument('--start', choices=('equilibrium', 'initial'), default='equilibrium',
                     help='start from the equilibrium (default) or the initial pose with '
                          'buoys at their static positions')
    sim.add_argument('--output', default='moor_simulation.csv', help='CSV file to write')
    sim.add_argument('--force', action='store_true', help='overwrite an existing output')
    demo = sub.add_parser('demo', help='simulator + monitor + recorder, recorded to a bag',
                          description='Run the simulator, the stability monitor and the MCAP '
                                      'recorder in one process (loopback DDS) for DURATION '
                                      'simulated seconds, faster than real time, and print a '
                                      'summary of the recording.')
    add_common(demo)
    demo.add_argument('--duration', type=float, default=600.0, help='simulated time [s]')
    demo.add_argument('--output', default='moor_run', help='bag directory to write')
    demo.add_argument('--time-scale', type=float, default=100.0,
                      help='simulated seconds per wall second (best effort)')
    demo.add_argument('--perturb', action='append', default=[], metavar='LABEL=VALUE',
                      help='initial perturbation of the equilibrium (default vessel.y=5)')
    demo.add_argument('--force', action='store_true', help='replace an existing bag')
    demo.add_argument('--field', action='store_true',
                      help='the simulator plays a real vessel: only noisy odometry, current '
                           'and fairlead tensions, the nominal scenario (no perturbation '
                           'unless --perturb)')
    demo.add_argument('--fail', action='append', default=[], metavar='[buoy:]LINE@SECONDS',
                      help='with --field: break LINE (buoy:LINE: detach its buoys) at that '
                           'simulated time; repeatable')
    report = sub.add_parser('report', help='plots and summary of a recorded bag',
                            description='Read a recorded bag (rosbag2 directory with MCAP) and '
                                        'write PNG plots and a summary.')
    report.add_argument('bag', help='bag directory')
    report.add_argument('--output', help='folder for the plots (default BAG/report)')
    report.add_argument('--json', action='store_true', help='print the summary as JSON')
    report.add_argument('--force', action='store_true', help='replace an earlier report')
    add_catastrophe_parser(sub)
    add_bench_parser(sub)
    add_field_eval_parser(sub)
    return parser


def _overrides(items):
    return dict(parse_override(item) for item in items)


def _system(args):
    from moor_ros.model.system import MooringSystem
    return MooringSystem(load(args.scenario, _overrides(args.set)))


def parse_safety_factors(text) -> tuple:
    """``1.67,1.25`` to (intact, damaged) factors on the breaking strength, each >= 1."""
    items = text.split(',')
    if len(items) != 2:
        raise UsageError(f'--safety-factors {text!r}: expected INTACT,DAMAGED, e.g. '
                         f'{",".join(f"{f:g}" for f in SAFETY_FACTORS)}')
    factors = []
    for item in items:
        try:
            value = float(item)
        except ValueError:
            raise UsageError(f'--safety-factors {text!r}: {item.strip()!r} is not a '
                             f'number') from None
        if not (math.isfinite(value) and value >= 1.0):
            raise UsageError(f'--safety-factors {text!r}: each factor must be a finite number '
                             f'>= 1')
        factors.append(value)
    return tuple(factors)


def cmd_equilibrium(args) -> int:
    from moor_ros.model.conditions import analyse_conditions
    from moor_ros.model.distances import check_parameters, distances
    from moor_ros.model.equilibrium import find_equilibrium, mirror_equilibria
    from moor_ros.tools.results import condition_dict, damaged_text, distance_dict
    from moor_ros.tools.results import equilibrium_dict, equilibrium_text
    names = check_parameters(p.strip() for p in args.parameters.split(',') if p.strip())
    factors = parse_safety_factors(args.safety_factors)
    system = _system(args)
    eq = find_equilibrium(system)
    mirrors = mirror_equilibria(system, eq) if eq.converged else []
    doc = equilibrium_dict(system, eq, mirrors)
    if args.distances:
        doc['distances'] = ([distance_dict(d) for d in distances(system, eq, names)]
                            if eq.converged else [])
    if args.damaged:
        doc['safety_factors'] = {'intact': factors[0], 'damaged': factors[1]}
        doc['damaged'] = [condition_dict(r) for r in
                          analyse_conditions(system.scenario, safety_factors=factors)]
    text = None if args.json else equilibrium_text(doc)
    if args.damaged and not args.json:
        text += '\n' + damaged_text(doc['damaged'], factors)
    print(json.dumps(doc, indent=2) if args.json else text)
    if not eq.converged:
        print(f'moor equilibrium: no equilibrium found: {eq.message}', file=sys.stderr)
        return 1
    return 0


def _perturbation(system, items):
    labels = system.labels()
    delta = [0.0] * len(labels)
    for item in items:
        key, sep, value = item.partition('=')
        if not sep or key.strip() not in labels:
            raise UsageError(f'--perturb {item!r}: expected LABEL=VALUE with LABEL one of '
                             f'{", ".join(labels[:6])}, ... (see the CSV header)')
        try:
            number = float(value)
        except ValueError:
            raise UsageError(f'--perturb {item!r}: {value!r} is not a number') from None
        if not math.isfinite(number):
            raise UsageError(f'--perturb {item!r}: must be finite')
        delta[labels.index(key.strip())] += number
    return delta


def _equilibrium_start(system, perturbation):
    """Return the principal equilibrium plus the ``--perturb`` offsets; ModelError if none."""
    import numpy as np

    from moor_ros.model.equilibrium import find_equilibrium
    delta = np.array(_perturbation(system, perturbation))
    eq = find_equilibrium(system)
    if not eq.converged:
        raise ModelError(f'no equilibrium to start from: {eq.message}')
    return eq.state + delta


def cmd_simulate(args) -> int:
    import numpy as np

    from moor_ros.model.equilibrium import default_start
    from moor_ros.model.integrate import simulate
    from moor_ros.tools.outputs import check_writable, write_csv
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f'--duration {args.duration}: must be a positive number of seconds')
    if not (math.isfinite(args.interval) and args.interval > 0):
        raise UsageError(f'--interval {args.interval}: must be a positive number of seconds')
    check_writable(args.output, args.force)
    system = _system(args)
    if args.start == 'equilibrium':
        start = _equilibrium_start(system, args.perturb)
    else:
        start = default_start(system) + np.array(_perturbation(system, args.perturb))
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
        print(f"{args.output}: {summary['samples']} samples over {summary['simulated_s']:g} s "
              f'({result.message}; {result.n_steps} steps)')
    if not result.success:
        print(f'moor simulate: {result.message}', file=sys.stderr)
        return 1
    return 0


def cmd_demo(args) -> int:
    from moor_ros.tools.demo import run_demo
    from moor_ros.tools.demo_field import integrity_text, parse_failures
    from moor_ros.tools.report import summary_text
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f'--duration {args.duration}: must be a positive number of seconds')
    if not (math.isfinite(args.time_scale) and 0.01 <= args.time_scale <= 1e5):
        raise UsageError(f'--time-scale {args.time_scale}: must lie in [0.01, 1e5]')
    if args.fail and not args.field:
        raise UsageError('--fail needs --field (failures are injected into the field vessel)')
    overrides = _overrides(args.set)
    # bad input fails here, before any node starts or any file is written
    system = _system(args)
    _equilibrium_start(system, args.perturb)
    failures = parse_failures(args.fail, system.scenario, args.duration)
    perturbation = args.perturb or ([] if args.field else ['vessel.y=5'])
    doc = run_demo(args.scenario, overrides, args.duration, args.output, args.time_scale,
                   args.force, perturbation, progress=None if args.json else sys.stderr,
                   field=args.field, failures=failures)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(f"moor demo: {args.scenario}, {doc.get('simulated_s', 0.0):.0f} s simulated in "
              f"{doc['wall_s']:.1f} s wall; bag {doc['bag']}")
        print(summary_text(doc))
        if 'integrity' in doc:
            print(integrity_text(doc['integrity']))
    if doc.get('failure'):
        print(f"moor demo: simulation stopped: {doc['failure']}", file=sys.stderr)
        return 1
    return 130 if doc.get('interrupted') else 0


def cmd_report(args) -> int:
    from pathlib import Path

    from moor_ros.tools.report import check_outputs, plot, read_run, summary, write_summary
    from moor_ros.tools.report import summary_text
    run = read_run(args.bag)
    folder = Path(args.output) if args.output else Path(args.bag) / 'report'
    if folder.exists() and not folder.is_dir():
        raise OutputError(f'{folder} exists and is not a folder')
    check_outputs(folder, args.force)
    doc = summary(run)
    doc['plots'] = [str(p) for p in plot(run, folder, args.force)]
    doc['summary'] = str(write_summary(folder, doc, args.force))
    print(json.dumps(doc, indent=2) if args.json else
          summary_text(doc) + '\nplots: ' + ', '.join(doc['plots']))
    return 0


def cmd_sweep(args) -> int:
    """`moor catastrophe`, or with ``--sensitivity`` the coefficient study on the same sweep."""
    if args.sensitivity:
        from moor_ros.tools.sensitivity import cmd_sensitivity
        from moor_ros.tools.sweep import choose_cluster
        return cmd_sensitivity(args, *choose_cluster(args.workers, args.scheduler))
    return cmd_catastrophe(args)


COMMANDS = {'equilibrium': cmd_equilibrium, 'simulate': cmd_simulate, 'demo': cmd_demo,
            'report': cmd_report, 'catastrophe': cmd_sweep, 'bench': cmd_bench,
            'field-eval': cmd_field_eval}


def main(argv=None) -> int:
    """Entry point of `moor`; returns the exit status."""
    parser = build_parser()
    name = 'moor'
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        name = f'moor {args.command}'
        return COMMANDS[args.command](args)
    except MoorError as err:  # every expected error: bad input, unreadable bag, output
        print(f'{name}: error: {_one_line(err)}', file=sys.stderr)
        return 2
    except OSError as err:  # a path of the user's that cannot be read or written
        where = f': {err.filename}' if err.filename else ''
        print(f'{name}: error: {err.strerror or _one_line(err)}{where}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'{name}: interrupted', file=sys.stderr)
        return 130


def _one_line(err) -> str:
    return ' '.join(str(err).split())


if __name__ == '__main__':
    sys.exit(main())

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor equilibrium`: the principal equilibrium, its stability and the optional checks."""

import json
import math
import sys

from moor_ros.cli.arguments import add_common, add_hold_vessel, parse_pose, scenario_system
from moor_ros.model.errors import UsageError
from moor_ros.model.integrity.conditions import SAFETY_FACTORS
from moor_ros.model.scenario import CANONICAL

DESCRIPTION = ('Find the principal equilibrium, its stability (region, margin, eigenvalues) '
               'and, in region II, the two mirror equilibria.')


def add_arguments(parser):
    """Add the options of `moor equilibrium`."""
    add_common(parser)
    parser.add_argument('--distances', action='store_true',
                        help='continue the equilibrium in each parameter, both ways, to the '
                             'first region change (distance to the stability boundary)')
    parser.add_argument('--parameters', default=','.join(CANONICAL), metavar='A,B,...',
                        help=f'parameters of --distances (default all: '
                             f'{", ".join(CANONICAL)})')
    parser.add_argument('--damaged', action='store_true',
                        help='also the one-line-damaged check: equilibrium, offset, line '
                             'utilisation and stability with each line failed and each buoy '
                             'lost')
    parser.add_argument('--safety-factors', default=','.join(f'{f:g}' for f in SAFETY_FACTORS),
                        metavar='INTACT,DAMAGED',
                        help='factors on the breaking strength of --damaged; the allowed '
                             'utilisation is their inverse (default %(default)s)')
    add_hold_vessel(parser, 'instead: hold the vessel at X,Y [m] and YAW [deg] (default: the '
                            'initial pose) and solve every line and free point at rest, '
                            'without current (as MoorPy and MoorDyn compare line statics)')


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


def main(args) -> int:
    """Run `moor equilibrium`; returns the exit status (1: no equilibrium found)."""
    from moor_ros.model.integrity.conditions import analyse_conditions
    from moor_ros.model.catastrophe.distances import check_parameters, distances
    from moor_ros.model.checks import run_checks
    from moor_ros.model.equilibrium import find_equilibrium, mirror_equilibria
    from moor_ros.tools.results import condition_dict, damaged_text, distance_dict
    from moor_ros.tools.results import equilibrium_dict, equilibrium_text
    names = check_parameters(p.strip() for p in args.parameters.split(',') if p.strip())
    factors = parse_safety_factors(args.safety_factors)
    if args.hold_vessel is not None:
        return held_main(args)
    system = scenario_system(args)
    eq = find_equilibrium(system)
    mirrors = mirror_equilibria(system, eq) if eq.converged else []
    doc = equilibrium_dict(system, eq, mirrors)
    doc['checks'] = [c.as_dict() for c in run_checks(
        system.scenario, system, eq.state if eq.converged else None, 1.0 / factors[0])]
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


def held_main(args) -> int:
    """Run `moor equilibrium --hold-vessel`; returns the exit status (1: a line unsolved)."""
    from moor_ros.cli.arguments import overrides
    from moor_ros.model.scenario import load
    from moor_ros.tools.held import held_lines, held_text
    if args.distances or args.damaged:
        raise UsageError('--hold-vessel: not with --distances or --damaged')
    doc = held_lines(load(args.scenario, overrides(args.set)), parse_pose(args.hold_vessel))
    print(json.dumps(doc, indent=2) if args.json else held_text(doc))
    if not doc['converged']:
        print(f"moor equilibrium: {doc['message']}", file=sys.stderr)
        return 1
    return 0

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The corner of the design square: what gives the forward suspended segment its sag point.

``python -m moor_ros.tools.corner_study [--depths 750,800] [--at 5,600]`` prints, for each
candidate explanation of why our forward suspended segment has no sag point at small D_B and
short l_w2 in deep water, the sag s* (arc length from the buoy down to the segment's lowest
point; < 0: none, the lowest point lies that far beyond the buoy) of a forward and an aft line
and the stability, for ``paper-g2`` and ``paper-g2-published`` (docs/validation.md §7).
The candidates scale a scenario number (a study, like `moor sensitivity`; the numbers
themselves stay in the scenario files).
"""

import argparse
import copy
import sys

from moor_ros.model import scenario
from moor_ros.model.diagnostics import participation
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.errors import ModelError
from moor_ros.model.stability import unstable_counts
from moor_ros.model.system import MooringSystem
import numpy as np


def _scale_buoy_weight(factor):
    def edit(raw):
        for line in raw['lines']:
            for buoy in line['buoys'] + (line['anchor'].get('reference_buoys') or []):
                buoy['weight_per_diameter_squared'] *= factor
    return edit


def _scale_chain_weight(factor):
    def edit(raw):
        for chain in raw['chains'].values():
            chain['weight'] *= factor
    return edit


def _static_line_drag(raw):
    if isinstance(raw['drag']['lines'], dict):
        raw['drag']['lines']['static_load'] = True
    else:
        raw['drag']['lines'] = 'current'


CANDIDATES = (
    ('baseline', None),
    ('buoy weight x 0.5', _scale_buoy_weight(0.5)),
    ('buoy weight x 2', _scale_buoy_weight(2.0)),
    ('chain weight x 0.85', _scale_chain_weight(0.85)),
    ('chain weight x 1.15', _scale_chain_weight(1.15)),
    ('anchors placed at this design', 'replace'),
    ('static current drag on the lines', _static_line_drag),
)
"""(label, edit of the raw scenario, or 'replace': anchors by the pretension at the point)."""


def corner_raw(name, depth, diameter, length, edit=None):
    """Return the raw scenario at a design point, with one candidate applied."""
    raw = scenario.load_raw(name)
    if edit == 'replace':  # the pretension rule applied at this design point itself
        raw = scenario.apply_overrides(raw, {'water_depth': depth})
        for line in raw['lines']:
            line['buoys'][0]['diameter'] = diameter
            line['buoys'][0]['distance_from_fairlead'] = length
        return raw
    raw = scenario.apply_overrides(raw, {'water_depth': depth, 'buoy_diameter': diameter,
                                         'suspended_length': length})
    if edit is not None:
        raw = copy.deepcopy(raw)
        edit(raw)
    return raw


def measure(raw):
    """Measure a design point at the principal equilibrium.

    Returns (s* forward [m], s* aft [m], region, unstable pairs, Re of the forward buoys' least
    stable oscillation [1/s]).
    """
    system = MooringSystem(scenario.parse(raw))
    eq = find_equilibrium(system)
    if not eq.converged:
        raise ModelError(f'no equilibrium: {eq.message}')
    sols, _ = system.solve_lines(eq.state)
    weight = system.lines[0].chain.weight
    sag = [-sol.segments[-1].vertical_a / weight for sol in sols]
    values, vectors = np.linalg.eig(eq.stability.jacobian)
    forward = [values[k].real for k in range(len(values)) if values[k].imag > 0.05
               and sum(participation(system, vectors[:, k]).buoys[:2]) > 0.5]
    return (sag[0], sag[-1], eq.stability.region, unstable_counts(eq.stability.eigenvalues)[1],
            max(forward) if forward else float('nan'))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog='corner_study', description=__doc__.split('\n')[0])
    p.add_argument('--depths', default='750,800', help='water depths [m] (default 750,800)')
    p.add_argument('--at', default='5,600', help='D_B [m],l_w2 [m] (default 5,600)')
    args = p.parse_args(argv)
    try:
        depths = [float(v) for v in args.depths.split(',')]
        diameter, length = (float(v) for v in args.at.split(','))
    except ValueError:
        print(f'corner_study: error: --depths {args.depths!r} / --at {args.at!r}: '
              f'comma-separated numbers expected', file=sys.stderr)
        return 2
    print(f'{"candidate":34} {"h":>5} | paper-g2: s* fwd / aft [m], region | '
          f'paper-g2-published: s* fwd / aft, region (pairs), forward Re [1/s]')
    try:
        for label, edit in CANDIDATES:
            for depth in depths:
                a = measure(corner_raw('paper-g2', depth, diameter, length, edit))
                b = measure(corner_raw('paper-g2-published', depth, diameter, length, edit))
                print(f'{label:34} {depth:5g} | {a[0]:+7.1f} / {a[1]:+7.1f}, {a[2]:3} | '
                      f'{b[0]:+7.1f} / {b[1]:+7.1f}, {b[2]} ({b[3]}), {b[4]:+.4f}')
    except ModelError as err:
        print(f'corner_study: error: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The corner of the design square: what gives the forward suspended segment its sag point.

For each candidate explanation of why our forward suspended segment has no sag point at small
D_B and short l_w2 in deep water, :func:`corner_rows` measures the sag s* (arc length from the
buoy down to the segment's lowest point; < 0: none, the lowest point lies that far beyond the
buoy) of a forward and an aft line and the stability, for ``paper-g2`` and
``paper-g2-published`` (docs/validation.md §7; the command line: `moor corner-study`). The
candidates scale a scenario number (a study, like `moor sensitivity`; the numbers themselves
stay in the scenario files).
"""

import copy
from dataclasses import dataclass

from moor_ros.model import scenario
from moor_ros.model.diagnostics import participation
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.errors import ModelError
from moor_ros.model.stability import unstable_counts
from moor_ros.model.system import MooringSystem
import numpy as np

SCENARIOS = ('paper-g2', 'paper-g2-published')
"""The two scenarios of every row: our drag formulation and the paper's."""
DEFAULT_DEPTHS = (750.0, 800.0)
"""The water depths [m] of the study."""
DEFAULT_AT = (5.0, 600.0)
"""The design point: D_B [m], l_w2 [m]."""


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


@dataclass(frozen=True)
class CornerPoint:
    """A design point of one scenario at its principal equilibrium.

    Attributes:
        sag_forward: s* of the first (forward) line [m]; < 0: no sag point.
        sag_aft: s* of the last (aft) line [m].
        region: the stability region ('I', 'II' or 'III').
        unstable_pairs: how many complex pairs are unstable.
        forward_real: Re of the forward buoys' least stable oscillation [1/s] (NaN: none).
    """

    sag_forward: float
    sag_aft: float
    region: str
    unstable_pairs: int
    forward_real: float


@dataclass(frozen=True)
class CornerRow:
    """One candidate at one depth: a :class:`CornerPoint` per scenario of :data:`SCENARIOS`.

    Attributes:
        candidate: the label of the candidate (see :data:`CANDIDATES`).
        depth: the water depth [m].
        points: the points, in the order of :data:`SCENARIOS`.
    """

    candidate: str
    depth: float
    points: tuple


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


def measure(raw) -> CornerPoint:
    """Measure a design point at the principal equilibrium (ModelError if there is none)."""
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
    return CornerPoint(sag[0], sag[-1], eq.stability.region,
                       unstable_counts(eq.stability.eigenvalues)[1],
                       max(forward) if forward else float('nan'))


def corner_rows(depths=DEFAULT_DEPTHS, diameter=DEFAULT_AT[0], length=DEFAULT_AT[1]):
    """Yield a :class:`CornerRow` per candidate and depth, each as soon as it is measured.

    Args:
        depths: the water depths [m].
        diameter: D_B of the design point [m].
        length: l_w2 of the design point [m].

    Raises:
        ModelError: a scenario has no equilibrium at the point (or refuses the point).
    """
    for label, edit in CANDIDATES:
        for depth in depths:
            yield CornerRow(label, depth, tuple(
                measure(corner_raw(name, depth, diameter, length, edit)) for name in SCENARIOS))

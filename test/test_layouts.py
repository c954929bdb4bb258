# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The named layouts of the tuples that cross module boundaries on the fast path.

A catenary solution (catenary -> system) and a segment's drag input (system -> drag).
"""

from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.lines.catenary import make_solution, segment_raw, SegmentRaw
from moor_ros.model.lines.drag.morison import DragSegment, GeometricDragSegment
from moor_ros.model.scenario import load
from moor_ros.model.system import MooringSystem, Segment
import pytest

pytestmark = pytest.mark.model


def test_a_segment_solution_is_laid_out_as_segment_raw():
    # a chain of 100 N/m, 700 m long, from the seabed to a point 300 m up and 600 m away
    raw = SegmentRaw(*segment_raw(0.0, 0.0, -500.0, 600.0, 0.0, -200.0, 700.0, 100.0, -500.0,
                                  0.0))
    sol = make_solution(raw)
    assert raw.regime == sol.regime
    assert raw.horizontal_tension == sol.horizontal_tension > 0.0
    assert (raw.vertical_a, raw.vertical_b) == (sol.vertical_a, sol.vertical_b)
    assert (raw.ex, raw.ey) == sol.direction == (1.0, 0.0)
    assert raw.span == pytest.approx(600.0, rel=1e-15)
    # vertical balance of the whole chain: V_b - V_a is the weight of the suspended part
    assert raw.vertical_b - raw.vertical_a == pytest.approx(
        100.0 * (700.0 - raw.grounded_length), rel=1e-9)


@pytest.mark.parametrize('scenario, layout', [('paper-g2', DragSegment),
                                              ('paper-g2-published', GeometricDragSegment)])
def test_the_drag_inputs_are_laid_out_as_named(scenario, layout):
    system = MooringSystem(load(scenario))
    state = find_equilibrium(system).state
    assert all(isinstance(seg, Segment) for seg in system._segments)
    xl = state.tolist()
    solved = system._solve_segments(xl)
    fair_velocity, _ = system._velocities(xl)
    for k, seg in enumerate(system._segments):
        item = layout(*system._drag_input(k, solved.raw[k], xl, fair_velocity))
        sol = SegmentRaw(*solved.raw[k])
        assert item.h == sol.horizontal_tension and item.v_b == sol.vertical_b
        assert item.length == seg.length and item.weight == seg.weight
        assert item.kn == pytest.approx(0.5 * system.rho * seg.chain.cd_normal
                                        * seg.chain.diameter, rel=1e-15)
        if layout is GeometricDragSegment:
            assert item.span == sol.span and item.seabed_z == system.seabed_z

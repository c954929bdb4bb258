# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Per-line quantities of the paper: depths h1, h2A, h2B and the tensions (docs/model.md §2)."""

from dataclasses import dataclass
import math

from moor_ros.model.lines import piecewise
from moor_ros.model.lines.catenary import SegmentSolution
from moor_ros.model.lines.line import Line, LineSolution, segment_raw_of


@dataclass(frozen=True)
class LineReport:
    """The paper's description of one line at a state.

    For a line with buoys, AC is the segment from the anchor and SC the segment ending at the
    fairlead; the depths refer to SC's buoy (the one nearest the fairlead). A plain line has no
    buoy depths (None).

    Attributes:
        name: line name.
        h1: height of the buoy's lower point above the seabed [m].
        h2A: height of that point above SC's lowest point [m].
        h2B: height of the fairlead above SC's lowest point [m].
        tension_fairlead: tension at the fairlead [N].
        tension_anchor: tension at the anchor [N].
        horizontal_tension_ac: horizontal tension of AC [N].
        horizontal_tension_sc: horizontal tension of SC [N].
    """

    name: str
    h1: float
    h2A: float
    h2B: float
    tension_fairlead: float
    tension_anchor: float
    horizontal_tension_ac: float
    horizontal_tension_sc: float


def _rise_above_vertex(seg: SegmentSolution, vertical: float, weight: float, ea: float):
    """Height [m] of an end with vertical tension V above the vertex (V = 0) of its catenary."""
    h = seg.horizontal_tension
    stretch = 0.0 if math.isinf(ea) else vertical * vertical / (2.0 * weight * ea)
    if h == 0.0:
        return abs(vertical) / weight + stretch
    return h / weight * (math.sqrt(1.0 + (vertical / h) ** 2) - 1.0) + stretch


def line_report(line: Line, sol: LineSolution, seabed_z: float) -> LineReport:
    """Build the :class:`LineReport` of one solved line."""
    ac, sc = sol.segments[0], sol.segments[-1]
    h1 = h2a = h2b = None
    pieces = sol.segment_pieces(len(sol.segments) - 1)
    if line.buoys and pieces is not None:  # SC of several pieces: its lowest point walked
        h1 = float(sol.nodes[-2][2] - seabed_z)
        lowest = piecewise.lowest_height(segment_raw_of(sc), pieces.rows(), pieces.loads,
                                         float(sol.nodes[-2][2]), seabed_z)
        h2a = float(sol.nodes[-2][2] - lowest)
        h2b = float(sol.nodes[-1][2] - lowest)
    elif line.buoys:
        w, ea = line.chain.weight, line.chain.axial_stiffness
        h1 = float(sol.nodes[-2][2] - seabed_z)
        if sc.regime != 'free' or sc.vertical_a < 0.0:  # SC sags below the buoy
            h2a = _rise_above_vertex(sc, sc.vertical_a, w, ea)
            h2b = _rise_above_vertex(sc, sc.vertical_b, w, ea)
        else:  # monotone from the buoy: its lowest point is the buoy itself
            h2a = 0.0
            h2b = float(sol.nodes[-1][2] - sol.nodes[-2][2])
    return LineReport(name=line.name, h1=h1, h2A=h2a, h2B=h2b,
                      tension_fairlead=sc.tension_b, tension_anchor=ac.tension_a,
                      horizontal_tension_ac=ac.horizontal_tension,
                      horizontal_tension_sc=sc.horizontal_tension)

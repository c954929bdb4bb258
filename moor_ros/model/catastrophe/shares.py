# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The share of a catastrophe plane in each region, from the grid and the located boundaries.

Used by :mod:`moor_ros.model.catastrophe.plan` to assemble a set.
"""

from moor_ros.model.catastrophe.plane import PlaneSpec
import numpy as np


def _region_of(flags, fallback):
    static, dynamic = flags
    if static and dynamic:
        return fallback if fallback in ('II', 'III') else 'II'
    return 'II' if static else ('III' if dynamic else 'I')


def _row_cuts(j, t, seeds, curves):
    """Boundary crossings (position, kind) of grid row j at scaled height t."""
    cuts = [(p.s, p.kind) for p in seeds
            if p.edge is not None and p.edge[0][1] == j and p.edge[1][1] == j]
    for curve in curves:
        pts = curve.scaled
        for k in range(len(pts) - 1):
            (s0, t0), (s1, t1) = pts[k], pts[k + 1]
            if (t0 - t) * (t1 - t) > 0.0 or t0 == t1:
                continue
            s_cut = s0 + (t - t0) / (t1 - t0) * (s1 - s0)
            if all(abs(s_cut - c) > 0.01 or kind != curve.kind for c, kind in cuts):
                cuts.append((s_cut, curve.kind))
    return cuts


def fractions(spec: PlaneSpec, grid, seeds, curves) -> dict:
    """Share of the plane in each region.

    Every grid row is cut at its boundary crossings (the located seeds and the traced curves'
    intersections with the row) and halfway between neighbouring nodes; a piece holding a node
    takes the node's region, a piece without one takes its left neighbour's, with the flag of
    the crossing's kind toggled when a crossing separates them. A node without an equilibrium
    gives its pieces the region ``'none'`` (:data:`.plane.NO_REGION`), and so do the pieces
    after it up to the next node. The row lengths are integrated over y by the trapezoidal
    rule.
    """
    xs, ys = spec.x.grid(), spec.y.grid()
    weights = np.full(len(ys), 1.0)
    weights[[0, -1]] = 0.5
    weights /= weights.sum()
    totals = {'I': 0.0, 'II': 0.0, 'III': 0.0}
    middles = [(0.5 * (xs[i] + xs[i + 1]), None) for i in range(len(xs) - 1)]
    for j, t in enumerate(ys):
        cuts = sorted(_row_cuts(j, t, seeds, curves) + middles)
        ends = [(0.0, None)] + cuts + [(1.0, None)]
        flags, region = None, None
        for k in range(len(ends) - 1):
            lo, hi = ends[k][0], ends[k + 1][0]
            inside = [i for i, x in enumerate(xs) if lo - 1e-12 <= x <= hi + 1e-12]
            if inside:
                node = grid[j][min(inside, key=lambda i: abs(xs[i] - 0.5 * (lo + hi)))]
                region = node.region
                flags = ((node.unstable_real > 0, node.unstable_pairs > 0) if node.converged
                         else None)  # no equilibrium: the piece keeps the node's region
            elif flags is not None and ends[k][1] is not None:
                kind = ends[k][1]
                flags = (not flags[0], flags[1]) if kind == 'static' else (flags[0],
                                                                           not flags[1])
                region = _region_of(flags, region)
            if region is not None:
                totals[region] = totals.get(region, 0.0) + weights[j] * (hi - lo)
    return {key: float(value) for key, value in totals.items()
            if key in ('I', 'II', 'III') or value > 0.0}

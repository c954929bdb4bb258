# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""A line as the scenario gives it (sections, buoys, clumps) cut into the model's segments.

The nodes of a line are its anchor, its buoys and its fairlead: the buoys are free bodies of
the system (their positions are states). Between two nodes a segment runs; the section
boundaries and clumps inside it cut it into pieces (:class:`.line.SegmentPieces`), solved
as one piecewise catenary. Every attachment is numbered from the anchor: ``line1.buoy1`` is
the buoy nearest the anchor, ``line5.clump1`` the clump nearest the anchor, ``line1.joint1``
the first change of line type from the anchor.
"""

from moor_ros.model.lines.line import SegmentPieces


def compose(name, sections, buoys, buoy_distances, clumps=(), clump_distances=()):
    """Return (segment lengths, buoys, pieces) of a line, all ordered from the anchor.

    Args:
        name: the line's name, for the point labels.
        sections: ((line type, length [m]), ...) from the anchor to the fairlead.
        buoys: the buoys, nearest to the fairlead first.
        buoy_distances: their distances from the fairlead [m], increasing.
        clumps: the clump weights (:class:`.line.Clump`), nearest to the fairlead first.
        clump_distances: their distances from the fairlead [m], increasing.

    Returns:
        ``pieces`` is None when the line is one section without clumps (every segment one
        uniform piece), else one entry per segment: None or a :class:`.line.SegmentPieces`.
    """
    length = sum(ell for _, ell in sections)
    if len(sections) == 1:
        length = sections[0][1]
    # distances from the fairlead, as the scenario gives the buoys (the same arithmetic as
    # for a line of one section, so such lines keep their exact segment lengths)
    cuts = [length] + list(reversed(buoy_distances)) + [0.0]
    lengths = tuple(cuts[k] - cuts[k + 1] for k in range(len(cuts) - 1))
    ordered = tuple(reversed(buoys))
    if len(sections) == 1 and not clumps:
        return lengths, ordered, None
    # the section boundaries, from the fairlead: the top of section k (from the anchor)
    tops, below = [], 0.0
    for _, ell in sections[:-1]:
        below += ell
        tops.append(length - below)
    joints = [(d, 0.0, f'{name}.joint{k + 1}') for k, d in enumerate(tops)]
    count = len(clumps)
    weights = [(d, clump.weight, f'{name}.clump{count - i}')
               for i, (clump, d) in enumerate(zip(clumps, clump_distances))]
    inner = {}
    for d, load, label in joints + weights:  # a clump on a boundary: one point
        if d in inner:
            inner[d] = (inner[d][0] + load, label if load > 0.0 else inner[d][1])
        else:
            inner[d] = (load, label)
    pieces = []
    for k in range(len(lengths)):
        top, bottom = cuts[k + 1], cuts[k]  # distances from the fairlead, bottom > top
        points = sorted((d for d in inner if top < d < bottom), reverse=True)
        if not points:
            pieces.append(None if _one_type(sections, length, top, bottom) else
                          SegmentPieces((_type_at(sections, length, 0.5 * (top + bottom)),),
                                        (lengths[k],), (), ()))
            continue
        ends = [bottom] + points + [top]
        types = tuple(_type_at(sections, length, 0.5 * (ends[i] + ends[i + 1]))
                      for i in range(len(ends) - 1))
        piece_lengths = tuple(ends[i] - ends[i + 1] for i in range(len(ends) - 1))
        pieces.append(SegmentPieces(types, piece_lengths, tuple(inner[d][0] for d in points),
                                    tuple(inner[d][1] for d in points)))
    if all(p is None for p in pieces) and all(t is sections[0][0] for t, _ in sections):
        return lengths, ordered, None
    return lengths, ordered, tuple(pieces)


def _type_at(sections, length, distance):
    """Return the line type at a distance from the fairlead [m]."""
    position = length - distance  # from the anchor
    below = 0.0
    for kind, ell in sections:
        below += ell
        if position < below:
            return kind
    return sections[-1][0]


def _one_type(sections, length, top, bottom):
    """Whether one section covers the stretch and it is the line's anchor-side type."""
    return len(sections) == 1

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The plain line-drag formulations: ``off``, ``current`` and ``motion`` (docs/model.md §3).

Each is one class under the contract of :class:`~moor_ros.model.lines.drag.base.LineDrag`,
registered in :data:`moor_ros.model.lines.drag.registry.FORMULATIONS`; ``current`` and
``motion`` are the Morison kernel of :mod:`moor_ros.model.lines.drag.morison`, rows in the
packed layout.
"""

from moor_ros.model.lines.drag.base import FORCES_WIDTH, LineDrag, PACKED_WIDTH
from moor_ros.model.lines.drag.morison import segments_drag_rows


class NoLineDrag(LineDrag):
    """``off``: the lines carry no drag."""

    name = 'off'

    def active(self, static: bool) -> bool:
        return False

    def rows(self, inputs, current, derivative=True):
        return [[0.0] * (PACKED_WIDTH if derivative else FORCES_WIDTH) for _ in inputs]


class CurrentDrag(LineDrag):
    """``current``: Morison drag from the full water velocity relative to the line.

    Linear lumping onto the segment's ends.
    """

    name = 'current'

    def rows(self, inputs, current, derivative=True):
        return segments_drag_rows(inputs, current, False, derivative)


class MotionDrag(LineDrag):
    """``motion``: F(U_c - v) - F(U_c), the damping of motion without the static load.

    The default of the ``paper-*`` scenarios.
    """

    name = 'motion'
    moves_only = True

    def rows(self, inputs, current, derivative=True):
        return segments_drag_rows(inputs, current, True, derivative)

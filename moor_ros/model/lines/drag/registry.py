# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Line-drag formulations: a small contract, registered by name (docs/model.md §3, §10).

A formulation turns the static shape of every chain segment and the velocities of its two ends
into the drag lumped onto those ends, and the derivatives of that drag with respect to the end
velocities. :class:`~moor_ros.model.system.MooringSystem` asks only this contract; the scenario
names the formulation (``drag.lines``), as scipy's ``solve_ivp`` names its ``OdeSolver`` in
``METHODS``.

Registered formulations (:data:`FORMULATIONS`):

- ``off``: no line drag;
- ``current``: Morison drag from the full water velocity relative to the line (docs/model.md §3);
- ``motion``: only the change of that drag the line's motion makes (docs/model.md §3, the
  default of the ``paper-*`` scenarios);
- ``published``: the paper's formulation as its equations read (docs/model.md §10), with its
  parts as options, see :mod:`moor_ros.model.lines.drag.published`.

The contract (:class:`LineDrag`):

- ``rows(inputs, current, derivative)``: per segment a row of numbers, ``F_a`` (3), ``F_b`` (3)
  [N] and, with ``derivative``, the velocity derivatives in the formulation's layout;
- ``velocity_blocks(row)``: the 3x3 blocks ``((dF_a/dv_a, dF_a/dv_b), (dF_b/dv_a, dF_b/dv_b))``
  [kg/s] of a row, as rows of 3;
- ``active(static)``: whether drag is evaluated at all (``static``: an at-rest balance);
- ``moves_only``: the drag vanishes, for every shape, when no node moves relative to the ground
  (so the shape derivatives vanish there);
- ``reciprocal``: ``dF_b/dv_a = (dF_a/dv_b)^T`` and the blocks are symmetric (the fast
  kernel's packed layout; the analytic at-rest heading column relies on it);
- ``geometric``: each input carries the segment's geometry as well (see ``SegmentInput``).
"""

from dataclasses import fields
import math

from moor_ros.model.errors import ScenarioError
from moor_ros.model.lines.drag.base import LineDrag
from moor_ros.model.lines.drag.morison import segments_drag_rows
from moor_ros.model.lines.drag.published import PublishedDrag


class NoLineDrag(LineDrag):
    """``off``: the lines carry no drag."""

    name = 'off'

    def active(self, static: bool) -> bool:
        return False

    def rows(self, inputs, current, derivative=True):
        return [[0.0] * (24 if derivative else 6) for _ in inputs]


class CurrentDrag(LineDrag):
    """Morison drag from the full relative velocity, ``current`` (docs/model.md §3).

    Linear lumping.
    """

    name = 'current'

    def rows(self, inputs, current, derivative=True):
        return segments_drag_rows(inputs, current, False, derivative)


class MotionDrag(LineDrag):
    """``motion``: F(U_c - v) - F(U_c), the damping of motion without the static load."""

    name = 'motion'
    moves_only = True

    def rows(self, inputs, current, derivative=True):
        return segments_drag_rows(inputs, current, True, derivative)


FORMULATIONS = {'off': NoLineDrag, 'current': CurrentDrag, 'motion': MotionDrag,
                'published': PublishedDrag}
"""Line-drag formulations by name: a class, or a function returning the class."""

NAMES = tuple(FORMULATIONS)


def _formulation_class(name):
    entry = FORMULATIONS[name]
    return entry if isinstance(entry, type) else entry()


def make_line_drag(name: str, options=()) -> LineDrag:
    """Return the formulation ``name`` with its options (pairs ``(key, value)``).

    Raises:
        ScenarioError: unknown name, unknown option or option value out of range.
    """
    if name not in FORMULATIONS:
        raise ScenarioError(f'drag.lines = {name!r}: must be one of {", ".join(NAMES)}')
    cls = _formulation_class(name)
    options = dict(options)
    if not options:
        return cls()
    allowed = [f.name for f in fields(cls)] if hasattr(cls, '__dataclass_fields__') else []
    for key in options:
        if key not in allowed:
            raise ScenarioError(f'drag.lines.{key}: not an option of the {name!r} formulation '
                                f'(options: {", ".join(allowed) or "none"})')
    return cls(**options)


def parse_line_drag(value):
    """``drag.lines`` of a scenario: a name, or a mapping ``{formulation: name, option: ...}``.

    Returns:
        ``(name, options)`` with the options as a sorted tuple of ``(key, value)`` pairs,
        validated by building the formulation once.

    Raises:
        ScenarioError: unknown formulation or option, or a value of the wrong kind.
    """
    if value is False or value is None:
        return 'off', ()
    if isinstance(value, str):
        make_line_drag(value)
        return value, ()
    if not isinstance(value, dict) or not isinstance(value.get('formulation'), str):
        raise ScenarioError(f'drag.lines = {value!r}: must be one of {", ".join(NAMES)} or a '
                            f'mapping with a formulation name')
    name = value['formulation']
    options = tuple(sorted((k, v) for k, v in value.items() if k != 'formulation'))
    for key, item in options:
        if isinstance(item, float) and not math.isfinite(item):
            raise ScenarioError(f'drag.lines.{key} = {item!r}: must be finite')
    make_line_drag(name, options)
    return name, options

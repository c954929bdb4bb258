# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The contract of a line-drag formulation and the layout of its rows (docs/model.md §3, §10).

The table of formulations is :mod:`.registry`. A formulation's :meth:`LineDrag.rows` gives per
chain segment one flat row of numbers (a list or tuple, never an object: the rows sit on the
system's fast path). The named slices here say where each quantity stands in a row; every
reader and writer of a row uses them:

- :data:`F_A`, :data:`F_B`: the drag lumped onto the segment's ends a and b (x, y, z) [N]; a row
  computed without the derivatives is these alone, :data:`FORCES_WIDTH` numbers;
- with the derivatives, in the **packed** layout of a reciprocal formulation
  (:data:`PACKED_WIDTH` numbers): the symmetric 3x3 blocks dF_a/dv_a (:data:`PACKED_AA`),
  dF_a/dv_b = dF_b/dv_a (:data:`PACKED_AB`) and dF_b/dv_b (:data:`PACKED_BB`) [kg/s], each as
  its 6 entries (xx, yy, zz, xy, xz, yz);
- or in the **full** layout (:data:`FULL_WIDTH` numbers): the four 3x3 blocks dF_a/dv_a
  (:data:`FULL_AA`), dF_a/dv_b (:data:`FULL_AB`), dF_b/dv_a (:data:`FULL_BA`) and dF_b/dv_b
  (:data:`FULL_BB`) [kg/s], each row by row.
"""

F_A = slice(0, 3)
"""F_a, the drag lumped onto end a (x, y, z) [N]."""
F_B = slice(3, 6)
"""F_b, the drag lumped onto end b (x, y, z) [N]."""
FORCES_WIDTH = 6
"""The length of a row without the derivatives."""
DERIVATIVES = slice(FORCES_WIDTH, None)
"""The velocity derivatives of a row, in the formulation's layout."""

PACKED_AA = slice(6, 12)
"""Packed layout: dF_a/dv_a, its symmetric entries (xx, yy, zz, xy, xz, yz) [kg/s]."""
PACKED_AB = slice(12, 18)
"""Packed layout: dF_a/dv_b = dF_b/dv_a, its symmetric entries [kg/s]."""
PACKED_BB = slice(18, 24)
"""Packed layout: dF_b/dv_b, its symmetric entries [kg/s]."""
PACKED_WIDTH = 24
"""The length of a row with the derivatives in the packed layout."""

FULL_AA = slice(6, 15)
"""Full layout: dF_a/dv_a, row by row [kg/s]."""
FULL_AB = slice(15, 24)
"""Full layout: dF_a/dv_b, row by row [kg/s]."""
FULL_BA = slice(24, 33)
"""Full layout: dF_b/dv_a, row by row [kg/s]."""
FULL_BB = slice(33, 42)
"""Full layout: dF_b/dv_b, row by row [kg/s]."""
FULL_WIDTH = 42
"""The length of a row with the derivatives in the full layout."""


class LineDrag:
    """Base of the line-drag formulations: the drag of the water on the chain segments.

    The contract, written here once (:mod:`moor_ros.model.lines.drag.registry` holds only the
    table of formulations and its functions):

    - :meth:`rows` ``(inputs, current, derivative)``: from the static shape of every chain
      segment and the velocities of its two ends [m/s] (``inputs``, one tuple per segment in
      :class:`~moor_ros.model.lines.drag.morison.DragSegment` order, or
      :class:`~moor_ros.model.lines.drag.morison.GeometricDragSegment` order when
      :attr:`geometric`) and the current velocity (3,) [m/s], per segment one row: the drag
      lumped onto the ends [N] and, with ``derivative``, its derivatives with respect to the
      end velocities [kg/s], laid out as this module's slices say (packed when
      :attr:`reciprocal`, else full, or a layout of its own with its own
      :meth:`velocity_blocks`).
    - :meth:`velocity_blocks` ``(row)``: the 3x3 blocks
      ``((dF_a/dv_a, dF_a/dv_b), (dF_b/dv_a, dF_b/dv_b))`` [kg/s] of a row, as rows of 3 (this
      base reads the packed layout).
    - :meth:`active` ``(static)``: whether the drag is evaluated at all (``static``: only an
      at-rest balance is wanted).
    - :attr:`moves_only`: the drag vanishes, for every shape, when no node moves relative to the
      ground (so its shape derivatives vanish there).
    - :attr:`reciprocal`: dF_b/dv_a = (dF_a/dv_b)^T and the blocks are symmetric (the packed
      layout; the analytic at-rest heading column of the system relies on it).
    - :attr:`geometric`: each input carries the segment's geometry as well.
    - :meth:`options`: the formulation's options, for reports.
    - Construction and registration: the class sets :attr:`name` and is one row
      ``{name: class}`` of :data:`~moor_ros.model.lines.drag.registry.FORMULATIONS`; the
      scenario selects it by that name (``drag.lines``), as scipy's ``solve_ivp`` names its
      ``OdeSolver`` in ``METHODS``. A formulation with options is a frozen dataclass whose
      fields are the options (``drag.lines: {formulation: name, option: value}``), checked in
      its ``__post_init__`` (ScenarioError); one without is built as ``cls()``.

    :class:`~moor_ros.model.system.MooringSystem` asks only this contract.

    Attributes:
        name: the name the formulation is registered and selected by (``drag.lines``).
        moves_only: see above (a class attribute or a property).
        reciprocal: see above.
        geometric: see above.
    """

    name = ''
    moves_only = False
    reciprocal = True
    geometric = False

    def active(self, static: bool) -> bool:
        """Whether the line drag is evaluated (``static``: only an at-rest balance wanted)."""
        return not (static and self.moves_only)

    def rows(self, inputs, current, derivative=True):
        """Per segment, the lumped forces [N] and (with ``derivative``) velocity derivatives."""
        raise NotImplementedError

    def velocity_blocks(self, row):
        """``((D_aa, D_ab), (D_ba, D_bb))`` of one packed row of :meth:`rows`, rows of 3 [kg/s]."""
        aa, ab, bb = (_symmetric(row[PACKED_AA]), _symmetric(row[PACKED_AB]),
                      _symmetric(row[PACKED_BB]))
        return (aa, ab), (ab, bb)

    def options(self) -> dict:
        """Return the formulation's options, for reports (empty for the plain ones)."""
        return {}


def _symmetric(e):
    """3x3 rows from the entries (xx, yy, zz, xy, xz, yz) of a symmetric matrix."""
    xx, yy, zz, xy, xz, yz = e
    return ((xx, xy, xz), (xy, yy, yz), (xz, yz, zz))

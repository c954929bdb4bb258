# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The contract of a line-drag formulation (the registry: :mod:`.registry`)."""


class LineDrag:
    """Base of the line-drag formulations (see the module docstring for the contract)."""

    name = ''
    moves_only = False
    reciprocal = True
    geometric = False

    def active(self, static: bool) -> bool:
        """Whether the line drag is evaluated (``static``: only an at-rest balance wanted)."""
        return not (static and self.moves_only)

    def rows(self, inputs, current, derivative=True):
        """Per segment, the lumped forces and (with ``derivative``) velocity derivatives."""
        raise NotImplementedError

    def velocity_blocks(self, row):
        """``((D_aa, D_ab), (D_ba, D_bb))`` of one row of :meth:`rows`, rows of 3 [kg/s]."""
        aa, ab, bb = _symmetric(row[6:12]), _symmetric(row[12:18]), _symmetric(row[18:24])
        return (aa, ab), (ab, bb)

    def options(self) -> dict:
        """Return the formulation's options, for reports (empty for the plain ones)."""
        return {}


def _symmetric(e):
    """3x3 rows from the entries (xx, yy, zz, xy, xz, yz) of a symmetric matrix."""
    xx, yy, zz, xy, xz, yz = e
    return ((xx, xy, xz), (xy, yy, yz), (xz, yz, zz))

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The contract of a hull model (docs/model.md §4); the table of models: :mod:`.registry`."""

import numpy as np


class HullModel:
    """Base of the hull models: the hydrodynamic load on the hull from its motion in the water.

    The contract, written here once (:mod:`moor_ros.model.hull.registry` holds only the table
    of models and its functions):

    - Frames and units: body frame FLU (X forward, Y to port, Z up). The inputs are the hull's
      velocities relative to the water (the current already taken off): surge u [m/s], sway
      v [m/s] (positive to port) and yaw rate r [rad/s] (positive counter-clockwise seen from
      above). The outputs are the surge force X [N], the sway force Y [N] and the yaw moment
      N [N m] about the midship vertical axis.
    - :meth:`forces` ``(u, v, r)``: ``(X, Y, N)``;
      :meth:`jacobian_values` ``(u, v, r)``: the 9 entries of d(X, Y, N)/d(u, v, r), row by
      row; :meth:`jacobian`: the same as a 3x3 array; :meth:`options`: the model's options,
      for reports.
    - Construction: ``cls(coefficients)`` with the scenario's hull coefficients
      (``vessel.hull``, :class:`~moor_ros.model.hull.all_angle.HullCoefficients`). A model is
      a pure function of (u, v, r) and them: :class:`~moor_ros.model.system.MooringSystem`
      calls :meth:`forces` and :meth:`jacobian_values` in its inner loops (plain Python floats
      in, plain floats out).
    - Registration: the class sets :attr:`name` and is one row ``{name: class}`` of
      :data:`~moor_ros.model.hull.registry.HULL_MODELS`; the scenario selects it by that name
      (``vessel.hull.model``, default ``all-angle``), as scipy's ``solve_ivp`` names its
      ``OdeSolver`` in ``METHODS``. Its numbers belong in the scenario files, with their
      sources.

    Attributes:
        name: the name the model is registered and selected by (``vessel.hull.model``).
        coefficients: the hull geometry and non-dimensional derivatives it was built with.
    """

    name = ''

    def __init__(self, coefficients):
        self.coefficients = coefficients

    def forces(self, u: float, v: float, r: float) -> tuple:
        """``(X, Y, N)``: surge force [N], sway force [N], yaw moment [N m], body frame."""
        raise NotImplementedError

    def jacobian_values(self, u: float, v: float, r: float) -> tuple:
        """Return the 9 entries of d(X, Y, N)/d(u, v, r), row by row, as plain floats.

        Rows (X, Y, N), columns (u, v, r): [N s/m] for the force rows in the u, v columns,
        [N s] for the force rows in the r column and for the N row in the u, v columns, and
        [N m s] for dN/dr. Finite everywhere (a one-sided or limit value where a modulus or
        the speed has a kink).
        """
        raise NotImplementedError

    def jacobian(self, u: float, v: float, r: float) -> np.ndarray:
        """:meth:`jacobian_values` as a 3x3 array (units as there)."""
        return np.array(self.jacobian_values(u, v, r), dtype=float).reshape(3, 3)

    def options(self) -> dict:
        """Return the model's options, for reports (empty for the plain ones)."""
        return {}

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Hull models: a small contract, registered by name (docs/model.md §4).

A hull model turns the hull's velocities relative to the water, (u, v, r) in the body frame,
into the hydrodynamic surge force, sway force and yaw moment (X, Y, N) and their Jacobian.
:class:`~moor_ros.model.system.MooringSystem` asks only this contract; the scenario names the
model (``vessel.hull.model``, default ``all-angle``), as scipy's ``solve_ivp`` names its
``OdeSolver`` in ``METHODS``.

Registered models (:data:`HULL_MODELS`):

- ``all-angle``: the all-angle low-speed hull, linear lift plus cross-flow drag along the hull
  (:mod:`moor_ros.model.hull.all_angle`, docs/model.md §4).

The contract (:class:`~moor_ros.model.hull.base.HullModel`), built from the scenario's
:class:`~moor_ros.model.hull.all_angle.HullCoefficients`:

- ``forces(u, v, r)``: ``(X [N], Y [N], N [N m])``;
- ``jacobian_values(u, v, r)``: the 9 entries of d(X, Y, N)/d(u, v, r) row by row;
- ``jacobian(u, v, r)``: the same as a 3x3 array;
- ``options()``: the model's options, for reports.

A new model is one subclass of ``HullModel`` added to :data:`HULL_MODELS`; its numbers belong
in the scenario files, with their sources.
"""

from moor_ros.model.errors import ScenarioError
from moor_ros.model.hull.all_angle import AllAngleHull
from moor_ros.model.hull.base import HullModel


HULL_MODELS = {'all-angle': AllAngleHull}
"""Hull models by name: each a subclass of :class:`~moor_ros.model.hull.base.HullModel`."""

DEFAULT_HULL_MODEL = 'all-angle'
"""The model of a scenario that names none (``vessel.hull.model`` absent)."""


def hull_model_names() -> tuple:
    """Return the names of the registered hull models, in registration order."""
    return tuple(HULL_MODELS)


def check_hull_model(name) -> str:
    """``vessel.hull.model`` of a scenario: the name of a registered model.

    Raises:
        ScenarioError: not a string, or not a registered name (the message lists them).
    """
    if not isinstance(name, str) or name not in HULL_MODELS:
        raise ScenarioError(f'vessel.hull.model = {name!r}: must be one of '
                            f'{", ".join(hull_model_names())}')
    return name


def make_hull_model(name: str, coefficients) -> HullModel:
    """Build the hull model ``name`` from the scenario's hull coefficients.

    Raises:
        ScenarioError: unknown name.
    """
    return HULL_MODELS[check_hull_model(name)](coefficients)

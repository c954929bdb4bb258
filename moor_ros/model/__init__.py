# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The physics of a spread mooring with subsurface buoys (numpy/scipy only, no ROS).

Table of contents. Each name below can be imported from ``moor_ros.model``; its module is
loaded on first use, so importing one part (``moor_ros.model.errors``, say) does not load the
rest.

The core, flat (docs/model.md §1-§6):

- ``scenario``: :class:`Scenario`, :func:`load`, :func:`parse` - a scenario file, checked;
- ``parameters``: :data:`PARAMETERS` - the registry of the canonical parameters;
- ``system``: :class:`MooringSystem` - the equations of motion of vessel and buoys;
- ``equilibrium``: :func:`find_equilibrium`, :class:`Equilibrium`;
- ``stability``: :func:`analyse`, :class:`Stability` - eigenvalues, margin, region;
- ``integrate``: :class:`Simulation` - the steppable time integration;
- ``assess`` (an equilibrium near a live state), ``diagnostics`` (dissipativity, participation),
  ``jobs`` (a model worker's loop);
- ``errors``: :class:`ModelError` and the one error hierarchy;
- ``registry``: the name check the two registries (``hull``, ``lines.drag``) share.

By domain, each contract beside its implementations:

- ``lines``: the elastic catenary, a line of segments and buoys (:class:`Line`), its statics;
  ``lines.drag``: the line-drag contract (:class:`LineDrag`), registry and formulations;
- ``hull``: the hull-model contract (:class:`HullModel`), registry and models;
- ``catastrophe``: catastrophe sets in a design plane (:class:`PlaneSpec`) and the distances
  to the stability boundary;
- ``integrity``: damage conditions (:class:`Condition`), signatures, the identifier
  (:class:`Identifier`) and the field vessel (:class:`FieldVessel`).
"""

import importlib

_CONTENTS = {
    'Scenario': 'scenario', 'load': 'scenario', 'parse': 'scenario',
    'PARAMETERS': 'parameters',
    'MooringSystem': 'system',
    'Equilibrium': 'equilibrium', 'find_equilibrium': 'equilibrium',
    'Stability': 'stability', 'analyse': 'stability',
    'Simulation': 'integrate',
    'ModelError': 'errors',
    'Line': 'lines.line',
    'LineDrag': 'lines.drag.base',
    'HullModel': 'hull.base',
    'PlaneSpec': 'catastrophe.plane',
    'Condition': 'integrity.conditions',
    'Identifier': 'integrity.identify',
    'FieldVessel': 'integrity.field',
}

__all__ = sorted(_CONTENTS)


def __getattr__(name: str):
    """Load the module of a name of the table of contents on first use (PEP 562)."""
    if name not in _CONTENTS:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(importlib.import_module(f'{__name__}.{_CONTENTS[name]}'), name)
    globals()[name] = value
    return value


def __dir__():
    """List the table of contents next to the module's own names."""
    return sorted(set(globals()) | set(_CONTENTS))

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The check both registries of the model share (hull models, line-drag formulations).

A registry is a module holding a table ``{name: class}`` and three functions of the same shape,
``names()``, ``check(name)`` and ``make(name, ...)``; the contract of its classes is written in
their base class (:class:`~moor_ros.model.hull.base.HullModel`,
:class:`~moor_ros.model.lines.drag.base.LineDrag`). This module is a floor of the model: it
imports only the error hierarchy.
"""

from moor_ros.model.errors import ScenarioError


def check_name(table: dict, key: str, name) -> str:
    """Return ``name`` when it names an entry of ``table``.

    Args:
        table: the registry's table ``{name: class}``.
        key: where the name stands in a scenario, for the message (e.g. ``drag.lines``).
        name: the name asked for.

    Raises:
        ScenarioError: ``name`` is not a string or not registered; the one-line message
            ``<key> = <name>: must be one of <the registered names>``.
    """
    if not isinstance(name, str) or name not in table:
        raise ScenarioError(f'{key} = {name!r}: must be one of {", ".join(table)}')
    return name

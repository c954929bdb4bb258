# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Line-drag formulations by name (the contract: :class:`~.base.LineDrag`).

The same shape as :mod:`moor_ros.model.hull.registry`: the table, its default, and
:func:`names`, :func:`check`, :func:`make`; :func:`parse` reads the scenario's ``drag.lines``
(a name, or a name with options). A new formulation is one subclass of ``LineDrag`` and one
row of :data:`FORMULATIONS`.
"""

from dataclasses import fields, is_dataclass
import math

from moor_ros.model.errors import ScenarioError
from moor_ros.model.lines.drag.base import LineDrag
from moor_ros.model.lines.drag.plain import CurrentDrag, MotionDrag, NoLineDrag
from moor_ros.model.lines.drag.published import PublishedDrag
from moor_ros.model.registry import check_name


FORMULATIONS = {'off': NoLineDrag, 'current': CurrentDrag, 'motion': MotionDrag,
                'published': PublishedDrag}
"""Line-drag formulations by name: each a subclass of :class:`~.base.LineDrag`.

``off``: no line drag; ``current``: Morison drag from the full water velocity relative to the
line (docs/model.md §3); ``motion``: only the change of that drag the line's motion makes
(docs/model.md §3); ``published``: the paper's formulation as its equations read, its parts
as options (docs/model.md §10, :mod:`moor_ros.model.lines.drag.published`).
"""

DEFAULT = 'off'
"""The formulation of a scenario that names none (``drag.lines`` absent)."""

KEY = 'drag.lines'
"""Where a scenario names its line-drag formulation."""


def names() -> tuple:
    """Return the names of the registered formulations, in registration order."""
    return tuple(FORMULATIONS)


def check(name) -> str:
    """Return ``name`` (``drag.lines``) when it names a registered formulation.

    Raises:
        ScenarioError: not a string, or not a registered name (one line listing them).
    """
    return check_name(FORMULATIONS, KEY, name)


def make(name, options=()) -> LineDrag:
    """Build the formulation ``name`` with its options (pairs ``(key, value)``).

    Raises:
        ScenarioError: unknown name (as :func:`check`), unknown option or option value out of
            range.
    """
    cls = FORMULATIONS[check(name)]
    options = dict(options)
    if not options:
        return cls()
    allowed = [f.name for f in fields(cls)] if is_dataclass(cls) else []
    for key in options:
        if key not in allowed:
            raise ScenarioError(f'{KEY}.{key}: not an option of the {name!r} formulation '
                                f'(options: {", ".join(allowed) or "none"})')
    return cls(**options)


def parse(value):
    """``drag.lines`` of a scenario: a name, or a mapping ``{formulation: name, option: ...}``.

    Returns:
        ``(name, options)`` with the options as a sorted tuple of ``(key, value)`` pairs,
        validated by building the formulation once.

    Raises:
        ScenarioError: unknown formulation or option, or a value of the wrong kind.
    """
    if value is False or value is None:
        return NoLineDrag.name, ()
    if isinstance(value, str):
        make(value)
        return value, ()
    if not isinstance(value, dict) or not isinstance(value.get('formulation'), str):
        raise ScenarioError(f'{KEY} = {value!r}: must be one of {", ".join(names())} or a '
                            f'mapping with a formulation name')
    name = value['formulation']
    options = tuple(sorted((k, v) for k, v in value.items() if k != 'formulation'))
    for key, item in options:
        if isinstance(item, float) and not math.isfinite(item):
            raise ScenarioError(f'{KEY}.{key} = {item!r}: must be finite')
    make(name, options)
    return name, options

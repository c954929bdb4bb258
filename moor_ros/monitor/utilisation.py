# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Compute the stability monitor's line utilisation and how it raises the status.

The utilisation is tension / breaking strength, from the model and from the load cells, with one
``moor_monitor: line <name>`` status per line (no ROS here).

The allowed utilisation is 1 / ``safety_factor.intact`` (1 / ``safety_factor.damaged`` once a
damaged condition is identified). A line is ERROR above the allowed, WARN above
``utilisation_warn`` times it; a failed line carries nothing.
"""

from dataclasses import dataclass
import math

from moor_ros.model.errors import ModelError
from moor_ros.model.integrity.conditions import line_utilisations


@dataclass(frozen=True)
class LineUtilisation:
    """The utilisation of every line of the intact scenario at one analysis.

    Attributes:
        names: the intact scenario's lines, in order.
        model: ``{line: utilisation}`` at the analysed equilibrium (0 for a failed line).
        measured: ``{line: utilisation}`` from fresh load-cell tensions.
        allowed: the allowed utilisation [-].
        statuses: one ``(status name, level, message, values)`` per line.
        worst: (line, utilisation) of the most utilised line that has not failed, or
            (None, -1) when none is known.
    """

    names: tuple
    model: dict
    measured: dict
    allowed: float
    statuses: tuple
    worst: tuple


def line_utilisation(system, intact, state, condition, tensions, safety_factors,
                     share: float) -> LineUtilisation:
    """Return the line utilisation of an analysis.

    Args:
        system: the analysed system (in the identified condition's layout).
        intact: the intact scenario (its lines and breaking strengths).
        state: the analysed equilibrium state.
        condition: the identified condition, or None.
        tensions: fresh load-cell tensions ``{line: N}``, or None.
        safety_factors: (intact, damaged) factors on the breaking strength [-].
        share: WARN above this share of the allowed utilisation [-].
    """
    damaged = condition is not None and condition.damaged
    allowed = 1.0 / safety_factors[1 if damaged else 0]
    try:
        model = line_utilisations(system, state)
    except ModelError:
        model = {}
    names = tuple(spec.name for spec in intact.lines)
    failed = set(condition.failed_lines) if damaged else set()
    model.update({name: 0.0 for name in failed})  # noqa: C420 - a broken line carries nothing
    strength = {spec.name: (spec.sections[-1][0] if spec.sections else spec.chain)
                .breaking_strength for spec in intact.lines}  # the load cell's section
    measured = {name: tension / strength[name] for name, tension in (tensions or {}).items()
                if strength.get(name)}
    statuses, worst = [], (None, -1.0)
    for name in names:
        known = [u for u in (model.get(name), measured.get(name))
                 if u is not None and math.isfinite(u)]
        peak = max(known) if known else math.nan
        if known and peak > worst[1] and name not in failed:
            worst = (name, peak)
        if name in failed:
            level, text = 'OK', 'failed: carries nothing'
        elif not known:
            level, text = 'STALE', 'no breaking strength'
        elif peak > allowed:
            level, text = 'ERROR', f'utilisation {peak:.3f} above allowed {allowed:.3f}'
        elif peak > share * allowed:
            level, text = 'WARN', f'utilisation {peak:.3f} near allowed {allowed:.3f}'
        else:
            level, text = 'OK', f'utilisation {peak:.3f} of allowed {allowed:.3f}'
        statuses.append((f'moor_monitor: line {name}', level, text, {
            'utilisation_model': f'{model.get(name, math.nan):.5f}',
            'utilisation_measured': f'{measured.get(name, math.nan):.5f}',
            'allowed': f'{allowed:.5f}'}))
    return LineUtilisation(names=names, model=model, measured=measured, allowed=allowed,
                           statuses=tuple(statuses), worst=worst)


def raise_status(utilisation: LineUtilisation, share: float, level: str, message: str,
                 values: dict) -> tuple:
    """Return (level, message) of the stability status raised by the most utilised line.

    ERROR above the allowed, WARN (from OK) above ``share`` of it; its values are added to
    ``values``.
    """
    line, peak = utilisation.worst
    if line is None:
        return level, message
    allowed = utilisation.allowed
    values.update({'max_utilisation_line': line, 'max_utilisation': f'{peak:.5f}',
                   'allowed_utilisation': f'{allowed:.5f}'})
    text = f'{line} utilisation {peak:.3f} (allowed {allowed:.3f})'
    if peak > allowed:
        return 'ERROR', f'{message}; {text}: above the allowed'
    if peak > share * allowed and level == 'OK':
        return 'WARN', f'{message}; {text}: near the allowed'
    return level, message

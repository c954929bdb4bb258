# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The names of a line's attachments: ``line1.buoy1``, ``line1.clump2`` (docs/model.md §2).

One convention everywhere (state labels, text and JSON outputs, CSV headers, failure
conditions): a line's attachments of one kind are numbered from the **anchor**, whatever the
order of the scenario's list, so ``line1.buoy1`` is the buoy nearest the anchor and the
highest-numbered one is nearest the fairlead.

A buoy keeps its number when another buoy of its line is lost, as a line keeps its name when
another line fails: the damaged scenario that
:func:`~moor_ros.model.integrity.conditions.damaged_raw` writes records the remaining buoys'
numbers under the line's :data:`NUMBERS_KEY` (an ``x-`` key, which validation ignores), and
:func:`buoy_numbers` reads them back. States of the intact and a damaged system therefore map
onto each other by label.
"""

import re

BUOY = 'buoy'
CLUMP = 'clump'
KINDS = (BUOY, CLUMP)
"""The kinds of attachment a line carries."""

NUMBERS_KEY = 'x-buoy-numbers'
"""Key of a raw line: the numbers of its buoys, anchor first (written for damaged scenarios)."""

_NAME = re.compile(r'(.+)\.(' + '|'.join(KINDS) + r')([1-9][0-9]*)')


def attachment_name(line: str, kind: str, number: int) -> str:
    """Return the name of a line's attachment, e.g. ``line1.buoy2``.

    ``number`` counts from the anchor, from 1.
    """
    return f'{line}.{kind}{int(number)}'


def parse_attachment(name: str):
    """Return ``(line, kind, number)`` of an attachment's name, or None for any other text."""
    match = _NAME.fullmatch(str(name))
    if match is None:
        return None
    return match.group(1), match.group(2), int(match.group(3))


def buoy_numbers(raw_line, count: int) -> tuple:
    """Return the numbers of a line's ``count`` buoys, anchor first.

    ``1 .. count`` unless the raw line records others under :data:`NUMBERS_KEY` (a damaged
    scenario: a list of ``count`` increasing positive integers; anything else is ignored, as
    every ``x-`` key is).
    """
    numbers = raw_line.get(NUMBERS_KEY) if isinstance(raw_line, dict) else None
    if isinstance(numbers, list) and len(numbers) == count and all(
            isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in numbers) and \
            all(a < b for a, b in zip(numbers, numbers[1:])):
        return tuple(numbers)
    return tuple(range(1, count + 1))


def _raw_line(scenario, name: str):
    """Return the raw dictionary of a scenario's line (None when it has none)."""
    source = getattr(scenario, 'source', None) or {}
    for line in source.get('lines') or []:
        if isinstance(line, dict) and str(line.get('name')) == name:
            return line
    return None


def buoy_names(scenario, line: str, count: int) -> tuple:
    """Return the names of a scenario's line's ``count`` buoys, anchor first."""
    return tuple(attachment_name(line, BUOY, n)
                 for n in buoy_numbers(_raw_line(scenario, line), count))


def system_buoy_names(system) -> list:
    """Return the name of every buoy of a moored system, in state order (anchor first per line).

    ``system`` is a :class:`~moor_ros.model.system.MooringSystem` (its ``scenario`` and
    ``lines``).
    """
    out = []
    for line in system.lines:
        out += buoy_names(system.scenario, line.name, len(line.buoys))
    return out


def raw_attachment_order(raw_line: dict, key: str = 'buoys') -> list:
    """Return the indices of a raw line's attachments of one list (``buoys``), anchor first.

    By each entry's distance from the anchor (``distance_from_anchor``, or the line's length
    less ``distance_from_fairlead``; the length is ``length`` or the sum of the ``sections``'
    lengths). Entries whose distance cannot be read keep their place after the others.
    """
    items = raw_line.get(key) or []
    length = _raw_length(raw_line)

    def from_anchor(k):
        item = items[k] if isinstance(items[k], dict) else {}
        try:
            if item.get('distance_from_anchor') is not None:
                return float(item['distance_from_anchor'])
            distance = float(item['distance_from_fairlead'])
            return length - distance if length == length else -distance
        except (KeyError, TypeError, ValueError):
            return float('inf')

    return sorted(range(len(items)), key=lambda k: (from_anchor(k), k))


def _raw_length(raw_line: dict) -> float:
    """Return a raw line's total length [m] (NaN when it cannot be read)."""
    try:
        if raw_line.get('length') is not None:
            return float(raw_line['length'])
        return float(sum(float(s['length']) for s in raw_line.get('sections') or []))
    except (KeyError, TypeError, ValueError):
        return float('nan')

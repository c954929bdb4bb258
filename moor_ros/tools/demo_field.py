# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor demo --field`: the failures to inject and how well the monitor identified them.

``--fail line3@600`` breaks line3 at 600 simulated seconds, ``--fail line1.buoy2@600`` detaches
line1's second buoy from the anchor then (``buoy:line1`` names the buoy of a line with one).
The demo sets the simulator's ``failed_lines`` / ``lost_buoys`` when the simulated time passes
each time; afterwards the recorded ``moor_monitor: integrity`` statuses
(``/diagnostics``) are compared with what was injected (:func:`integrity_summary`).
"""

from dataclasses import dataclass
import math

from moor_ros.model.errors import ScenarioError
from moor_ros.model.integrity.conditions import (check_condition, Condition, INTACT,
                                                 resolve_condition)
from moor_ros.model.integrity.field import combined

INTEGRITY_STATUS = 'moor_monitor: integrity'


@dataclass(frozen=True)
class Injection:
    """Damage injected at a simulated time.

    Attributes:
        at_s: simulated time [s].
        added: the lines failing / buoys lost at that time.
        condition: the mooring's whole condition from then on.
    """

    at_s: float
    added: Condition
    condition: Condition


def parse_failures(items, scenario, duration: float) -> tuple:
    """Return the ``--fail`` values as :class:`Injection` objects in time order.

    Several at the same time become one.

    Raises:
        ScenarioError: a malformed value, a time outside [0, duration), an unknown line, a line
            without buoys, a name given twice, or every line failed (one-line reason).
    """
    parsed = []
    for item in items:
        spec, at, when = item.strip().partition('@')
        try:
            added = Condition.from_spec(spec)
        except ValueError:
            added = None
        if added is None or not at or not when:
            forms = ' or '.join(f'{form}@SECONDS' for form in Condition.SPEC_FORMS)
            raise ScenarioError(f'--fail {item!r}: expected {forms}')
        try:
            at_s = float(when)
        except ValueError:
            raise ScenarioError(f'--fail {item!r}: {when!r} is not a number of seconds') from None
        if not (math.isfinite(at_s) and 0.0 <= at_s < duration):
            raise ScenarioError(f'--fail {item!r}: the time must lie in [0, {duration:g}) s '
                                f'(the --duration)')
        parsed.append((at_s, added, item))
    parsed.sort(key=lambda p: p[0])
    out, condition = [], INTACT
    for at_s, added, item in parsed:
        try:
            added = resolve_condition(scenario, added)
            if added.overlaps(condition):
                raise ScenarioError('given twice')
            condition = check_condition(scenario, combined(condition, added))
        except ScenarioError as err:
            raise ScenarioError(f'--fail {item!r}: {err}') from None
        if out and out[-1].at_s == at_s:
            added = combined(out.pop().added, added)
        out.append(Injection(at_s, added, condition))
    return tuple(out)


def _number(text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def integrity_summary(injected, statuses) -> dict:
    """Return what was injected and what the monitor identified.

    Args:
        injected: ``[(at_s [s], Condition the mooring is in from then on)]`` in time order.
        statuses: the monitor's integrity statuses in recording order, ``[(t [s], values)]``
            with the string values ``condition``, ``state`` and ``first_reached_s``.

    Returns:
        ``{injected: [{condition, at_s}], identified: [{condition, at_s, after_s}],
        false_identifications, monitor_statuses}``: a verdict (the state becoming
        ``identified``, or its condition changing) is at ``first_reached_s`` (else at the
        status time); it identifies an injection when it names the mooring's true condition
        at that time, the first such verdict counting (``after_s``: from the injection);
        a verdict naming any other condition is a false identification.
    """
    injected = list(injected)

    def truth(t):
        current = (None, INTACT)
        for at_s, condition in injected:
            if at_s <= t:
                current = (at_s, condition)
        return current

    identified, seen, false, previous = [], set(), 0, None
    for t, values in statuses:
        state, label = values.get('state'), values.get('condition')
        key = (state, label)
        if state == 'identified' and key != previous:
            at_s = _number(values.get('first_reached_s'))
            at_s = at_s if math.isfinite(at_s) else float(t)
            since, condition = truth(at_s)
            if label != condition.label:
                false += 1
            elif condition.damaged and since not in seen:
                seen.add(since)
                declared = _number(values.get('declared_s'))
                declared = declared if math.isfinite(declared) else float(t)
                identified.append({'condition': label, 'at_s': at_s, 'after_s': at_s - since,
                                   'declared_s': declared,
                                   'declared_after_s': declared - since})
        previous = key
    return {'injected': [{'condition': c.label, 'at_s': float(at_s)} for at_s, c in injected],
            'identified': identified, 'false_identifications': false,
            'monitor_statuses': len(statuses)}


def read_integrity_statuses(bag) -> list:
    """Return the recorded ``moor_monitor: integrity`` statuses, in recording order.

    As ``[(t [s], {key: value})]``; t: the message stamp, the sensors' time.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message

    from moor_ros.bag import BagReader

    out = []
    for item in BagReader(bag).messages():
        if item.topic != '/diagnostics':
            continue
        msg = deserialize_message(item.data, DiagnosticArray)
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        out += [(t, {kv.key: kv.value for kv in status.values}) for status in msg.status
                if status.name == INTEGRITY_STATUS]
    return out


def integrity_text(doc: dict) -> str:
    """One line per injection of :func:`integrity_summary`'s result, for people."""
    found = {item['condition']: item for item in doc['identified']}
    lines = []
    for item in doc['injected']:
        hit = found.get(item['condition'])
        verdict = (f'identified at {hit["at_s"]:.0f} s ({hit["after_s"]:.0f} s later)' if hit
                   else 'not identified')
        lines.append(f'  {item["condition"]} from {item["at_s"]:.0f} s: {verdict}')
    return '\n'.join([f'integrity: {len(doc["injected"])} injected, '
                      f'{doc["false_identifications"]} false identifications'] + lines)

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Failure conditions of a mooring and the one-line-damaged check (docs/model.md §11).

A **failed line** is broken at the fairlead: from then on it exerts nothing on the vessel, and
its chain and buoys leave the dynamics (the line is removed from the system). A **lost buoy**
has detached or flooded, each buoy on its own: its line hangs as a plain catenary through its
remaining attachments, the lost buoy's two segments becoming one. Anchors placed by the
pretension rule stay where the intact design put them (they keep referring to the scenario's
design buoys).

Buoys are named as everywhere (:mod:`moor_ros.model.lines.names`): ``line1.buoy1`` nearest the
anchor. A condition's label reads ``line3 failed``, ``line1.buoy2 lost`` (several joined by
``, ``), its key ``line3_failed``, ``line1_buoy2_lost``. The spellings of a line with one buoy
from before buoys were named (label ``buoy on line1 lost``, key ``buoy_line1_lost``, damage
spec ``buoy:line1``, ``lost_buoys: [line1]``) are read as that line's only buoy
(:func:`resolve_condition`); on a line with several buoys they are refused with the names to
choose from. The remaining buoys keep their numbers in a damaged system, so states map by label.

A condition is applied to the raw scenario dictionary (:func:`damaged_raw`), so a damaged
scenario is validated like any other and re-publishes as YAML. States map between the intact
and a damaged system by their labels (:func:`map_state`).
"""

from dataclasses import dataclass
import math
import re
from typing import NamedTuple

from moor_ros.model.equilibrium import Equilibrium, find_equilibrium
from moor_ros.model.errors import LineSolveError, ScenarioError
from moor_ros.model.lines.names import (attachment_name, BUOY, buoy_names, buoy_numbers,
                                        NUMBERS_KEY, parse_attachment, raw_attachment_order)
from moor_ros.model.lines.report import line_report
from moor_ros.model.scenario import freeze_reference_design, parse, Scenario
from moor_ros.model.stability import Stability
from moor_ros.model.system import MooringSystem
import numpy as np

SAFETY_FACTORS = (1.67, 1.25)
"""Default safety factors on the breaking strength, intact and with one line damaged: the usual
factors of a dynamic mooring analysis (API RP 2SK practice; a quasi-static one uses 2.0 / 1.43).
The allowed utilisation is their inverse."""


class DamageKind(NamedTuple):
    """One kind of damage, and every spelling of it (only :class:`Condition` reads these).

    Attributes:
        field: the :class:`Condition` attribute holding the damaged lines' or buoys' names, and
            the name of the simulator's parameter listing them.
        label: one damage in a condition's label, ``{}`` the name.
        key: one damage in a condition's key, ``{}`` the name (a buoy's with ``_`` for ``.``).
        spec: the prefix of a name in a damage spec (``--fail``).
        meaning: what the names list, for parameter descriptions and help texts.
    """

    field: str
    label: str
    key: str
    spec: str
    meaning: str


KINDS = (DamageKind('failed_lines', '{} failed', '{}_failed', '', 'lines broken at the fairlead'),
         DamageKind('lost_buoys', '{} lost', '{}_lost', '',
                    'buoys that detach (LINE.buoyN, numbered from the anchor; LINE alone for a '
                    'line with one buoy)'))
"""The kinds of damage, in the order of :class:`Condition`'s fields, labels and keys."""

LEGACY_LOST = DamageKind('lost_buoys', 'buoy on {} lost', 'buoy_{}_lost', 'buoy:',
                         'the only buoy of a line')
"""The spellings of a lost buoy from before buoys were named: ``{}`` the line's name, meaning
its only buoy (read, and written for such a name; :func:`resolve_condition`)."""

_LABEL_SEPARATOR = ', '
_KEY_SEPARATOR = '+'


def _pattern(template: str):
    """Return the regular expression of one ``{}`` template, the name as its group."""
    before, after = template.split('{}')
    return re.compile(re.escape(before) + r'(.+)' + re.escape(after))


_LABEL_PATTERNS = tuple(_pattern(kind.label) for kind in KINDS)
_KEY_PATTERNS = tuple(_pattern(kind.key) for kind in KINDS)
_LEGACY_LABEL, _LEGACY_KEY = _pattern(LEGACY_LOST.label), _pattern(LEGACY_LOST.key)
_KEY_BUOY = re.compile(r'(.+)_(' + BUOY + r'[1-9][0-9]*)')  # a buoy's name in a key


def _is_buoy(name: str) -> bool:
    """Tell whether a name is a buoy's (``line1.buoy2``; else a line's, the legacy form)."""
    parsed = parse_attachment(name)
    return parsed is not None and parsed[1] == BUOY


def _buoy_order(name: str):
    """Sort key of a lost buoy's name: by line, then by number (``buoy10`` after ``buoy9``)."""
    parsed = parse_attachment(name) if _is_buoy(name) else None
    return (parsed[0], parsed[2]) if parsed else (name, 0)


def _spell(kind: DamageKind, name: str, key: bool) -> str:
    """Return one damage's part of a label or key."""
    if kind.field == LEGACY_LOST.field and not _is_buoy(name):
        kind = LEGACY_LOST
    elif key and kind.field == LEGACY_LOST.field:
        name = name.replace('.', '_')
    return (kind.key if key else kind.label).format(name)


def _read_part(part: str, patterns, legacy, key: bool):
    """Return (index of the kind, name) of one part of a label or key; None when it is none."""
    lost = next(k for k, kind in enumerate(KINDS) if kind.field == LEGACY_LOST.field)
    for k, pattern in enumerate(patterns):
        match = pattern.fullmatch(part)
        if match is None:
            continue
        name = match.group(1)
        if k != lost:
            return k, name
        if key:
            buoy = _KEY_BUOY.fullmatch(name)
            name = f'{buoy.group(1)}.{buoy.group(2)}' if buoy else ''
        if _is_buoy(name):
            return k, name
    match = legacy.fullmatch(part)
    return (lost, match.group(1)) if match else None


@dataclass(frozen=True)
class Condition:
    """Which lines have failed and which buoys are lost (names, sorted).

    The one place that knows the kinds of damage (:data:`KINDS`) and how they are spelled: its
    label (:attr:`label`, :meth:`from_label`), its key (:attr:`key`, :meth:`from_key`), a
    damage spec of the command line (:meth:`from_spec`, :data:`SPEC_METAVAR`) and the
    simulator's parameters (:meth:`parameters`, :meth:`from_parameters`). Elsewhere a
    condition is built with these and combined with :meth:`union` / :meth:`without`.

    Attributes:
        failed_lines: names of the lines broken at the fairlead.
        lost_buoys: names of the buoys that have detached (``line1.buoy2``); a line's name
            (legacy) stands for its only buoy until :func:`resolve_condition` names it.
    """

    failed_lines: tuple = ()
    lost_buoys: tuple = ()

    SPEC_FORMS = ('LINE', attachment_name('LINE', BUOY, 1).replace('1', 'N'))
    """The forms of a damage spec, for messages."""
    SPEC_METAVAR = f'LINE[.{BUOY}N]'
    """How a damage spec reads (:meth:`from_spec`), for help texts."""
    SPEC_HELP = (f'break LINE at the fairlead ({SPEC_FORMS[1]}: detach that buoy, numbered from '
                 f'the anchor)')
    """What a damage spec does, for help texts."""

    def __post_init__(self):
        """Normalise to sorted tuples of names."""
        object.__setattr__(self, 'failed_lines', tuple(sorted(set(self.failed_lines))))
        object.__setattr__(self, 'lost_buoys', tuple(sorted(set(self.lost_buoys),
                                                            key=_buoy_order)))

    def _names(self) -> tuple:
        """Return the names of each kind, in :data:`KINDS` order."""
        return tuple(getattr(self, kind.field) for kind in KINDS)

    @classmethod
    def _of(cls, names) -> 'Condition':
        """Build from the names of each kind, in :data:`KINDS` order."""
        return cls(**{kind.field: tuple(group) for kind, group in zip(KINDS, names)})

    @property
    def damaged(self) -> bool:
        """Any line failed or buoy lost."""
        return any(self._names())

    @property
    def label(self) -> str:
        """Return the condition's name for people and ``/moor/integrity/condition``.

        E.g. ``intact``, ``line3 failed``, ``line1.buoy2 lost`` (several joined by ``, ``).
        """
        parts = [_spell(kind, name, False) for kind, group in zip(KINDS, self._names())
                 for name in group]
        return _LABEL_SEPARATOR.join(parts) if parts else 'intact'

    @property
    def key(self) -> str:
        """Return the name for labelled arrays and JSON keys.

        E.g. ``intact``, ``line3_failed``, ``line1_buoy2_lost`` (several joined by ``+``).
        """
        parts = [_spell(kind, name, True) for kind, group in zip(KINDS, self._names())
                 for name in group]
        return _KEY_SEPARATOR.join(parts) if parts else 'intact'

    @classmethod
    def _parse(cls, text: str, separator: str, patterns, legacy, what: str) -> 'Condition':
        if text == 'intact':
            return cls()
        names = tuple([] for _ in KINDS)
        for part in text.split(separator):
            found = _read_part(part, patterns, legacy, separator == _KEY_SEPARATOR)
            if found is None:
                raise ValueError(f'{text!r}: not a condition {what}')
            names[found[0]].append(found[1])
        return cls._of(names)

    @classmethod
    def from_label(cls, label: str) -> 'Condition':
        """Return the condition of a :attr:`label` (``line3 failed, line1.buoy2 lost``).

        The legacy ``buoy on line1 lost`` names line1's only buoy (:func:`resolve_condition`).

        Raises:
            ValueError: not a condition's label.
        """
        return cls._parse(label, _LABEL_SEPARATOR, _LABEL_PATTERNS, _LEGACY_LABEL, 'label')

    @classmethod
    def from_key(cls, key: str) -> 'Condition':
        """Return the condition of a :attr:`key` (``line3_failed+line1_buoy2_lost``).

        The legacy ``buoy_line1_lost`` names line1's only buoy (:func:`resolve_condition`).

        Raises:
            ValueError: not a condition's key.
        """
        return cls._parse(key, _KEY_SEPARATOR, _KEY_PATTERNS, _LEGACY_KEY, 'key')

    @classmethod
    def from_spec(cls, spec: str) -> 'Condition':
        """Return the single damage a spec names: ``line3`` (line3 fails), ``line1.buoy2``.

        The legacy ``buoy:line1`` names line1's only buoy (:func:`resolve_condition`).

        Raises:
            ValueError: not one of :data:`SPEC_FORMS` (a name is non-empty, without ``@``,
                ``:`` or white space).
        """
        legacy = spec.startswith(LEGACY_LOST.spec)
        name = spec[len(LEGACY_LOST.spec):] if legacy else spec
        parsed = parse_attachment(name)
        if name and not any(c in name for c in '@:') and not any(c.isspace() for c in name) \
                and (parsed is None or parsed[1] == BUOY and not legacy):
            lost = legacy or parsed is not None
            return cls(failed_lines=() if lost else (name,), lost_buoys=(name,) if lost else ())
        raise ValueError(f'{spec!r}: expected {" or ".join(cls.SPEC_FORMS)}')

    @staticmethod
    def parameter_names() -> tuple:
        """Return the simulator's damage parameters, one per kind (``failed_lines``, ...)."""
        return tuple(kind.field for kind in KINDS)

    @staticmethod
    def parameter_meanings() -> dict:
        """``{parameter: what its names list}`` of :meth:`parameter_names`, for descriptions."""
        return {kind.field: kind.meaning for kind in KINDS}

    def parameters(self) -> dict:
        """``{parameter: [names]}``: the condition as the simulator's damage parameters."""
        return {kind.field: list(group) for kind, group in zip(KINDS, self._names())}

    @classmethod
    def from_parameters(cls, values: dict) -> 'Condition':
        """Build from ``{parameter: names}`` (:meth:`parameters`; empty names ignored)."""
        return cls._of(tuple(n for n in values.get(kind.field, ()) if n) for kind in KINDS)

    def union(self, other: 'Condition') -> 'Condition':
        """Return both conditions' damage together."""
        return self._of(a + b for a, b in zip(self._names(), other._names()))

    def without(self, other: 'Condition') -> 'Condition':
        """Return this condition's damage that ``other`` does not have."""
        return self._of(tuple(n for n in a if n not in b)
                        for a, b in zip(self._names(), other._names()))

    def overlaps(self, other: 'Condition') -> bool:
        """Tell whether a damage is in both conditions."""
        return any(set(a) & set(b) for a, b in zip(self._names(), other._names()))


INTACT = Condition()


def single_conditions(scenario: Scenario) -> tuple:
    """Intact, each single line failed, each single buoy lost (anchor first on each line)."""
    out = [INTACT]
    if len(scenario.lines) > 1:
        out += [Condition(failed_lines=(spec.name,)) for spec in scenario.lines]
    out += [Condition(lost_buoys=(name,)) for spec in scenario.lines
            for name in buoy_names(scenario, spec.name, len(spec.buoys))]
    return tuple(out)


def _lost_name(name: str, line: str, buoys: tuple) -> str:
    """Return the buoy a lost name means on a line with the given buoys' names.

    Raises:
        ScenarioError: the line carries no such buoy, or a line's name (legacy) for a line
            with several buoys.
    """
    if not buoys:
        raise ScenarioError(f'lost buoy {name!r}: {line} carries no buoy')
    if not _is_buoy(name):
        if len(buoys) > 1:
            raise ScenarioError(f'lost buoy on {line}: {line} carries {len(buoys)} buoys; '
                                f'name one: {", ".join(buoys)} (numbered from the anchor)')
        return buoys[0]
    if name not in buoys:
        raise ScenarioError(f'lost buoy {name!r}: not a buoy of {line} (its buoys, numbered '
                            f'from the anchor: {", ".join(buoys)})')
    return name


def _line_of(name: str) -> str:
    """Return the line's name of a lost buoy's name (a line's name as it is)."""
    return parse_attachment(name)[0] if _is_buoy(name) else name


def resolve_condition(scenario: Scenario, condition: Condition) -> Condition:
    """Return the condition with each lost buoy by its name (``line1.buoy1``).

    A line's name among the lost buoys (the legacy ``buoy on line1 lost``, ``buoy:line1``)
    means its only buoy.

    Raises:
        ScenarioError: an unknown line, a line without buoys or without that buoy among the
            lost buoys, or a line's name for a line with several buoys (naming them).
    """
    names = [spec.name for spec in scenario.lines]
    buoys = {spec.name: buoy_names(scenario, spec.name, len(spec.buoys))
             for spec in scenario.lines}
    for name in condition.failed_lines + tuple(_line_of(n) for n in condition.lost_buoys):
        if name not in names:
            raise ScenarioError(f'line {name!r}: not a line of scenario {scenario.name} '
                                f'(lines: {", ".join(names)})')
    lost = tuple(_lost_name(n, _line_of(n), buoys[_line_of(n)]) for n in condition.lost_buoys)
    return Condition(failed_lines=condition.failed_lines, lost_buoys=lost)


def check_condition(scenario: Scenario, condition: Condition) -> Condition:
    """Check that the condition fits the scenario; return it resolved (:func:`resolve_condition`).

    Raise :class:`ScenarioError` when the condition names an unknown line or buoy, a line
    without buoys among the lost buoys, or fails every line.
    """
    resolved = resolve_condition(scenario, condition)
    if len(condition.failed_lines) >= len(scenario.lines):
        raise ScenarioError(f'failed lines {", ".join(condition.failed_lines)}: at least one '
                            f'line must remain')
    return resolved


def damaged_raw(raw: dict, condition: Condition) -> dict:
    """Return a copy of the raw scenario with the condition's lines removed and buoys taken off.

    The buoys a pretension was given for are kept as the anchors' reference design, so the
    anchors stay where the intact design placed them. A line that loses a buoy records its
    remaining buoys' numbers (:data:`~moor_ros.model.lines.names.NUMBERS_KEY`).

    Raises:
        ScenarioError: a line's name (legacy) among the lost buoys of a line with several, or
            a lost buoy the line does not carry.
    """
    data = freeze_reference_design(raw)
    lost = {}
    for name in condition.lost_buoys:
        lost.setdefault(_line_of(name), []).append(name)
    lines = []
    for line in data.get('lines') or []:
        name = str(line.get('name')) if isinstance(line, dict) else None
        if name in condition.failed_lines:
            continue
        if name in lost:
            items = list(line.get('buoys') or [])
            order = raw_attachment_order(line)
            numbers = buoy_numbers(line, len(items))
            names = tuple(attachment_name(name, BUOY, n) for n in numbers)
            gone = {_lost_name(n, name, names) for n in lost[name]}
            keep = [k for k, buoy in zip(order, names) if buoy not in gone]
            line['buoys'] = [items[k] for k in sorted(keep)]
            line[NUMBERS_KEY] = [n for n, buoy in zip(numbers, names) if buoy not in gone]
        lines.append(line)
    data['lines'] = lines
    return data


def damaged_scenario(scenario: Scenario, condition: Condition) -> Scenario:
    """Return the scenario in the given condition (the scenario itself when intact)."""
    if not condition.damaged:
        return scenario
    return parse(damaged_raw(scenario.source, check_condition(scenario, condition)))


def map_state(labels_from, labels_to, state) -> np.ndarray:
    """Carry a state vector over to another layout by label.

    Entries the target lacks are dropped; entries the source lacks are zero.
    """
    index = {name: k for k, name in enumerate(labels_from)}
    state = np.asarray(state, dtype=float)
    return np.array([state[index[name]] if name in index else 0.0 for name in labels_to])


def line_utilisations(system: MooringSystem, state) -> dict:
    """Return each line's largest tension over its breaking strength at a state.

    As ``{line: largest tension along the line / breaking strength}``, NaN for a chain without a
    breaking strength; a line of several sections takes the largest share of any section in
    its own breaking strength. Raises LineSolveError without a line solution.
    """
    sols, _ = system.solve_lines(state)
    out = {}
    for line, sol in zip(system.lines, sols):
        if line.pieces is None:
            strength = line.chain.breaking_strength
            peak = max(max(seg.tension_a, seg.tension_b) for seg in sol.segments)
            out[line.name] = peak / strength if strength else math.nan
            continue
        # sections of several types: each against its own breaking strength
        shares = [max(bottom, top) / t.breaking_strength
                  for t, _, bottom, top in sol.section_tensions(line) if t.breaking_strength]
        out[line.name] = max(shares) if shares else math.nan
    return out


def most_loaded(utilisation: dict) -> tuple:
    """Return (line, utilisation) of the most loaded line of ``{line: utilisation}``.

    (None, NaN) when none is known.
    """
    known = {k: v for k, v in utilisation.items() if not math.isnan(v)}
    if not known:
        return None, math.nan
    name = max(known, key=known.get)
    return name, known[name]


def fairlead_tensions(system: MooringSystem, state) -> dict:
    """``{line: fairlead tension [N]}`` at a state."""
    sols, _ = system.solve_lines(state)
    return {line.name: line_report(line, sol, system.seabed_z).tension_fairlead
            for line, sol in zip(system.lines, sols)}


@dataclass(frozen=True)
class ConditionResult:
    """The equilibrium of a mooring in one condition, its stability and its line loads.

    Attributes:
        condition: the condition.
        converged: an equilibrium was found.
        reason: what happened (the equilibrium search's message).
        system: the system in this condition.
        equilibrium: the equilibrium found (or the last iterate).
        offset: horizontal distance of the vessel from the intact equilibrium [m].
        heading_change: heading minus the intact equilibrium's [rad].
        utilisation: ``{line: tension / breaking strength}`` of the remaining lines.
        allowed_utilisation: 1 / safety factor of this condition.
    """

    condition: Condition
    converged: bool
    reason: str
    system: MooringSystem
    equilibrium: Equilibrium
    offset: float
    heading_change: float
    utilisation: dict
    allowed_utilisation: float

    @property
    def stability(self) -> Stability:
        """Stability of the equilibrium (None when none was found)."""
        return self.equilibrium.stability if self.converged else None

    @property
    def vessel(self) -> tuple:
        """Vessel (x [m], y [m], yaw [rad]) at the equilibrium."""
        return tuple(float(v) for v in self.equilibrium.state[3:6])

    @property
    def max_utilisation(self) -> tuple:
        """(line, utilisation) of the most loaded line; (None, NaN) when unknown."""
        return most_loaded(self.utilisation)


def analyse_condition(scenario: Scenario, condition: Condition, intact: Equilibrium = None,
                      intact_labels=None, safety_factors=SAFETY_FACTORS) -> ConditionResult:
    """Equilibrium, stability and utilisation of the mooring in one condition.

    Args:
        scenario: the intact scenario (current and design as they are).
        condition: the condition.
        intact: the intact equilibrium, for the offset and as the start (mapped by label).
        intact_labels: the intact system's state labels (with ``intact``).
        safety_factors: (intact, damaged) factors on the breaking strength.
    """
    condition = check_condition(scenario, condition)
    system = MooringSystem(damaged_scenario(scenario, condition))
    start = None
    if intact is not None and intact.converged:
        start = map_state(intact_labels, system.labels(), intact.state)
    eq = find_equilibrium(system, start=start)
    if not eq.converged and start is not None:
        eq = find_equilibrium(system)
    factor = safety_factors[1] if condition.damaged else safety_factors[0]
    offset = heading = math.nan
    utilisation = {}
    if eq.converged:
        if not condition.damaged:
            offset = heading = 0.0
        elif intact is not None and intact.converged:
            offset = float(np.hypot(*(eq.state[3:5] - intact.state[3:5])))
            heading = float(eq.state[5] - intact.state[5])
        try:
            utilisation = line_utilisations(system, eq.state)
        except LineSolveError:
            utilisation = {}
    return ConditionResult(condition=condition, converged=eq.converged, reason=eq.message,
                           system=system, equilibrium=eq, offset=offset,
                           heading_change=heading, utilisation=utilisation,
                           allowed_utilisation=1.0 / factor)


def analyse_conditions(scenario: Scenario, conditions=None,
                       safety_factors=SAFETY_FACTORS) -> tuple:
    """Run :func:`analyse_condition` for the intact mooring and each condition.

    The conditions default to :func:`single_conditions`; the intact result comes first.
    """
    conditions = single_conditions(scenario) if conditions is None else tuple(conditions)
    intact = analyse_condition(scenario, INTACT, safety_factors=safety_factors)
    labels = intact.system.labels()
    out = [intact]
    for condition in conditions:
        if condition.damaged:
            out.append(analyse_condition(scenario, condition, intact.equilibrium, labels,
                                         safety_factors))
    return tuple(out)

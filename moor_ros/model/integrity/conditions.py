# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Failure conditions of a mooring and the one-line-damaged check (docs/model.md §11).

A **failed line** is broken at the fairlead: from then on it exerts nothing on the vessel, and
its chain and buoys leave the dynamics (the line is removed from the system). A **lost buoy**
has detached or flooded: its line hangs as one plain catenary of the line's total length between
anchor and fairlead. Anchors placed by the pretension rule stay where the intact design put
them (they keep referring to the scenario's design buoys).

A condition is applied to the raw scenario dictionary (:func:`damaged_raw`), so a damaged
scenario is validated like any other and re-publishes as YAML. States map between the intact
and a damaged system by their labels (:func:`map_state`).
"""

from dataclasses import dataclass
import math

from moor_ros.model.equilibrium import Equilibrium, find_equilibrium
from moor_ros.model.errors import LineSolveError, ScenarioError
from moor_ros.model.lines.report import line_report
from moor_ros.model.scenario import freeze_reference_design, parse, Scenario
from moor_ros.model.stability import Stability
from moor_ros.model.system import MooringSystem
import numpy as np

SAFETY_FACTORS = (1.67, 1.25)
"""Default safety factors on the breaking strength, intact and with one line damaged: the usual
factors of a dynamic mooring analysis (API RP 2SK practice; a quasi-static one uses 2.0 / 1.43).
The allowed utilisation is their inverse."""


@dataclass(frozen=True)
class Condition:
    """Which lines have failed and which lines have lost their buoys (names, sorted).

    Attributes:
        failed_lines: names of the lines broken at the fairlead.
        lost_buoys: names of the lines whose buoys have detached.
    """

    failed_lines: tuple = ()
    lost_buoys: tuple = ()

    def __post_init__(self):
        """Normalise to sorted tuples of names."""
        object.__setattr__(self, 'failed_lines', tuple(sorted(set(self.failed_lines))))
        object.__setattr__(self, 'lost_buoys', tuple(sorted(set(self.lost_buoys))))

    @property
    def damaged(self) -> bool:
        """Any line failed or buoy lost."""
        return bool(self.failed_lines or self.lost_buoys)

    @property
    def label(self) -> str:
        """Return the condition's name for people and ``/moor/integrity/condition``.

        E.g. ``intact``, ``line3 failed``, ``buoy on line1 lost`` (several joined by ``, ``).
        """
        parts = [f'{name} failed' for name in self.failed_lines]
        parts += [f'buoy on {name} lost' for name in self.lost_buoys]
        return ', '.join(parts) if parts else 'intact'

    @property
    def key(self) -> str:
        """For labelled arrays and JSON keys: ``intact``, ``line3_failed``, ``buoy_line1_lost``."""
        parts = [f'{name}_failed' for name in self.failed_lines]
        parts += [f'buoy_{name}_lost' for name in self.lost_buoys]
        return '+'.join(parts) if parts else 'intact'


INTACT = Condition()


def single_conditions(scenario: Scenario) -> tuple:
    """Intact, each single line failed, each single buoy-carrying line's buoys lost."""
    out = [INTACT]
    if len(scenario.lines) > 1:
        out += [Condition(failed_lines=(spec.name,)) for spec in scenario.lines]
    out += [Condition(lost_buoys=(spec.name,)) for spec in scenario.lines if spec.buoys]
    return tuple(out)


def check_condition(scenario: Scenario, condition: Condition) -> None:
    """Check that the condition fits the scenario.

    Raise :class:`ScenarioError` when the condition names an unknown line, a line without
    buoys among the lost buoys, or fails every line.
    """
    names = [spec.name for spec in scenario.lines]
    with_buoys = {spec.name for spec in scenario.lines if spec.buoys}
    for name in condition.failed_lines + condition.lost_buoys:
        if name not in names:
            raise ScenarioError(f'line {name!r}: not a line of scenario {scenario.name} '
                                f'(lines: {", ".join(names)})')
    for name in condition.lost_buoys:
        if name not in with_buoys:
            raise ScenarioError(f'lost buoy on {name!r}: that line carries no buoy')
    if len(condition.failed_lines) >= len(names):
        raise ScenarioError(f'failed lines {", ".join(condition.failed_lines)}: at least one '
                            f'line must remain')


def damaged_raw(raw: dict, condition: Condition) -> dict:
    """Return a copy of the raw scenario with the condition's lines removed and buoys taken off.

    The buoys a pretension was given for are kept as the anchors' reference design, so the
    anchors stay where the intact design placed them.
    """
    data = freeze_reference_design(raw)
    lines = []
    for line in data.get('lines') or []:
        name = str(line.get('name')) if isinstance(line, dict) else None
        if name in condition.failed_lines:
            continue
        if name in condition.lost_buoys:
            line['buoys'] = []
        lines.append(line)
    data['lines'] = lines
    return data


def damaged_scenario(scenario: Scenario, condition: Condition) -> Scenario:
    """Return the scenario in the given condition (the scenario itself when intact)."""
    if not condition.damaged:
        return scenario
    check_condition(scenario, condition)
    return parse(damaged_raw(scenario.source, condition))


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
    breaking strength; raises LineSolveError without a line solution.
    """
    sols, _ = system.solve_lines(state)
    out = {}
    for line, sol in zip(system.lines, sols):
        strength = line.chain.breaking_strength
        peak = max(max(seg.tension_a, seg.tension_b) for seg in sol.segments)
        out[line.name] = peak / strength if strength else math.nan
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

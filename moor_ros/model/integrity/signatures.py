# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""What each failure condition would look like on a vessel's sensors (its signature).

For every condition of :func:`~moor_ros.model.integrity.conditions.single_conditions`, under the
present current, the model gives the damaged mooring's equilibrium (region, margin, line
utilisation, offset from the intact equilibrium) and the transient that leads there: the damaged
system is integrated from the intact equilibrium (the state mapped by label: a failed line's buoys
and a lost buoy leave the state, the other buoys keep their names) and sampled as the vessel's
pose shift and every line's fairlead tension change.
The identifier (:mod:`moor_ros.model.integrity.identify`) compares the observed shift history with
these transients; comparing shifts rather than absolute positions is what survives the model's
errors.

Building the signatures of the paper systems takes about 3 s (the transients dominate), so the
monitor computes them in a worker process (:func:`moor_ros.model.integrity.fit.serve`).
"""

from dataclasses import dataclass
import math
import time

from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.errors import LineSolveError, ModelError
from moor_ros.model.integrate import Simulation
from moor_ros.model.integrity import reduced
from moor_ros.model.integrity.conditions import (analyse_conditions, fairlead_tensions, map_state,
                                                 most_loaded, SAFETY_FACTORS, single_conditions)
from moor_ros.model.scenario import Scenario
from moor_ros.model.system import MooringSystem
import numpy as np

MODELS = ('reduced', 'full')
"""The transient models of :func:`compute`."""
REGION_CODES = {'I': 1.0, 'II': 2.0, 'III': 3.0}
"""Region code of ``/moor/integrity/conditions`` (0: unknown or no equilibrium)."""


@dataclass(frozen=True)
class ConditionSummary:
    """The model's answer for one condition, as plain numbers (picklable, small).

    Attributes:
        key: the condition's key (``intact``, ``line3_failed``, ``line1_buoy2_lost``).
        label: its label (``intact``, ``line3 failed``, ``line1.buoy2 lost``).
        failed_lines: names of the failed lines.
        lost_buoys: names of the lost buoys (``line1.buoy2``, numbered from the anchor).
        converged: an equilibrium was found.
        reason: the equilibrium search's message.
        state: the equilibrium state (in the damaged system's layout).
        vessel: (x [m], y [m], yaw [rad]) at the equilibrium.
        offset: horizontal distance from the intact equilibrium [m].
        heading_change: yaw minus the intact equilibrium's [rad].
        region: ``I``, ``II``, ``III`` or ``unknown``.
        margin: stability margin [1/s] (NaN without equilibrium).
        utilisation: ``{line: tension / breaking strength}`` of the remaining lines.
        allowed_utilisation: 1 / safety factor of the condition.
    """

    key: str
    label: str
    failed_lines: tuple
    lost_buoys: tuple
    converged: bool
    reason: str
    state: np.ndarray
    vessel: tuple
    offset: float
    heading_change: float
    region: str
    margin: float
    utilisation: dict
    allowed_utilisation: float

    @property
    def damaged(self) -> bool:
        """Any line failed or buoy lost."""
        return bool(self.failed_lines or self.lost_buoys)

    @property
    def max_utilisation(self) -> tuple:
        """(line, utilisation) of the most loaded line; (None, NaN) when unknown."""
        return most_loaded(self.utilisation)


@dataclass(frozen=True)
class Signature:
    """The predicted transient of one condition, from the intact equilibrium.

    Attributes:
        summary: the condition's equilibrium and loads.
        times: sample times after the failure [s], shape (n,).
        pose: vessel (x, y, yaw) minus the intact equilibrium's [m, m, rad], shape (n, 3).
        tension: fairlead tension / intact fairlead tension - 1 per line of the intact system
            (-1 for a failed line), shape (n, n_lines).
        message: how the transient ended (whole duration, or why it stopped early).
    """

    summary: ConditionSummary
    times: np.ndarray
    pose: np.ndarray
    tension: np.ndarray
    message: str

    @property
    def peak_shift(self) -> np.ndarray:
        """Largest |shift| over the transient per component (x [m], y [m], yaw [rad])."""
        return np.abs(self.pose).max(axis=0)

    @property
    def peak_tension_change(self) -> float:
        """Largest |relative fairlead tension change| over the transient and the lines."""
        return float(np.abs(self.tension).max()) if self.tension.size else 0.0


@dataclass(frozen=True)
class Signatures:
    """The signatures of every condition under one current.

    Attributes:
        scenario_name: the scenario's name.
        current: (speed [m/s], direction [rad]) they were computed for.
        line_names: the intact scenario's lines, in order.
        intact_tensions: intact fairlead tensions [N], per line.
        items: one :class:`Signature` per condition, intact first.
        current_sensitivity: d(intact equilibrium x, y, yaw)/d(current x, y), shape (3, 2)
            [m / (m/s), rad / (m/s)], to correct observed shifts for a changing current.
        elapsed: wall time the computation took [s].
        wind_sensitivity: the intact equilibrium's (x, y, yaw) under the winds of a polar grid
            (directions, speeds, 3) (:func:`_wind_sensitivity`), less its pose under the
            scenario's wind, to correct observed shifts for a changing wind
            (:func:`wind_effect`); None: no correction.
        wind: (speed [m/s], direction [rad]) of the wind they were computed for.
        current_curvature: second derivatives of the intact (x, y, yaw) in the current (x, y),
            shape (3, 2, 2), so a current change of some tenths of m/s is predicted to second
            order (the hull's current load is quadratic in the speed); None: first order only.
        intact_dynamics: the intact mooring's linearised slow dynamics at its equilibrium, the
            (6, 6) Jacobian of (u', v', r', x', y', psi') with the buoys quasi-static
            (:mod:`~moor_ros.model.integrity.reduced`), for :class:`IntactResponse`; None when
            unstable or unavailable (the environment is then corrected quasi-statically).
        wind_dynamics: the same at the intact equilibria under the winds of the table's
            directions and :data:`WIND_DYNAMICS_SPEEDS`, shape (directions, speeds, 6, 6), the
            first calm; None: not linearised again in the wind.
        current_dynamics: d(intact_dynamics)/d(current x, y), shape (2, 6, 6), so the slow
            dynamics follow the current too (its damping grows with the speed); None: not.
    """

    scenario_name: str
    current: tuple
    line_names: tuple
    intact_tensions: np.ndarray
    items: tuple
    current_sensitivity: np.ndarray
    elapsed: float
    wind_sensitivity: np.ndarray = None
    wind: tuple = None
    current_curvature: np.ndarray = None
    intact_dynamics: np.ndarray = None
    wind_dynamics: np.ndarray = None
    current_dynamics: np.ndarray = None

    @property
    def intact(self) -> ConditionSummary:
        """The intact condition's summary."""
        return self.items[0].summary

    def by_key(self, key: str) -> Signature:
        """Return the signature of a condition key; KeyError when unknown."""
        for item in self.items:
            if item.summary.key == key:
                return item
        raise KeyError(key)


def summarise(result) -> ConditionSummary:
    """Summarise a :class:`~moor_ros.model.integrity.conditions.ConditionResult`."""
    st = result.stability
    c = result.condition
    return ConditionSummary(
        key=c.key, label=c.label, failed_lines=c.failed_lines, lost_buoys=c.lost_buoys,
        converged=result.converged, reason=result.reason,
        state=np.array(result.equilibrium.state, dtype=float), vessel=result.vessel,
        offset=result.offset, heading_change=result.heading_change,
        region=st.region if st is not None else 'unknown',
        margin=st.margin if st is not None else math.nan,
        utilisation=dict(result.utilisation), allowed_utilisation=result.allowed_utilisation)


def with_current(scenario: Scenario, speed: float, direction: float) -> Scenario:
    """Return the scenario under another current (speed [m/s], direction [rad], flowing toward)."""
    return scenario.with_values(current_speed=float(speed),
                                current_direction=math.degrees(direction))


def with_wind(scenario: Scenario, speed: float, direction: float) -> Scenario:
    """Return the scenario under another wind (speed [m/s], direction [rad], blowing toward)."""
    return scenario.with_values(wind_speed=float(speed), wind_direction=math.degrees(direction))


def _tension_changes(system, state, names, intact_tensions) -> np.ndarray:
    tensions = fairlead_tensions(system, state)
    out = np.full(len(names), -1.0)  # a line the system lacks has failed
    for k, name in enumerate(names):
        if name in tensions:
            out[k] = tensions[name] / intact_tensions[k] - 1.0
    return out


def transient(result, intact, names, intact_tensions, duration: float, interval: float,
              model: str = 'reduced'):
    """Predict one condition from the intact equilibrium; (times, pose, tension, message).

    ``model``: ``'reduced'`` (buoys quasi-static, :mod:`~moor_ros.model.integrity.reduced`) or
    ``'full'`` (every buoy a dynamic body).
    """
    if model == 'reduced':
        return _reduced_transient(result, intact, names, intact_tensions, duration, interval)
    system = result.system
    start = map_state(intact.system.labels(), system.labels(), intact.equilibrium.state)
    times = [0.0]
    pose = [start[3:6] - intact.equilibrium.state[3:6]]
    tension = [_tension_changes(system, start, names, intact_tensions)]
    message = 'integrated the whole duration'
    try:
        sim = Simulation(system, start)
        n = int(math.floor(duration / interval + 1e-9))
        for k in range(1, n + 1):
            state = sim.advance(k * interval, max_steps=5000)
            if sim.status != 'running' or sim.t < k * interval:
                message = sim.message or 'step limit reached'
                break
            times.append(k * interval)
            pose.append(state[3:6] - intact.equilibrium.state[3:6])
            tension.append(_tension_changes(system, state, names, intact_tensions))
    except LineSolveError as err:
        message = f'no transient: {err}'
    return np.array(times), np.array(pose), np.array(tension), message


def _reduced_transient(result, intact, names, intact_tensions, duration, interval):
    system = result.system
    start = map_state(intact.system.labels(), system.labels(), intact.equilibrium.state)
    stable = (result.converged and result.stability is not None
              and result.stability.region == 'I')
    times, states, tensions, message, _ = reduced.transient(
        system, start, duration, interval,
        equilibrium=result.equilibrium.state if stable else None)
    if not len(times):
        return (np.array([0.0]), (start[3:6] - intact.equilibrium.state[3:6])[None, :],
                _tension_changes(system, start, names, intact_tensions)[None, :], message)
    column = {name: k for k, name in enumerate(names)}
    present = [column[line.name] for line in system.lines]
    tension = np.full((len(times), len(names)), -1.0)  # a line the system lacks has failed
    tension[:, present] = tensions / intact_tensions[present] - 1.0
    return times, states[:, 3:6] - intact.equilibrium.state[3:6], tension, message


def compute(scenario: Scenario, duration: float = 3600.0, interval: float = 10.0,
            safety_factors=SAFETY_FACTORS, conditions=None, model: str = 'reduced') -> Signatures:
    """Return the signatures of every single-failure condition under the scenario's current.

    Args:
        scenario: the intact scenario, with the current to predict for.
        duration: length of each predicted transient [s].
        interval: its sampling interval [s].
        safety_factors: (intact, damaged) factors on the breaking strength.
        conditions: the conditions (default :func:`single_conditions`).
        model: ``'reduced'`` (default: buoys quasi-static, the vessel integrated alone,
            :mod:`~moor_ros.model.integrity.reduced`) or ``'full'`` (every buoy a dynamic body;
            minutes on a buoyed mooring).

    Raises:
        ModelError: the intact mooring has no equilibrium, or an unknown model.
    """
    if model not in MODELS:
        raise ModelError(f'model = {model!r}: must be one of {", ".join(MODELS)}')
    started = time.monotonic()
    conditions = single_conditions(scenario) if conditions is None else conditions
    results = analyse_conditions(scenario, conditions, safety_factors)
    intact = results[0]
    if not intact.converged:
        raise ModelError(f'the intact mooring has no equilibrium: {intact.reason}')
    names = tuple(line.name for line in intact.system.lines)
    tensions = fairlead_tensions(intact.system, intact.equilibrium.state)
    intact_tensions = np.array([tensions[name] for name in names])
    n_lines = len(names)
    items = [Signature(summarise(intact), np.array([0.0, duration]), np.zeros((2, 3)),
                       np.zeros((2, n_lines)), 'intact: no change')]
    for result in results[1:]:
        times, pose, tension, message = transient(result, intact, names, intact_tensions,
                                                  duration, interval, model)
        items.append(Signature(summarise(result), times, pose, tension, message))
    dynamics = _intact_dynamics(intact)
    current_dynamics = []
    sensitivity, curvature = _current_derivatives(scenario, intact, dynamics=current_dynamics
                                                  if dynamics is not None else None)
    wind_dynamics = []
    wind_table = _wind_sensitivity(scenario, intact, wind_dynamics if dynamics is not None
                                   else None)
    return Signatures(scenario_name=scenario.name,
                      current=(scenario.current_speed, scenario.current_direction),
                      line_names=names, intact_tensions=intact_tensions, items=tuple(items),
                      current_sensitivity=sensitivity,
                      wind_sensitivity=wind_table,
                      wind=(scenario.wind_speed, scenario.wind_direction),
                      current_curvature=curvature,
                      intact_dynamics=dynamics,
                      wind_dynamics=wind_dynamics[0] if wind_dynamics else None,
                      current_dynamics=current_dynamics[0] if current_dynamics else None,
                      elapsed=time.monotonic() - started)


EXPECTED_PER_CONDITION = (0.08, 0.005)
"""Seconds of one reduced transient over an hour: a constant and a share per line unit
(:func:`expected_seconds`; fitted to ``moor bench``'s signatures on paper-g2 and fpso)."""
EXPECTED_ANALYSIS = (0.03, 0.002)
"""Seconds of one condition's equilibrium and stability: a constant and a share per line unit."""


def _line_units(scenario: Scenario) -> int:
    """Return a measure of one evaluation's cost: pieces per line, doubled on a composite line."""
    units = 0
    for spec in scenario.lines:
        sections = max(1, len(spec.sections))
        pieces = sections + len(spec.buoys) + len(getattr(spec, 'clumps', ()) or ())
        units += pieces * (2 if sections > 1 else 1)
    return units


def expected_seconds(scenario: Scenario, duration: float = 3600.0) -> float:
    """Return a cheap estimate of :func:`compute`'s time [s] (reduced model, one core, idle).

    From the number of conditions and the lines' make-up only (nothing is solved): good to a
    factor of two, for the status while the signatures are computed.
    """
    units = _line_units(scenario)
    n = len(single_conditions(scenario))
    share = 0.3 + 0.7 * min(max(float(duration), 0.0), 3600.0) / 3600.0  # the tail is cheap
    per = EXPECTED_PER_CONDITION[0] + EXPECTED_PER_CONDITION[1] * units
    analysis = EXPECTED_ANALYSIS[0] + EXPECTED_ANALYSIS[1] * units
    return float((n - 1) * per * share + n * analysis)


CURRENT_STEP = 0.05
"""[m/s] step of the central differences of the intact pose in the current (x, y)."""


def _current_derivatives(scenario: Scenario, intact, step: float = CURRENT_STEP,
                         dynamics=None) -> tuple:
    """Return d(intact x, y, yaw)/d(current x, y) (3, 2) and the second derivatives (3, 2, 2).

    Central differences (five more equilibria); where one fails, the first derivative is
    one-sided and the second ones zero. ``dynamics``: a list that gets d(intact slow
    dynamics)/d(current x, y), shape (2, 6, 6), from the same equilibria (left empty when one
    fails or is unstable).
    """
    speed, direction = scenario.current_speed, scenario.current_direction
    cx, cy = speed * math.cos(direction), speed * math.sin(direction)
    base = intact.equilibrium.state[3:6]

    jacobians = []

    def pose(dx, dy, linearise=False):
        nx, ny = cx + dx, cy + dy
        system = MooringSystem(with_current(scenario, math.hypot(nx, ny), math.atan2(ny, nx)))
        eq = find_equilibrium(system, start=intact.equilibrium.state)
        if linearise:
            jacobians.append(_intact_dynamics(_Point(system, eq)) if eq.converged else None)
        return eq.state[3:6] - base if eq.converged else None

    first, second = np.zeros((3, 2)), np.zeros((3, 2, 2))
    units = ((step, 0.0), (0.0, step))
    linearise = dynamics is not None
    plus = [pose(*u, linearise) for u in units]
    minus = [pose(-u[0], -u[1], linearise) for u in units]
    if linearise and all(j is not None for j in jacobians):
        dynamics.append(np.array([(jacobians[k] - jacobians[2 + k]) / (2.0 * step)
                                  for k in range(2)]))
    for k in range(2):
        if plus[k] is not None and minus[k] is not None:
            first[:, k] = (plus[k] - minus[k]) / (2.0 * step)
            second[:, k, k] = (plus[k] + minus[k]) / step ** 2
        elif plus[k] is not None or minus[k] is not None:
            first[:, k] = plus[k] / step if plus[k] is not None else -minus[k] / step
    both = pose(step, step)
    if both is not None and all(p is not None for p in plus + minus):
        second[:, 0, 1] = second[:, 1, 0] = (both - plus[0] - plus[1]) / step ** 2
    return first, second


DYNAMICS_STEPS = (1e-3, 1e-3, 1e-6, 0.1, 0.1, 1e-4)
"""Central-difference steps of the slow dynamics in (u, v, r, x, y, psi)."""
DYNAMICS_FORCE_TOL = 1e-3
"""[N] residual force on a buoy at its balance in those differences."""


def _intact_dynamics(intact):
    """Return the intact slow dynamics' Jacobian (6, 6) at its equilibrium; None if unstable.

    Central differences of the reduced model's rates (:class:`.reduced.QuasiStatic`: the buoys
    balanced, moving along their slow manifold), so the damping of the buoys' and the lines'
    motion is in it (the Schur complement of the full Jacobian lacks that part: 26 % of the
    surge damping of paper-g2).
    """
    system = intact.system
    try:
        model = reduced.QuasiStatic(system, intact.equilibrium.state)
        z = np.asarray(intact.equilibrium.state, dtype=float)[:6]
        model.state(z)
        jacobian = np.zeros((6, 6))
        for k, h in enumerate(DYNAMICS_STEPS):
            dz = np.zeros(6)
            dz[k] = h
            rates = [system.evaluate(model.state(z + sign * dz, DYNAMICS_FORCE_TOL),
                                     jacobian=False).rates[:6] for sign in (1.0, -1.0)]
            jacobian[:, k] = (rates[0] - rates[1]) / (2.0 * h)
    except (LineSolveError, reduced._BuoysFailed):
        return None
    return jacobian if _modes(jacobian) is not None else None


def _modes(jacobian):
    """Return (eigenvalues, eigenvectors, their inverse) of stable dynamics, else None."""
    if jacobian is None:
        return None
    values, vectors = np.linalg.eig(np.asarray(jacobian, dtype=float))
    if not np.all(values.real < 0.0) or np.linalg.cond(vectors) > 1e8:
        return None  # unstable, marginal or defective: no dynamic prediction
    return values, vectors, np.linalg.inv(vectors)


WIND_SPEEDS = tuple(2.5 * k for k in range(11))  # [m/s] 0 ... 25 m/s, the table's speeds
WIND_DIRECTIONS = 24  # the table's directions, every 15 deg
WIND_DYNAMICS_SPEEDS = (0, 4, 8)  # indices of WIND_SPEEDS (0, 10, 20 m/s) where the intact
# slow dynamics are linearised again (:attr:`Signatures.wind_dynamics`)


def _wind_sensitivity(scenario: Scenario, intact, dynamics=None) -> np.ndarray:
    """Return the intact pose under winds of a polar grid, shape (directions, speeds, 3).

    The intact equilibrium's (x, y, yaw) under a wind of each of :data:`WIND_SPEEDS` toward
    each of :data:`WIND_DIRECTIONS` directions (from 0, counter-clockwise), less its pose
    under the scenario's own wind; continued along the speeds (a failed solve repeats the
    previous speed's pose). Zero without windage. A table, not a derivative: the response is
    far from linear even in the square of the wind (the vessel turns, and the relative wind
    angle with it: on paper-g2-ocimf 8 m/s toward 135 deg moves it 16 m in y, the sum of its
    two axes' responses 2 m).

    ``dynamics``: a list that gets the intact slow dynamics (:func:`_intact_dynamics`) at the
    equilibria of :data:`WIND_DYNAMICS_SPEEDS`, shape (directions, speeds, 6, 6), NaN where
    unstable (left empty without windage or when the calm one is unstable).
    """
    out = np.zeros((WIND_DIRECTIONS, len(WIND_SPEEDS), 3))
    if scenario.vessel.windage is None:
        return out
    jacobians = np.zeros((WIND_DIRECTIONS, len(WIND_DYNAMICS_SPEEDS), 6, 6))
    stable = True
    base = intact.equilibrium.state
    calm_system = MooringSystem(with_wind(scenario, 0.0, 0.0))
    calm = find_equilibrium(calm_system, start=base)
    start0 = calm.state if calm.converged else base
    if dynamics is not None:
        jacobian = _intact_dynamics(_Point(calm_system, calm)) if calm.converged else None
        stable = jacobian is not None
        jacobians[:, 0] = jacobian if stable else 0.0
    for i in range(WIND_DIRECTIONS):
        direction = 2.0 * math.pi * i / WIND_DIRECTIONS
        start = start0
        out[i, 0] = start0[3:6]
        for j, speed in enumerate(WIND_SPEEDS[1:], start=1):
            system = MooringSystem(with_wind(scenario, speed, direction))
            eq = find_equilibrium(system, start=start)
            out[i, j] = eq.state[3:6] if eq.converged else out[i, j - 1]
            start = eq.state if eq.converged else start
            if dynamics is not None and stable and j in WIND_DYNAMICS_SPEEDS:
                jacobian = _intact_dynamics(_Point(system, eq)) if eq.converged else None
                jacobians[i, WIND_DYNAMICS_SPEEDS.index(j)] = jacobian if jacobian is not None \
                    else math.nan  # unstable there (region II): not used
    if dynamics is not None and stable:
        dynamics.append(jacobians)
    return out - base[3:6]


@dataclass
class _Point:
    """An equilibrium with its system (as :func:`_intact_dynamics` takes the intact one)."""

    system: MooringSystem
    equilibrium: object


def _wind_pose(table: np.ndarray, wx: float, wy: float) -> np.ndarray:
    """Return the intact pose (less the signatures') under a wind (x, y) [m/s] from the table.

    Linear in the direction (periodic) and in the SQUARE of the speed (the load is quadratic in
    it: linear in the speed, the chord between 10 and 12.5 m/s overstates the move of a 1 m/s
    gust at 10 m/s by 7 %); beyond the last speed, its last secant in the square.
    """
    load = wx * wx + wy * wy
    n, speeds = table.shape[0], np.asarray(WIND_SPEEDS[:table.shape[1]])
    loads = speeds ** 2
    a = (math.atan2(wy, wx) % (2.0 * math.pi)) / (2.0 * math.pi) * n
    i = int(math.floor(a)) % n
    f = a - math.floor(a)
    column = (1.0 - f) * table[i] + f * table[(i + 1) % n]  # (speeds, 3)
    if load >= loads[-1]:
        slope = (column[-1] - column[-2]) / (loads[-1] - loads[-2])
        return column[-1] + slope * (load - loads[-1])
    return np.array([np.interp(load, loads, column[:, c]) for c in range(3)])


def _wind_jacobian(table: np.ndarray, wx: float, wy: float) -> np.ndarray:
    """Return the intact slow dynamics (6, 6) under a wind (x, y) [m/s] from their table.

    Bilinear in direction (periodic) and speed (:data:`WIND_DYNAMICS_SPEEDS`), the last speed's
    beyond it.
    """
    speeds = np.asarray([WIND_SPEEDS[k] for k in WIND_DYNAMICS_SPEEDS])
    n = table.shape[0]
    a = (math.atan2(wy, wx) % (2.0 * math.pi)) / (2.0 * math.pi) * n
    i = int(math.floor(a)) % n
    f = a - math.floor(a)
    column = (1.0 - f) * table[i] + f * table[(i + 1) % n]  # (speeds, 6, 6)
    speed = min(math.hypot(wx, wy), float(speeds[-1]))
    j = min(int(np.searchsorted(speeds, speed, side='right')) - 1, len(speeds) - 2)
    g = (speed - speeds[j]) / (speeds[j + 1] - speeds[j])
    return (1.0 - g) * column[j] + g * column[j + 1]


def wind_effect(signatures: Signatures, wind, baseline_wind, deadband: float) -> np.ndarray:
    """Return the intact pose change (x, y, yaw) a wind change from ``baseline_wind`` makes.

    ``wind``, ``baseline_wind``: (wx, wy, standard error) [m/s], filtered; zero when either is
    missing (NaN), the signatures carry no wind sensitivity, or the change is within the larger
    of ``deadband`` and five standard errors (noise is no change); a larger change counts less
    that band, as the current's does.
    """
    if signatures is None or signatures.wind_sensitivity is None or wind is None \
            or baseline_wind is None:
        return np.zeros(3)
    now, then = np.asarray(wind[:2], dtype=float), np.asarray(baseline_wind[:2], dtype=float)
    size = float(np.linalg.norm(now - then))
    band = max(deadband, 5.0 * math.hypot(wind[2], baseline_wind[2]))
    if not math.isfinite(size) or size <= band:
        return np.zeros(3)
    now = then + (now - then) * (1.0 - band / size)
    table = signatures.wind_sensitivity
    return _wind_pose(table, *now) - _wind_pose(table, *then)


def current_pose(signatures: Signatures, current) -> np.ndarray:
    """Return the intact pose change (x, y, yaw) from the signatures' current to ``current``.

    ``current``: (cx, cy) [m/s], toward; second order in the change when the signatures carry
    :attr:`Signatures.current_curvature`, first order otherwise.
    """
    speed, direction = signatures.current
    delta = np.asarray(current[:2], dtype=float) - (speed * math.cos(direction),
                                                    speed * math.sin(direction))
    out = np.asarray(signatures.current_sensitivity, dtype=float) @ delta
    if signatures.current_curvature is not None:
        out = out + 0.5 * np.einsum('ijk,j,k->i', signatures.current_curvature, delta, delta)
    return out


PLAY_ERRORS = 5.0 * math.sqrt(2.0)
"""Half-width of the play of a measured input, in standard errors of its filtered value (five
root-two: five standard errors of the difference of two independent filtered values)."""


class IntactResponse:
    """The intact mooring's predicted pose response to the measured environment, causally.

    Fed with the filtered measured environment (:meth:`step`, one history sample at a time),
    it returns where the INTACT vessel is expected to be, relative to where it was at the first
    sample: the quasi-static target (the intact equilibrium's change with the current, second
    order, and with the wind, from the wind table) followed with the vessel's slow dynamics,
    the intact system linearised at the signatures' equilibrium
    (:attr:`Signatures.intact_dynamics`): z' = A (z - z_target(t)), solved exactly over each
    step with the target held. It starts at rest at the first sample. Without the dynamics
    (unstable, or signatures without them) it is the quasi-static target itself.

    Noise is no change: each measured input (current, wind) drives the target only through a
    play (backlash) of half-width the larger of its deadband and five root-two standard errors
    of the filtered value, so a reading wandering within it moves nothing, and a real change
    counts less that width. The play acts on each component along and across the intact
    heading on its own: a current rising along the ship must not carry the across component's
    noise with it (paper-g2: 700 m of sway per m/s of cross current).

    The vessel feels the environment as it is, the identifier gets it through the monitor's
    low-pass filters (time constant tau: a 10 m/s wind rise over 10 minutes is measured some
    150 s late). The input of the dynamics is therefore the filter undone, the tracked value
    plus tau times its rate over the step (exact for a first-order filter; its noise, some
    0.2 m/s per 10 s step, is what the vessel's own slow dynamics average away). The
    quasi-static target alone (no dynamics) takes the filtered value.

    Args:
        signatures: the mooring's signatures (their sensitivities and dynamics).
        current_deadband: [m/s] play of the current.
        wind_deadband: [m/s] play of the wind.
        filter_time_constants: (current, wind) time constants of the filters the measured
            values come through [s] (0: taken as they are).
    """

    def __init__(self, signatures: Signatures, current_deadband: float, wind_deadband: float,
                 filter_time_constants=(0.0, 0.0)):
        self.signatures = signatures
        self._modes = _modes(signatures.intact_dynamics)
        self._bands = (current_deadband, wind_deadband)
        self._taus = tuple(float(v) for v in filter_time_constants)
        self._previous = [None, None]  # tracked values at the last step (the filters' rates)
        self._yaw0 = float(signatures.intact.vessel[2])
        self._tracked = [None, None]
        self._first = [None, None]  # each input's first tracked value: the reference
        self._t = None
        self._z = np.zeros(6)  # the state's change since the start

    def _play(self, environment):
        """Move the tracked current and wind with the measured ones (outside the play)."""
        for g in range(2):
            value = np.asarray(environment[3 * g:3 * g + 2], dtype=float)
            error = float(environment[3 * g + 2])
            if not np.all(np.isfinite(value)):
                continue
            if self._tracked[g] is None:
                self._tracked[g] = value.copy()
                self._first[g] = value.copy()
                continue
            noise = error if math.isfinite(error) else 0.0
            band = max(self._bands[g], PLAY_ERRORS * noise)
            c, s = math.cos(self._yaw0), math.sin(self._yaw0)
            gap = value - self._tracked[g]
            along, across = c * gap[0] + s * gap[1], -s * gap[0] + c * gap[1]
            along -= math.copysign(min(abs(along), band), along)
            across -= math.copysign(min(abs(across), band), across)
            self._tracked[g] = self._tracked[g] + (c * along - s * across,
                                                   s * along + c * across)

    def _equilibrium(self, inputs):
        """Return the intact equilibrium (u, v, r, x, y, yaw) under inputs less the signatures'."""
        sig = self.signatures
        pose = np.zeros(3)
        current, wind = inputs
        if current is not None:
            pose = pose + current_pose(sig, current)
        if wind is not None and sig.wind_sensitivity is not None:
            pose = pose + _wind_pose(sig.wind_sensitivity, *wind)
        out = np.zeros(6)
        out[3:6] = pose
        if current is not None:  # at rest over ground: the water flows past at -current
            c, s = math.cos(self._yaw0 + pose[2]), math.sin(self._yaw0 + pose[2])
            out[0] = -(c * current[0] + s * current[1])
            out[1] = s * current[0] - c * current[1]
        return out

    def _dynamics(self, inputs):
        """Return the modes of the slow dynamics under ``inputs`` (current, wind as felt).

        Linearised again with the wind (:attr:`Signatures.wind_dynamics`: a 10 m/s beam wind
        turns a head-on tanker by 7 deg and changes its sway and yaw damping by tens of per
        cent) and to first order in the current (:attr:`Signatures.current_dynamics`: the hull's
        damping grows with the speed); the intact ones where that is unstable or unknown.
        """
        sig = self.signatures
        if self._modes is None:
            return None
        table, (current, wind) = sig.wind_dynamics, inputs
        jacobian = sig.intact_dynamics
        if table is not None and wind is not None:
            jacobian = _wind_jacobian(table, *wind)
        if sig.current_dynamics is not None and current is not None:
            speed, direction = sig.current
            delta = np.asarray(current, dtype=float) - (speed * math.cos(direction),
                                                        speed * math.sin(direction))
            jacobian = jacobian + np.tensordot(delta, sig.current_dynamics, axes=1)
        if not np.all(np.isfinite(jacobian)):
            return self._modes
        modes = _modes(jacobian)
        return modes if modes is not None else self._modes

    def step(self, t: float, environment, commit: bool = True) -> np.ndarray:
        """Return the predicted intact pose change (x, y, yaw) at ``t`` [s] since the first step.

        ``environment``: (current x, y, its standard error, wind x, y, its standard error),
        filtered [m/s], NaN where not measured. ``commit`` False: a look ahead that leaves the
        state as it was (the present, between history samples).
        """
        def copy(values):
            return [None if v is None else v.copy() for v in values]

        kept = (copy(self._tracked), copy(self._first), copy(self._previous), self._t,
                self._z.copy())
        self._previous = copy(self._tracked)
        self._play(environment)
        dt = float(t) - self._t if self._t is not None else 0.0
        if self._modes is None or self._t is None or dt <= 0.0:
            self._z = self._equilibrium(self._tracked) - self._equilibrium(self._first)
        else:
            felt = [v if v is None or p is None else v + tau * (v - p) / dt
                    for v, p, tau in zip(self._tracked, self._previous, self._taus)]
            target = self._equilibrium(felt) - self._equilibrium(self._first)
            values, vectors, inverse = self._dynamics(felt)
            grow = np.exp(values * dt)
            self._z = target + np.real(vectors @ (grow * (inverse @ (self._z - target))))
        self._t = float(t)
        out = self._z[3:6].copy()
        if not commit:
            self._tracked, self._first, self._previous, self._t, self._z = kept
        return out

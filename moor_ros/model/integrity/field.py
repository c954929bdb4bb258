# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""A vessel in the field: the "real" moored vessel as its sensors see it.

The **truth** is the scenario as built, with its anchors pinned where the intact nominal design
placed them, optionally differing from the nominal model (:class:`ModelMismatch`: hull and chain
weight scales, a steady external load). :class:`FieldVessel` integrates the truth, lets lines
fail and buoys detach at any moment (:meth:`FieldVessel.fail`) and samples what a vessel's
sensors give (a :class:`~moor_ros.model.integrity.sample.SensorSample`): DGPS pose and velocity
over ground, a current meter and fairlead load cells, each with seeded Gaussian white noise
(:class:`SensorNoise`). Buoy positions are never sampled. The weather may vary slowly about
the scenario's (:class:`Weather`: seeded wind gusts and turning, a slowly varying current).
"""

import copy
from dataclasses import dataclass
import math

from moor_ros.model import errors
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.integrate import Simulation
from moor_ros.model.integrity.conditions import (check_condition, Condition, damaged_raw,
                                                 fairlead_tensions, INTACT, map_state)
from moor_ros.model.integrity.sample import SensorSample
from moor_ros.model.scenario import apply_overrides, parse
from moor_ros.model.system import MooringSystem
import numpy as np

HULL_COEFFICIENTS = ('x0', 'xvr', 'yv', 'yr', 'nv', 'nr', 'cross_flow_drag')
"""The hull coefficients :attr:`ModelMismatch.hull_scale` multiplies (the whole hull force)."""
LOAD_AXES = ('surge', 'sway', 'yaw')
MAX_ADVANCE_STEPS = 10 ** 6  # bound on integrator steps of one FieldVessel.advance


def _check_levels(owner, names, prefix: str, positive=()):
    """Refuse a level that is not a finite number >= 0 (> 0 for ``positive``; ModelError)."""
    for name in names:
        value = getattr(owner, name)
        low_ok = isinstance(value, (int, float)) and not isinstance(value, bool) and \
            math.isfinite(value) and (value > 0.0 if name in positive else value >= 0.0)
        if not low_ok:
            bound = '> 0' if name in positive else '>= 0'
            raise errors.ModelError(f'{prefix}.{name} = {value!r}: must be a finite number '
                                    f'{bound}')


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the sensors' Gaussian white noise, per sample and axis.

    Attributes:
        position: DGPS horizontal position, each of x and y [m].
        heading: gyro compass heading [deg].
        current: current meter, each of the two horizontal components [m/s].
        tension: fairlead load cells, relative to the line's intact fairlead tension at the
            start (the load cell's working range), so a failed line reads 0 plus noise [-].
        velocity: DGPS velocity over ground, each of surge and sway [m/s].
        yaw_rate: rate gyro [deg/s].
        wind: anemometer, each of the two horizontal components [m/s] (drawn from a stream of
            its own, so the other readings do not depend on it).
    """

    position: float = 1.0
    heading: float = 0.2
    current: float = 0.05
    tension: float = 0.02
    velocity: float = 0.02
    yaw_rate: float = 0.005
    wind: float = 0.5

    def __post_init__(self):
        """Refuse negative or non-finite levels (ModelError naming the level)."""
        _check_levels(self, ('position', 'heading', 'current', 'tension', 'velocity',
                             'yaw_rate', 'wind'), 'noise')


NO_NOISE = SensorNoise(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
WIND_STREAM = 20  # the anemometer's noise: numpy Generator seeded (seed, WIND_STREAM)


def noisy_sample(noise: SensorNoise, rng, t: float, pose, velocity, current, line_names=(),
                 tensions=None, ranges=None, wind=None, wind_rng=None) -> SensorSample:
    """Return what the sensors read of the true values at ``t``, with seeded Gaussian noise.

    The one noise model of the field vessel and of the MoorDyn-truth harness (test/truth/).
    Draws ``8 + len(line_names)`` standard normals from ``rng`` whether or not the load cells
    are read, so the sequence does not depend on them (x, y, heading, u, v, r, cx, cy, then
    one per line); the anemometer draws 2 from ``wind_rng``, a stream of its own.

    Args:
        noise: the noise levels.
        rng: the numpy Generator of the readings.
        t: sensor time [s].
        pose: true (x [m], y [m], psi [rad]).
        velocity: true velocity over ground, body frame (u, v [m/s], r [rad/s]).
        current: true current (cx, cy) [m/s].
        line_names: the nominal lines, in the order of their draws.
        tensions: ``{line: true fairlead tension [N]}`` (a line not in it reads 0 plus noise),
            or None: no load cells read (empty tensions).
        ranges: ``{line: load cell range [N]}``, the scale of :attr:`SensorNoise.tension`.
        wind: true wind (wx, wy) [m/s], read with ``wind_rng``; None: no anemometer.
        wind_rng: the anemometer's numpy Generator.
    """
    e = rng.standard_normal(8 + len(line_names))
    x, y, psi = pose
    u, v, r = velocity
    reading = (x + noise.position * e[0], y + noise.position * e[1],
               psi + math.radians(noise.heading) * e[2])
    over_ground = (u + noise.velocity * e[3], v + noise.velocity * e[4],
                   r + math.radians(noise.yaw_rate) * e[5])
    meter = (current[0] + noise.current * e[6], current[1] + noise.current * e[7])
    readings = {}
    if tensions is not None:
        for k, name in enumerate(line_names):
            readings[name] = float(tensions.get(name, 0.0)
                                   + noise.tension * ranges[name] * float(e[8 + k]))
    anemometer = None
    if wind is not None:
        w = wind_rng.standard_normal(2)
        anemometer = tuple(float(a) for a in (wind[0] + noise.wind * w[0],
                                              wind[1] + noise.wind * w[1]))
    return SensorSample(t=t, pose=tuple(float(a) for a in reading),
                        velocity=tuple(float(a) for a in over_ground),
                        current=tuple(float(a) for a in meter), tensions=readings,
                        wind=anemometer)


WEATHER_STREAM = 21  # the weather: numpy Generator seeded (seed, WEATHER_STREAM)


@dataclass(frozen=True)
class Weather:
    """A slowly varying wind and current about the scenario's, seeded (the field's weather).

    Each of wind speed, wind direction, current speed and current direction is the scenario's
    value plus an Ornstein-Uhlenbeck process (a first-order Markov process: Gaussian, standard
    deviation and integral time scale given, exponential autocorrelation), sampled exactly every
    ``step`` seconds and held in between; it starts at the scenario's value. For the wind speed
    this is the low-frequency end of a gust spectrum (API RP 2A / NPD's, the band that moves a
    moored vessel) reduced to its variance and integral time scale; the directions turn as
    random walks held to their mean. The numbers are the run's options (docs/validation.md,
    "Slowly varying weather"), none here.

    Attributes:
        gust: standard deviation of the wind speed as a share of its mean (the turbulence
            intensity of the slow gusts) [-].
        gust_time: integral time scale of the wind speed [s].
        turn: standard deviation of the wind direction [deg].
        turn_time: its integral time scale [s].
        current: standard deviation of the current speed [m/s].
        current_turn: standard deviation of the current direction [deg].
        current_time: integral time scale of both [s].
        step: the truth's weather changes this often [s] (each change restarts its integration).
    """

    gust: float = 0.0
    gust_time: float = 100.0
    turn: float = 0.0
    turn_time: float = 1800.0
    current: float = 0.0
    current_turn: float = 0.0
    current_time: float = 3600.0
    step: float = 20.0

    def __post_init__(self):
        """Refuse negative levels and non-positive times (ModelError naming the value)."""
        levels = ('gust', 'turn', 'current', 'current_turn')
        _check_levels(self, tuple(self.__dict__), 'weather',
                      positive=tuple(n for n in self.__dict__ if n not in levels))

    @property
    def steady(self) -> bool:
        """Nothing varies."""
        return not (self.gust or self.turn or self.current or self.current_turn)


class WeatherSeries:
    """The seeded weather of one run: canonical values at any time, held per step.

    Args:
        weather: the variation.
        scenario: the nominal scenario (its wind and current are the means).
        seed: the run's seed (a stream of its own: the sensor noise does not depend on it).
    """

    def __init__(self, weather: Weather, scenario, seed: int = 0):
        self.weather = weather
        self._rng = np.random.default_rng((seed, WEATHER_STREAM))
        self._mean = np.array([scenario.wind_speed, math.degrees(scenario.wind_direction),
                               scenario.current_speed, math.degrees(scenario.current_direction)])
        w = weather
        self._sd = np.array([w.gust * scenario.wind_speed, w.turn, w.current, w.current_turn])
        times = np.array([w.gust_time, w.turn_time, w.current_time, w.current_time])
        self._keep = np.exp(-w.step / times)
        self._new = self._sd * np.sqrt(1.0 - self._keep ** 2)
        self._values = [np.zeros(4)]

    def values(self, t: float) -> dict:
        """Return the canonical values at ``t`` [s] (wind_speed, wind_direction [deg], ...)."""
        k = max(int(math.floor(t / self.weather.step + 1e-9)), 0)
        while len(self._values) <= k:
            x = self._values[-1] * self._keep + self._new * self._rng.standard_normal(4)
            self._values.append(x)
        x = self._mean + self._values[k]
        return {'wind_speed': max(float(x[0]), 0.0), 'wind_direction': float(x[1]),
                'current_speed': max(float(x[2]), 0.0), 'current_direction': float(x[3])}

    def raw(self, raw: dict, t: float) -> dict:
        """Return the raw scenario under the weather at ``t`` [s]."""
        return apply_overrides(raw, self.values(t))


@dataclass(frozen=True)
class ModelMismatch:
    """How the real vessel differs from the nominal model.

    Attributes:
        hull_scale: factor on every hull coefficient (:data:`HULL_COEFFICIENTS`) [-], > 0.
        chain_weight_scale: factor on every chain's weight in water [-], > 0.
        external_load: steady load added to the scenario's (surge [N], sway [N], yaw [N m]),
            body frame.
    """

    hull_scale: float = 1.0
    chain_weight_scale: float = 1.0
    external_load: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        """Normalise the load to a float triple; refuse non-positive scales (ModelError)."""
        for name in ('hull_scale', 'chain_weight_scale'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise errors.ModelError(f'model_error.{name} = {value!r}: must be a finite '
                                        f'number > 0')
        load = tuple(float(v) for v in self.external_load)
        if len(load) != 3 or not all(math.isfinite(v) for v in load):
            raise errors.ModelError(f'model_error.external_load = {self.external_load!r}: '
                                    f'must be three finite numbers (surge, sway, yaw)')
        object.__setattr__(self, 'external_load', load)

    @property
    def none(self) -> bool:
        """The truth is the nominal model."""
        return (self.hull_scale == 1.0 and self.chain_weight_scale == 1.0
                and not any(self.external_load))


def _mapping(data, key):
    if not isinstance(data.get(key), dict):
        data[key] = {}
    return data[key]


def truth_raw(raw: dict, model_error: ModelMismatch = ModelMismatch()) -> dict:
    """Return the raw scenario of the real vessel.

    A copy of ``raw`` with every anchor pinned at the nominal intact position
    (``anchor.position``), the hull coefficients times ``hull_scale``, the weights of every line
    type (``chains`` and ``line_types``) times ``chain_weight_scale`` and the external load
    added to the vessel's.

    Raises:
        ScenarioError: the nominal scenario is invalid.
    """
    nominal = MooringSystem(parse(raw))
    data = copy.deepcopy(raw)
    for line, built in zip(data['lines'], nominal.lines):
        line['anchor'] = {'position': [float(c) for c in built.anchor]}
    vessel = data['vessel']
    hull = vessel['hull']
    for key in HULL_COEFFICIENTS:
        if key in hull:  # the ocimf model needs none of them
            hull[key] = float(hull[key]) * model_error.hull_scale
    table = hull.get('ocimf')
    if isinstance(table, dict):  # its forces are linear in every column but the angles
        for key, value in table.items():
            if isinstance(value, list) and key != 'angles':
                table[key] = [float(v) * model_error.hull_scale for v in value]
            elif key == 'yaw_cross_flow_drag' and value is not None:
                table[key] = float(value) * model_error.hull_scale
    for key in ('chains', 'line_types'):  # every line type, legacy or new
        for name, chain in (data.get(key) or {}).items():
            if not str(name).startswith('x-'):
                chain['weight'] = float(chain['weight']) * model_error.chain_weight_scale
    load = _mapping(vessel, 'external_load')
    for axis, extra in zip(LOAD_AXES, model_error.external_load):
        load[axis] = float(load.get(axis) or 0.0) + extra
    parse(data)  # the scaled truth is validated like any scenario
    return data


def combined(condition: Condition, more: Condition) -> Condition:
    """Both conditions' damage together (:meth:`Condition.union`)."""
    return condition.union(more)


def next_condition(scenario, present: Condition, parameters: dict) -> Condition:
    """Return the condition that the live damage parameters ask for.

    Args:
        scenario: the nominal scenario.
        present: the condition the mooring is in.
        parameters: ``{parameter: [line names]}`` of
            :meth:`~moor_ros.model.integrity.conditions.Condition.parameter_names` (empty
            names ignored).

    Raises:
        ScenarioError: an unknown line, a line without buoys, every line failed, or a name
            removed again (a broken line or a lost buoy does not come back).
    """
    wanted = check_condition(scenario, Condition.from_parameters(parameters))
    healed = present.without(wanted)
    if healed.damaged:
        raise errors.ScenarioError(f'{healed.label}: damage cannot be undone (a broken '
                                   f'line does not heal; restart the simulator for an intact '
                                   f'mooring)')
    return wanted


@dataclass(frozen=True)
class Restart:
    """A checked change of the field vessel, ready for :meth:`FieldVessel.apply`."""

    raw: dict
    condition: Condition
    system: MooringSystem
    simulation: Simulation


class FieldVessel:
    """The real vessel: integrates the truth and samples its sensors.

    Args:
        raw: the nominal raw scenario (canonical overrides applied).
        model_error: how the truth differs from the nominal model.
        noise: the sensors' noise levels.
        seed: seed of the noise (numpy Generator); equal seeds give equal samples.
        offset: ``{state label: value}`` added to the truth's equilibrium at the start.
        t0: time of the start [s].

    Raises:
        ModelError: an invalid scenario, no equilibrium of the truth, or a bad offset.
    """

    def __init__(self, raw: dict, model_error: ModelMismatch = ModelMismatch(),
                 noise: SensorNoise = SensorNoise(), seed: int = 0, offset=None,
                 t0: float = 0.0):
        self.model_error = model_error
        self.noise = noise
        self._rng = np.random.default_rng(seed)
        self._wind_rng = np.random.default_rng((seed, WIND_STREAM))
        self.raw = copy.deepcopy(raw)
        self.nominal = parse(self.raw)
        self.line_names = tuple(spec.name for spec in self.nominal.lines)
        self.condition = INTACT
        self.failure = None
        self._weather = None  # the canonical values of the weather followed (:meth:`follow`)
        self._weather_base = None  # the raw scenario the weather is applied to
        system = MooringSystem(parse(truth_raw(self.raw, model_error)))
        eq = find_equilibrium(system)
        if not eq.converged:
            raise errors.ModelError(f'the real vessel has no equilibrium to start from: '
                                    f'{eq.message}')
        state = eq.state.copy()
        labels = system.labels()
        for label, value in (offset or {}).items():
            if label not in labels or not math.isfinite(value):
                raise errors.ModelError(f'offset {label}={value!r}: needs a state label '
                                        f'({", ".join(labels[:6])}, ...) and a finite number')
            state[labels.index(label)] += value
        self._range = fairlead_tensions(system, eq.state)  # the load cells' working range
        self.system = system
        self._t, self._state = float(t0), state
        self._sim = self._simulation(system, state)
        self._steps0 = 0

    # --- state ---------------------------------------------------------------------------

    @property
    def t(self) -> float:
        """Time of :attr:`state` [s]."""
        return self._t

    @property
    def state(self) -> np.ndarray:
        """The truth's state at :attr:`t` (a copy; labels of :attr:`system`)."""
        return self._state.copy()

    @property
    def status(self) -> str:
        """``running`` or ``failed`` (integration stopped, see :attr:`failure`)."""
        return 'running' if self.failure is None else 'failed'

    @property
    def message(self) -> str:
        """Why integration stopped ('' while running)."""
        return self.failure or ''

    @property
    def n_steps(self) -> int:
        """Integrator steps since the start [-]."""
        return self._steps0 + self._sim.n_steps

    def _simulation(self, system, state):
        try:
            system.solve_lines(state)
            return Simulation(system, state, self._t)
        except errors.ModelError as err:
            raise errors.ModelError(f'cannot integrate from the present state: {err}') from None

    def advance(self, t: float, max_steps: int = MAX_ADVANCE_STEPS) -> np.ndarray:
        """Integrate to ``t`` [s] (at most ``max_steps`` steps); returns the state there.

        When the step bound ends it early, :attr:`t` stays where it was; when integration
        fails, :attr:`failure` says why and the state stays at the last good time.
        """
        if self.failure is not None or t <= self._t:
            return self.state
        state = self._sim.advance(t, max_steps=max_steps)
        if self._sim.status != 'running':
            self.failure = self._sim.message
        elif self._sim.t >= t:
            self._t, self._state = float(t), np.asarray(state, dtype=float)
        return self.state

    # --- failures and live changes -------------------------------------------------------

    def prepare(self, condition: Condition = None, raw: dict = None) -> Restart:
        """Check a change and build its integration from the present state.

        The present state is mapped by label. The change: the total ``condition`` (default: as
        now) and a new nominal ``raw`` (default: as now, e.g. a changed current). Nothing
        changes until :meth:`apply`.

        Raises:
            ModelError: an impossible condition or scenario, or no line solution from the
                present state.
        """
        condition = self.condition if condition is None else condition
        raw = self.raw if raw is None else copy.deepcopy(raw)
        nominal = parse(raw) if raw is not self.raw else self.nominal
        if [spec.name for spec in nominal.lines] != list(self.line_names):
            raise errors.ScenarioError('the lines of a field vessel cannot change')
        condition = check_condition(nominal, condition)
        system = MooringSystem(parse(damaged_raw(truth_raw(raw, self.model_error), condition)))
        state = map_state(self.system.labels(), system.labels(), self._state)
        return Restart(raw, condition, system, self._simulation(system, state))

    def apply(self, restart: Restart) -> None:
        """Continue with a prepared change (from the time it was prepared at)."""
        if restart.raw is not self.raw:
            self.nominal = parse(restart.raw)
        self._steps0 += self._sim.n_steps
        self.raw, self.condition, self.system, self._sim = (restart.raw, restart.condition,
                                                            restart.system, restart.simulation)
        self._state = restart.simulation.state
        self.failure = None

    def follow(self, series: WeatherSeries, t: float) -> bool:
        """Take the weather of ``series`` at ``t`` [s] when it changed; returns whether it did.

        The lines, the damage and the state stay; the scenario's wind and current change (a
        restart of the integration, as :meth:`prepare` and :meth:`apply`).
        """
        values = series.values(t)
        if values == self._weather:
            return False
        if self._weather_base is None:
            self._weather_base = copy.deepcopy(self.raw)
        self._weather = values
        self.apply(self.prepare(raw=apply_overrides(self._weather_base, values)))
        return True

    def fail(self, condition: Condition) -> None:
        """Fail the condition's lines and drop its buoys, now, in addition to earlier damage.

        Raises:
            ModelError: unknown names, every line failed, or no line solution afterwards.
        """
        self.apply(self.prepare(combined(self.condition, condition)))

    # --- sensors -------------------------------------------------------------------------

    def sample(self, tensions: bool = True) -> SensorSample:
        """Return the sensors' readings at :attr:`t`.

        With seeded Gaussian noise; the same number of draws with or without ``tensions``, so
        the sequence does not depend on it.
        """
        x = self._state
        psi = float(x[5])
        c, s = math.cos(psi), math.sin(psi)
        cx, cy = float(self.system.current[0]), float(self.system.current[1])
        scenario = self.system.scenario
        wind = (scenario.wind_speed * math.cos(scenario.wind_direction),
                scenario.wind_speed * math.sin(scenario.wind_direction))
        true = dict(zip((line.name for line in self.system.lines),
                        self.system.fairlead_tensions(x))) if tensions else None
        return noisy_sample(self.noise, self._rng, self._t, (float(x[3]), float(x[4]), psi),
                            (float(x[0]) + c * cx + s * cy, float(x[1]) - s * cx + c * cy,
                             float(x[2])), (cx, cy), self.line_names, true, self._range,
                            wind, self._wind_rng)

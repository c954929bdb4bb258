# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor field-eval`: the integrity identification on a simulated vessel, without ROS.

Each run integrates a :class:`~moor_ros.model.integrity.field.FieldVessel` (noise, model error,
failures injected at given times), samples its sensors at ``--rate`` and runs the monitor's own
integrity policy (:class:`moor_ros.monitor.integrity.Integrity`, driven by
:func:`~moor_ros.monitor.integrity.replay`) on them: the measured current through a
:class:`~moor_ros.model.integrity.lowpass.LowPass` of ``current_time_constant`` (the filtered
current is what the identifier gets), the signatures of the NOMINAL scenario under that filtered
current (computed in this process, :class:`~moor_ros.monitor.integrity.InProcess`, when the
policy asks for them), ``heading_length`` half the hull length, a verdict every
:data:`~moor_ros.monitor.integrity.UPDATE_INTERVAL` seconds of sensor time. The outcome of a run
(:func:`run_one`) is compared with what was injected.
"""

import dataclasses
import math
import time

from moor_ros.model.errors import ModelError, ScenarioError
from moor_ros.model.integrity.conditions import INTACT, single_conditions
from moor_ros.model.integrity.field import (FieldVessel, ModelMismatch, SensorNoise, Weather,
                                            WeatherSeries)
from moor_ros.model.integrity.lowpass import LowPass
from moor_ros.model.integrity.sample import filter_current, filter_wind
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.integrity.signatures import with_current
from moor_ros.monitor.current import CURRENT_TIME_CONSTANT, WIND_TIME_CONSTANT
from moor_ros.monitor.integrity import InProcess, Integrity, replay
from moor_ros.tools.demo_field import Injection

MODEL_ERROR_KEYS = ('hull', 'weight', 'surge', 'sway', 'yaw')
WEATHER_KEYS = tuple(f.name for f in dataclasses.fields(Weather))


def _key_values(option: str, text: str, plain: str, keys) -> dict:
    """Parse an option's ``KEY=VALUE,...`` value into ``{key: float}``.

    Raises:
        ScenarioError: a malformed item, a key not in ``keys`` or a bad number (one line,
            naming the option; ``plain`` is the option's one-word alternative).
    """
    values = {}
    for item in text.split(','):
        key, sep, value = item.partition('=')
        key = key.strip()
        if not sep or key not in keys:
            raise ScenarioError(f'{option} {text!r}: expected {plain} or KEY=VALUE,... with '
                                f'KEY one of {", ".join(keys)}')
        try:
            values[key] = float(value)
        except ValueError:
            raise ScenarioError(f'{option} {text!r}: {value.strip()!r} is not a '
                                f'number') from None
    return values


def parse_model_error(text: str) -> ModelMismatch:
    """Parse the ``--model-error`` value.

    ``none`` or ``hull=1.15,weight=0.85,surge=50e3,sway=30e3,yaw=0`` (any subset; hull and
    weight are factors [-], surge/sway [N] and yaw [N m] a steady body-frame load).

    Raises:
        ScenarioError: a malformed item, an unknown key or a bad number (one-line reason).
    """
    if text.strip().lower() == 'none':
        return ModelMismatch()
    values = {'hull': 1.0, 'weight': 1.0, 'surge': 0.0, 'sway': 0.0, 'yaw': 0.0}
    values.update(_key_values('--model-error', text, 'none', MODEL_ERROR_KEYS))
    try:
        return ModelMismatch(values['hull'], values['weight'],
                             (values['surge'], values['sway'], values['yaw']))
    except ValueError as err:
        raise ScenarioError(f'--model-error {text!r}: {err}') from None


def model_error_text(error: ModelMismatch) -> str:
    """Return the ``--model-error`` spelling of a model error."""
    if error.none:
        return 'none'
    surge, sway, yaw = error.external_load
    return (f'hull={error.hull_scale:g},weight={error.chain_weight_scale:g},surge={surge:g},'
            f'sway={sway:g},yaw={yaw:g}')


def parse_weather(text: str) -> Weather:
    """Parse the ``--weather`` value.

    ``steady`` or ``gust=0.1,gust_time=100,turn=10,turn_time=1800,current=0.05,
    current_turn=5,current_time=3600,step=20`` (any subset; :class:`Weather`'s fields).

    Raises:
        ScenarioError: a malformed item, an unknown key or a bad number (one-line reason).
    """
    if text.strip().lower() == 'steady':
        return Weather()
    values = _key_values('--weather', text, 'steady', WEATHER_KEYS)
    try:
        return Weather(**values)
    except ModelError as err:
        raise ScenarioError(f'--weather {text!r}: {err}') from None


def weather_text(weather: Weather) -> str:
    """Return the ``--weather`` spelling of a weather."""
    if weather.steady:
        return 'steady'
    return ','.join(f'{k}={getattr(weather, k):g}' for k in WEATHER_KEYS)


def every_single_failure(scenario, at_s: float) -> tuple:
    """One injection list per single line failure and single buoy loss, at ``at_s`` [s]."""
    return tuple((Injection(at_s, c, c),) for c in single_conditions(scenario) if c.damaged)


@dataclasses.dataclass(frozen=True)
class RunSettings:
    """What every run of one evaluation shares.

    Attributes:
        duration: simulated time per run [s].
        rate: sensor sampling rate [Hz].
        model_error: how the real vessel differs from the model.
        noise: the sensors' noise.
        load_cells: fairlead tensions reach the identifier.
        seed: noise seed (and the weather's).
        weather: how wind and current vary about the scenario's (seeded with ``seed``).
    """

    duration: float
    rate: float
    model_error: ModelMismatch = ModelMismatch()
    noise: SensorNoise = SensorNoise()
    load_cells: bool = True
    seed: int = 0
    weather: Weather = Weather()


@dataclasses.dataclass(frozen=True)
class RunResult:
    """The outcome of one run (times are sensor times [s]).

    Attributes:
        injected: ``[(at_s, whole condition label from then on)]``; empty for an intact run.
        true_condition: the mooring's condition at the end (label).
        identified: the verdict's condition label, or None.
        correct: the verdict names the true condition at its time (False when none).
        first_reached: the verdict's first_reached (NaN when none).
        declared: the update at which the state became ``identified`` (NaN when none).
        delay: declared minus the time of the injection it identified (NaN when none).
        false_identifications: verdicts naming a wrong condition.
        events: times the state entered ``event`` (a shift or tension change beyond the
            tolerance).
        first_event: sensor time of the first of them (NaN when none).
        event_time: the identifier's event time at the end (NaN when none).
        final_state: the identifier's state at the end.
        final_message: its message at the end.
        residual_true: the true condition's residual at the end (NaN before an event).
        runner_up: (key, residual) of the best other condition at the end.
        best_two: the two smallest residuals at the end, ``[(key, residual)]``.
        undetectable: keys the identifier calls undetectable.
        candidates: keys of the conditions consistent with the data at the end.
        located: not identified, but at the end the identifier locates the damage on the true
            condition's lines (:attr:`Verdict.located`: e.g. ``line3 failed`` and ``line3.buoy1
            lost`` not told apart by the sensors): the damaged line is known, not what failed.
        seed: the noise seed of the run.
        signature_currents: ``[(t, speed [m/s], direction [deg])]`` of each computation.
        simulated: simulated time reached [s].
        failure: why the integration stopped early ('' when it did not).
        wall: wall time of the run [s].
        state_time: sensor time spent in each state [s], ``{state: seconds}`` (each update's
            state held until the next): how quiet a run was, beyond its count of events.
    """

    injected: tuple
    true_condition: str
    identified: str
    correct: bool
    first_reached: float
    declared: float
    delay: float
    false_identifications: int
    events: int
    first_event: float
    event_time: float
    final_state: str
    final_message: str
    residual_true: float
    runner_up: tuple
    best_two: tuple
    undetectable: tuple
    candidates: tuple
    located: bool
    seed: int
    signature_currents: tuple
    simulated: float
    failure: str
    wall: float
    state_time: dict = dataclasses.field(default_factory=dict)


def _truth(injections, t):
    at_s, condition = None, INTACT
    for item in injections:
        if item.at_s <= t:
            at_s, condition = item.at_s, item.condition
    return at_s, condition


def _samples(vessel, injections, settings, current_filter, weather=None):
    """Yield the field vessel's samples, failing each injection at its time.

    At ``settings.rate`` with the FILTERED current; each injection fails at the first sample at
    or after its time; the truth follows ``weather`` (a :class:`WeatherSeries`) when given.
    """
    pending = list(injections)
    wind_filter = LowPass(WIND_TIME_CONSTANT)  # the anemometer, filtered as the monitor does
    n = int(math.floor(settings.duration * settings.rate + 1e-9))
    for k in range(n + 1):
        t = k / settings.rate
        vessel.advance(t)
        if vessel.failure is not None or vessel.t < t:
            return
        while pending and pending[0].at_s <= t:
            vessel.fail(pending.pop(0).added)
        if weather is not None:
            vessel.follow(weather, t)
        yield filter_wind(filter_current(vessel.sample(tensions=settings.load_cells),
                                         current_filter), wind_filter)


def _current(sample) -> tuple:
    """Return (speed [m/s], direction [rad]) of a sample's (filtered) current."""
    cx, cy = sample.current
    return math.hypot(cx, cy), math.atan2(cy, cx)


def run_one(scenario, injections, settings: RunSettings) -> RunResult:
    """Run the field vessel with ``injections`` once and identify it from its sensors.

    ``injections``: :class:`Injection` objects in time order. The signatures are cached for the
    whole process (:class:`~moor_ros.monitor.integrity.InProcess`): runs of one scenario share
    them.

    Raises:
        ModelError: the real vessel has no equilibrium or a failure cannot be applied.
    """
    started = time.monotonic()
    vessel = FieldVessel(scenario.source, settings.model_error, settings.noise, settings.seed)
    integrity = Integrity(compute=InProcess)
    integrity.use(scenario, IdentifySettings(heading_length=0.5 * scenario.vessel.hull.length))
    current_filter = LowPass(CURRENT_TIME_CONSTANT)
    computed, verdict, t, state_time = [], None, 0.0, {}
    declared, previous, false, events, first_event = math.nan, None, 0, 0, math.nan
    identified, correct, delay = None, False, math.nan
    weather = None if settings.weather.steady else \
        WeatherSeries(settings.weather, scenario, settings.seed)
    for sample, verdict, requested in replay(
            integrity, _samples(vessel, injections, settings, current_filter, weather),
            lambda sample: with_current(scenario, *_current(sample))):
        if previous is not None:
            state_time[previous] = state_time.get(previous, 0.0) + sample.t - t
        t = sample.t
        if verdict.state == 'identified' and previous != 'identified':
            declared = t
            identified = verdict.label
            since, condition = _truth(injections, verdict.first_reached)
            correct = verdict.label == condition.label and condition.damaged
            if correct:
                delay = t - since
            else:
                false += 1
        if verdict.state == 'event' and previous != 'event':
            events += 1
            first_event = t if events == 1 else first_event
        previous = verdict.state
        if requested:
            speed, direction = _current(sample)
            computed.append((t, speed, math.degrees(direction)))
    _, truth = _truth(injections, vessel.t)
    residuals = verdict.residuals if verdict is not None else {}
    ranked = sorted(((k, r) for k, r in residuals.items() if math.isfinite(r)),
                    key=lambda kv: kv[1])
    others = [kv for kv in ranked if kv[0] != truth.key]
    candidates = tuple(verdict.candidates) if verdict is not None else ()
    return RunResult(
        injected=tuple((i.at_s, i.condition.label) for i in injections),
        true_condition=truth.label, identified=identified, correct=correct,
        first_reached=verdict.first_reached if verdict is not None else math.nan,
        declared=declared, delay=delay, false_identifications=false, events=events,
        first_event=first_event,
        event_time=verdict.event_time if verdict is not None else math.nan,
        final_state=verdict.state if verdict is not None else 'learning',
        final_message=verdict.message if verdict is not None else '',
        residual_true=residuals.get(truth.key, math.nan),
        runner_up=others[0] if others else (None, math.nan), best_two=tuple(ranked[:2]),
        undetectable=tuple(sorted(verdict.undetectable)) if verdict is not None else (),
        candidates=candidates, located=not correct and _located(verdict, truth),
        seed=settings.seed, signature_currents=tuple(computed), simulated=vessel.t,
        failure=vessel.failure or '',
        wall=time.monotonic() - started, state_time=state_time)


def _located(verdict, truth) -> bool:
    """Return whether the final verdict locates the damage on the truth's lines."""
    if verdict is None or not truth.damaged or not verdict.located:
        return False
    lines = set(truth.failed_lines) | {b.split('.')[0] for b in truth.lost_buoys}
    return set(verdict.located) == lines


def _num(value):
    return None if value is None or (isinstance(value, float) and not math.isfinite(value)) \
        else value


def result_dict(result: RunResult) -> dict:
    """Return a run as plain JSON types (NaN as null)."""
    doc = dataclasses.asdict(result)
    doc['injected'] = [{'at_s': at, 'condition': c} for at, c in result.injected]
    doc['runner_up'] = {'key': result.runner_up[0], 'residual': _num(result.runner_up[1])}
    doc['best_two'] = [{'key': k, 'residual': _num(r)} for k, r in result.best_two]
    doc['signature_currents'] = [{'t_s': t, 'speed': s, 'direction_deg': d}
                                 for t, s, d in result.signature_currents]
    doc['undetectable'] = list(result.undetectable)
    doc['candidates'] = list(result.candidates)
    return {k: _num(v) if isinstance(v, float) else v for k, v in doc.items()}


def number_text(value, fmt: str = '.0f') -> str:
    """Format a number for the table; ``-`` for None or a non-finite one."""
    return '-' if value is None or not math.isfinite(value) else format(value, fmt)


def run_line(result: RunResult) -> str:
    """One line of the summary table."""
    f = number_text
    injected = ', '.join(f'{c}@{at:g}' for at, c in result.injected) or 'intact'
    runner = f'{result.runner_up[0]} {f(result.runner_up[1], ".2f")}' \
        if result.runner_up[0] else '-'
    ok = '-' if not result.injected else (  # an intact run has nothing to identify
        'yes' if result.correct else ('loc' if result.located else 'no'))
    return (f'{injected:<26} {result.identified or "-":<20} {ok:<3}'
            f' {f(result.first_reached):>6} {f(result.declared):>6} {f(result.delay):>5}'
            f' {result.false_identifications:>5} {result.final_state:<11}'
            f' {f(result.residual_true, ".2f"):>6}  {runner:<24} {result.wall:6.1f}')


TABLE_HEADER = (f'{"injected":<26} {"identified":<20} {"ok":<3} {"first":>6} {"decl.":>6} '
                f'{"delay":>5} {"false":>5} {"state":<11} {"r_true":>6}  {"runner-up":<24} '
                f'{"wall":>6}')


def summary_text(results, settings: RunSettings, scenario_name: str) -> str:
    """Return the summary table of finished runs, for people (one block per seed)."""
    seeds = sorted({r.seed for r in results}) or [settings.seed]
    lines = [f'moor field-eval: {scenario_name}, {settings.duration:g} s at {settings.rate:g} Hz,'
             f' model error {model_error_text(settings.model_error)}, load cells '
             f'{"on" if settings.load_cells else "off"}, weather '
             f'{weather_text(settings.weather)}, seed {", ".join(str(s) for s in seeds)}']
    for seed in seeds:
        if len(seeds) > 1:
            lines.append(f'seed {seed}')
        lines.append(TABLE_HEADER)
        lines += [run_line(r) for r in results if r.seed == seed]
    damaged = [r for r in results if r.injected]
    undetectable = results[-1].undetectable if results else ()
    lines.append(f'{sum(r.correct for r in damaged)}/{len(damaged)} failures identified '
                 f'correctly, {sum(r.located for r in damaged)} more located to their line '
                 f'(loc: what failed on it confusable), '
                 f'{sum(r.false_identifications for r in results)} false '
                 f'identifications in {len(results)} runs; undetectable: '
                 f'{", ".join(undetectable) or "-"}')
    return '\n'.join(lines)

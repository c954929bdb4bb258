# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The field vessel (model/integrity/field.py): truth, failures, buoy losses, noisy sensors."""

import math

from moor_ros.model.errors import ModelError as Refused, ScenarioError
from moor_ros.model.integrity.conditions import Condition, INTACT
from moor_ros.model.integrity.field import (FieldVessel, ModelMismatch, next_condition, NO_NOISE,
                                            SensorNoise, truth_raw, Weather, WeatherSeries)
from moor_ros.model.scenario import apply_overrides, load, load_raw, parse
from moor_ros.model.system import MooringSystem
import numpy as np
import pytest

pytestmark = pytest.mark.model

RAW = load_raw('paper-g2')


@pytest.fixture(scope='module')
def quiet():
    """Return a noiseless vessel 300 s after line3 failed at 60 s, with its states on the way."""
    vessel = FieldVessel(RAW, noise=NO_NOISE)
    vessel.advance(60.0)
    before = vessel.state
    vessel.fail(Condition(failed_lines=('line3',)))
    after = vessel.state
    track = [vessel.advance(60.0 + k * 10.0)[3:6] for k in range(1, 31)]
    return vessel, before, after, np.array(track)


def test_truth_pins_anchors_and_scales_hull_chain_and_load():
    error = ModelMismatch(hull_scale=1.2, chain_weight_scale=0.9,
                          external_load=(1e5, -2e4, 3e6))
    raw = truth_raw(RAW, error)
    nominal = MooringSystem(parse(RAW))
    truth = MooringSystem(parse(raw))
    for a, b in zip(nominal.lines, truth.lines):
        assert raw['lines'][0]['anchor'].keys() == {'position'}
        np.testing.assert_allclose(b.anchor, a.anchor, rtol=0, atol=1e-9)
        assert b.chain.weight == pytest.approx(0.9 * a.chain.weight, rel=1e-12)
    for key in ('x0', 'yv', 'nr', 'cross_flow_drag'):
        assert getattr(truth.hull, key) == pytest.approx(1.2 * getattr(nominal.hull, key),
                                                         rel=1e-12)
    np.testing.assert_allclose(truth.external, [1e5, -2e4, 3e6])
    assert RAW['lines'][0]['anchor'] == {'pretension': 260562.8}  # the input is untouched
    # a lighter chain placed by the pretension rule would sit elsewhere: pinning matters
    light = dict(RAW, chains={'paper_chain': dict(RAW['chains']['paper_chain'], weight=1400.0)})
    moved = MooringSystem(parse(light)).lines[0].anchor
    assert np.hypot(*(np.subtract(moved, nominal.lines[0].anchor)[:2])) > 1.0


def test_external_load_moves_the_real_vessel():
    nominal = FieldVessel(RAW, noise=NO_NOISE)
    pushed = FieldVessel(RAW, ModelMismatch(external_load=(2e5, 0.0, 0.0)), NO_NOISE)
    assert pushed.state[3] - nominal.state[3] > 1.0  # pushed ahead (body x is north here)


def test_noise_statistics_follow_the_levels():
    noise = SensorNoise(position=1.0, heading=0.2, current=0.05, tension=0.03)
    vessel = FieldVessel(RAW, noise=noise, seed=7)
    x = vessel.state
    samples = [vessel.sample() for _ in range(1500)]
    n = len(samples)
    pose = np.array([s.pose for s in samples])
    current = np.array([s.current for s in samples])
    tension = np.array([s.tensions['line1'] for s in samples])
    truth = FieldVessel(RAW, noise=NO_NOISE).sample()
    for values, mean, sigma in ((pose[:, 0], x[3], 1.0), (pose[:, 1], x[4], 1.0),
                                (pose[:, 2], x[5], math.radians(0.2)),
                                (current[:, 0], truth.current[0], 0.05),
                                (current[:, 1], truth.current[1], 0.05),
                                (tension, truth.tensions['line1'],
                                 0.03 * truth.tensions['line1'])):
        assert values.mean() == pytest.approx(mean, abs=4.0 * sigma / math.sqrt(n))
        assert values.std() == pytest.approx(sigma, rel=0.1)
    assert abs(np.corrcoef(pose[:, 0], pose[:, 1])[0, 1]) < 0.1  # independent axes


def test_same_seed_same_samples_other_seed_other_samples():
    def run(seed):
        vessel = FieldVessel(RAW, seed=seed)
        out = []
        for k in range(1, 4):
            vessel.advance(10.0 * k)
            out.append(vessel.sample())
        return out

    first, again, other = run(3), run(3), run(4)
    assert first == again
    assert first[0].pose != other[0].pose
    assert [s.t for s in first] == [10.0, 20.0, 30.0]


def test_failed_line_stops_pulling_and_reads_zero(quiet):
    vessel, before, after, track = quiet
    assert vessel.condition == Condition(failed_lines=('line3',))
    assert [line.name for line in vessel.system.lines] == ['line1', 'line2', 'line4']
    # the state carries over by label at the moment of failure
    np.testing.assert_array_equal(after[:6], before[:6])
    assert vessel.t == pytest.approx(360.0)
    # line3 pulled astern, toward its anchor at x = -866 m: the vessel runs away from it
    anchor = np.array(MooringSystem(parse(RAW)).lines[2].anchor[:2])
    away = (before[3:5] - anchor) / np.linalg.norm(before[3:5] - anchor)
    moved = (track[:, :2] - before[3:5]) @ away
    assert moved[-1] > 10.0 and np.all(np.diff(moved[:10]) > 0.0)
    sample = vessel.sample()
    assert sample.tensions['line3'] == 0.0 and set(sample.tensions) == {
        'line1', 'line2', 'line3', 'line4'}
    assert min(sample.tensions[n] for n in ('line1', 'line2', 'line4')) > 5e5
    intact = FieldVessel(RAW, noise=NO_NOISE)
    assert np.hypot(*(intact.advance(360.0)[3:5] - before[3:5])) < 0.01  # at rest intact


def test_failed_line_reads_only_noise():
    vessel = FieldVessel(RAW, seed=1)
    range_ = vessel.sample().tensions['line2']
    vessel.fail(Condition(failed_lines=('line2',)))
    readings = [vessel.sample().tensions['line2'] for _ in range(200)]
    assert np.std(readings) == pytest.approx(0.02 * range_, rel=0.2)
    assert abs(np.mean(readings)) < 0.01 * range_


def test_lost_buoy_leaves_a_plain_line_and_failures_add_up():
    vessel = FieldVessel(RAW, noise=NO_NOISE)
    anchors = [line.anchor for line in vessel.system.lines]
    vessel.fail(Condition(lost_buoys=('line1',)))
    line1 = vessel.system.lines[0]
    assert line1.name == 'line1' and not line1.buoys
    assert sum(line1.segment_lengths) == pytest.approx(1500.0)
    assert line1.anchor == anchors[0]  # the anchor stays where the design placed it
    assert not any(label.startswith('line1.') for label in vessel.system.labels())
    assert vessel.system.n_buoys == 3
    plain = vessel.sample().tensions['line1']
    vessel.fail(Condition(failed_lines=('line4',)))
    assert vessel.condition == Condition(failed_lines=('line4',), lost_buoys=('line1.buoy1',))
    assert vessel.sample().tensions['line1'] == pytest.approx(plain, rel=1e-9)
    vessel.advance(30.0)
    assert vessel.failure is None and vessel.t == 30.0


def test_impossible_failures_are_refused_and_change_nothing():
    vessel = FieldVessel(RAW, noise=NO_NOISE)
    vessel.fail(Condition(failed_lines=('line1', 'line2', 'line3')))
    state, condition = vessel.state, vessel.condition
    with pytest.raises(ScenarioError, match='at least one line must remain'):
        vessel.fail(Condition(failed_lines=('line4',)))
    with pytest.raises(ScenarioError, match="'line9': not a line"):
        vessel.fail(Condition(lost_buoys=('line9',)))
    assert vessel.condition == condition
    np.testing.assert_array_equal(vessel.state, state)


def test_next_condition_adds_and_never_heals():
    scenario = parse(RAW)
    one = next_condition(scenario, INTACT, {'failed_lines': ['line3'], 'lost_buoys': ['']})
    assert one == Condition(failed_lines=('line3',))
    both = next_condition(scenario, one, {'failed_lines': ['line3'], 'lost_buoys': ['line1']})
    assert both.label == 'line3 failed, line1.buoy1 lost'  # line1: its only buoy
    with pytest.raises(ScenarioError, match='line3 failed: damage cannot be undone'):
        next_condition(scenario, both, {'failed_lines': [], 'lost_buoys': ['line1']})
    with pytest.raises(ScenarioError, match="'lineX'"):
        next_condition(scenario, INTACT, {'failed_lines': ['lineX'], 'lost_buoys': []})
    with pytest.raises(ScenarioError, match='^line3 failed, line1.buoy1 lost: damage cannot'):
        next_condition(scenario, both, {'failed_lines': [''], 'lost_buoys': ['']})


def test_live_environment_change_keeps_the_damage():
    vessel = FieldVessel(RAW, noise=NO_NOISE)
    vessel.fail(Condition(failed_lines=('line3',)))
    slower = apply_overrides(RAW, {'current_speed': 0.5})
    vessel.apply(vessel.prepare(raw=slower))
    assert vessel.condition.failed_lines == ('line3',)
    assert np.linalg.norm(vessel.system.current) == pytest.approx(0.5)
    assert vessel.nominal.current_speed == pytest.approx(0.5)


def test_bad_levels_and_scales_are_refused():
    with pytest.raises(Refused, match='noise.position'):
        SensorNoise(position=-1.0)
    with pytest.raises(Refused, match='noise.tension'):
        SensorNoise(tension=math.nan)
    with pytest.raises(Refused, match='model_error.hull_scale'):
        ModelMismatch(hull_scale=0.0)
    with pytest.raises(Refused, match='external_load'):
        ModelMismatch(external_load=(1.0, math.inf, 0.0))


def test_weather_is_seeded_with_the_asked_statistics():
    """Check the slowly varying weather: seeded, its spread and time scale, held per step."""
    scenario = load('paper-g2-ocimf', {'wind_speed': 10.0, 'wind_direction': 150.0})
    weather = Weather(gust=0.07, gust_time=130.0, turn=10.0, turn_time=1800.0, current=0.05,
                      current_time=3600.0, step=20.0)
    series = WeatherSeries(weather, scenario, seed=1)
    first = series.values(0.0)
    assert first == {'wind_speed': 10.0, 'wind_direction': 150.0, 'current_speed': 1.0289,
                     'current_direction': 180.0}  # it starts at the scenario's
    assert series.values(19.9) == first and series.values(20.0) != first  # held per step
    values = [series.values(20.0 * k) for k in range(60000)]  # 333 h
    again = WeatherSeries(weather, scenario, seed=1)
    assert [again.values(20.0 * k) for k in range(100)] == values[:100]
    assert WeatherSeries(weather, scenario, seed=2).values(20.0) != values[1]
    for key, mean, sd, scale in (('wind_speed', 10.0, 0.7, 130.0),
                                 ('wind_direction', 150.0, 10.0, 1800.0),
                                 ('current_speed', 1.0289, 0.05, 3600.0)):
        x = np.array([v[key] for v in values]) - mean
        lag = max(1, int(round(scale / 20.0)))
        correlation = float(np.mean(x[:-lag] * x[lag:]) / np.mean(x * x))
        print(key, x.std(), correlation)
        assert abs(x.mean()) < 0.15 * sd and abs(x.std() / sd - 1.0) < 0.15
        assert abs(correlation - math.exp(-lag * 20.0 / scale)) < 0.1  # one time scale: 1/e
    assert all(v['current_direction'] == 180.0 for v in values)  # current_turn 0: it holds


def test_field_vessel_follows_the_weather():
    """Check the truth's wind and current follow the series, the damage stays, steady is none."""
    scenario = load('paper-g2-ocimf', {'wind_speed': 10.0})
    series = WeatherSeries(Weather(gust=0.1, current=0.05, step=10.0), scenario, seed=0)
    vessel = FieldVessel(scenario.source, noise=NO_NOISE)
    vessel.fail(Condition(failed_lines=('line3',)))
    for t in (10.0, 20.0, 30.0):
        vessel.advance(t)
        assert vessel.follow(series, t)
        assert not vessel.follow(series, t + 5.0)  # the same step: no restart
        wanted = series.values(t)
        reading = vessel.sample()
        assert math.hypot(*reading.wind) == pytest.approx(wanted['wind_speed'], abs=1e-9)
        assert math.hypot(*reading.current) == pytest.approx(wanted['current_speed'], abs=1e-9)
        assert vessel.condition.label == 'line3 failed'
    assert Weather().steady and not Weather(turn=1.0).steady
    for bad in ({'gust': -0.1}, {'gust_time': 0.0}, {'step': math.inf}):
        with pytest.raises(Refused, match=f'weather.{next(iter(bad))}'):
            Weather(**bad)

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Test that the identifier corrects for a measured wind or current change (issue 20).

The field vessel on ``paper-g2-ocimf`` (windage tables) sees the wind rise from calm to 10 m/s
across the beam over 10 minutes, or the head current rise by 0.3 m/s over 10 minutes; its
anemometer (noise 0.5 m/s) and current meter (0.05 m/s) are low-pass filtered as the monitor
does, and the samples go through :func:`moor_ros.monitor.integrity.replay` with in-process
signatures. The identifier subtracts the intact mooring's predicted response (quasi-static
target and slow dynamics, :class:`~moor_ros.model.integrity.signatures.IntactResponse`), so
neither change is an event, and a line that fails while the wind rises is still identified.
"""

import math

from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.integrity.conditions import Condition
from moor_ros.model.integrity.field import FieldVessel
from moor_ros.model.integrity.lowpass import LowPass
from moor_ros.model.integrity.sample import filter_current, filter_wind
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.integrity.signatures import compute, wind_effect, with_current, with_wind
from moor_ros.model.scenario import apply_overrides, load
from moor_ros.model.system import MooringSystem
from moor_ros.monitor.current import CURRENT_TIME_CONSTANT, WIND_TIME_CONSTANT
from moor_ros.monitor.integrity import InProcess, Integrity, replay
import numpy as np
import pytest

pytestmark = pytest.mark.model

SCENARIO = 'paper-g2-ocimf'
WIND_TO = 90.0  # [deg] toward: across the beam of the head-on tanker
RAMP = (1200.0, 1800.0)  # [s] the change, linear over 10 minutes
DURATION = 3600.0  # [s] the vessel swings past its new position and settles in the next 30 min
RATE = 1.0  # [Hz]


def _ramp(t, size):
    return size * min(max((t - RAMP[0]) / (RAMP[1] - RAMP[0]), 0.0), 1.0)


def _samples(vessel, raw, environment, fail_at=math.inf):
    """Yield the filtered samples; the truth follows ``environment(t)`` in small steps.

    ``environment(t)``: (wind speed [m/s], current speed [m/s]); the truth is restarted when
    the wind moved 0.5 m/s or the current 0.02 m/s (20 and 15 restarts over the ramps).
    """
    current_filter, wind_filter = LowPass(CURRENT_TIME_CONSTANT), LowPass(WIND_TIME_CONSTANT)
    now = environment(0.0)
    for k in range(int(DURATION * RATE) + 1):
        t = k / RATE
        wanted = environment(t)
        if abs(wanted[0] - now[0]) >= 0.5 - 1e-9 or abs(wanted[1] - now[1]) >= 0.02 - 1e-9 \
                or (t >= RAMP[1] and wanted != now):
            now = wanted
            vessel.apply(vessel.prepare(raw=apply_overrides(raw, {
                'wind_speed': now[0], 'wind_direction': WIND_TO, 'current_speed': now[1]})))
        if t >= fail_at and vessel.condition.label == 'intact':
            vessel.fail(Condition(failed_lines=('line3',)))
        vessel.advance(t)
        assert vessel.failure is None and vessel.t >= t, vessel.failure
        yield filter_wind(filter_current(vessel.sample(), current_filter), wind_filter)


def _run(environment, fail_at=math.inf):
    """Return (events, the first identified verdict or the last, largest weighted shift [m])."""
    scenario = load(SCENARIO)
    vessel = FieldVessel(scenario.source, seed=3)
    integrity = Integrity(compute=InProcess)
    settings = IdentifySettings(heading_length=0.5 * scenario.vessel.hull.length)
    integrity.use(scenario, settings)
    previous, events, largest = None, 0, 0.0
    for sample, verdict, _ in replay(integrity, _samples(vessel, scenario.source, environment,
                                                         fail_at),
                                     lambda s: with_current(scenario, math.hypot(*s.current),
                                                            math.atan2(*s.current[::-1]))):
        if verdict.state == 'event' and previous != 'event':
            events += 1
        previous = verdict.state
        x, y, yaw = verdict.shift
        if sample.t > RAMP[0] and math.isfinite(x) and sample.t < fail_at:
            largest = max(largest, math.hypot(x, y, yaw * settings.heading_length))
        if verdict.state == 'identified':
            break
    print(f'{events} events, largest shift {largest:.2f} m, {verdict.state}: '
          f'{verdict.message}')
    return events, verdict, largest


def test_the_wind_sensitivity_spans_a_10_m_s_step():
    """Check the wind correction against the equilibria: 10 m/s on the beam and on the bow.

    From calm, the intact equilibrium under 10 m/s toward 90 deg and 180 deg (on the table),
    8.75 m/s toward 90 deg, 8 m/s toward 135 deg and 17 m/s toward 50 deg (between its speeds
    and directions) moves the vessel; the correction predicts that move within 10 % (or
    0.3 m). The slow dynamics are linearised there too, stable.
    """
    scenario = load(SCENARIO)
    sig = compute(scenario, duration=60.0, interval=30.0)
    assert sig.wind_sensitivity.shape == (24, 11, 3)
    assert sig.wind_dynamics.shape == (24, 3, 6, 6)
    assert np.all(np.linalg.eigvals(sig.intact_dynamics).real < 0.0)
    calm = find_equilibrium(MooringSystem(scenario)).state[3:6]
    for speed, toward in ((10.0, 90.0), (10.0, 180.0), (8.75, 90.0), (8.0, 135.0), (17.0, 50.0)):
        w = (speed * math.cos(math.radians(toward)), speed * math.sin(math.radians(toward)))
        moved = find_equilibrium(MooringSystem(with_wind(scenario, speed, math.radians(toward))),
                                 start=None).state[3:6] - calm
        predicted = wind_effect(sig, (*w, 0.0), (0.0, 0.0, 0.0), 0.0)
        print(f'wind {speed:g} m/s toward {toward:g} deg: moved {moved}, predicted {predicted}')
        assert np.hypot(*moved[:2]) > 1.0
        assert np.hypot(*(predicted[:2] - moved[:2])) < max(0.3, 0.1 * np.hypot(*moved[:2]))
    # a change inside the deadband, or a missing wind, is no change
    assert not wind_effect(sig, (0.05, 0.0, 0.0), (0.0, 0.0, 0.0), 0.1).any()
    assert not wind_effect(sig, (5.0, 0.0, 0.0), (math.nan, math.nan, math.nan), 0.1).any()


@pytest.mark.timeout(600)
def test_a_measured_wind_rise_is_no_event():
    """Check a 10 m/s beam wind rise over 10 min: 0 events (issue 20).

    Uncorrected, the intact vessel moves 18.6 m (weighted) and swings past its new position
    for half an hour after the rise; the predicted intact response keeps the shift below the
    2 m ``min_shift`` (measured 1.27 m; the quasi-static correction alone left 5.1 m and an
    event).
    """
    events, verdict, largest = _run(lambda t: (_ramp(t, 10.0), 1.0289))
    assert events == 0 and verdict.state == 'intact', verdict.message
    assert largest < IdentifySettings().min_shift


@pytest.mark.timeout(600)
def test_a_measured_current_change_is_no_event():
    """Check the head current rising by 0.3 m/s (1.03 to 1.33 m/s) over 10 min: 0 events.

    The intact vessel goes 30 m aft and swings 28 m past that (the water carries it); the
    current's second-order sensitivity and the slow dynamics, linearised again with the
    current, predict the swing within 3.8 m (measured), inside the tolerance of 2 m plus 10 %
    of the predicted response (``environment_allowance``).
    """
    events, verdict, largest = _run(lambda t: (0.0, 1.0289 + _ramp(t, 0.3)))
    assert events == 0 and verdict.state == 'intact', verdict.message
    assert largest < 0.1 * 58.0 + IdentifySettings().min_shift


@pytest.mark.timeout(600)
def test_a_line_failure_during_a_wind_rise_is_identified():
    """Check line3 failing half way through the 10 m/s wind rise: identified as line3 failed."""
    fail_at = 0.5 * (RAMP[0] + RAMP[1])
    events, verdict, largest = _run(lambda t: (_ramp(t, 10.0), 1.0289), fail_at)
    assert verdict.state == 'identified' and verdict.key == 'line3_failed', verdict.message
    assert fail_at <= verdict.first_reached <= fail_at + 300.0
    assert largest < IdentifySettings().min_shift


def test_the_identifier_undoes_the_monitors_own_filters():
    """Check the filter time constants the response undoes are the monitor's by default."""
    settings = IdentifySettings()
    assert settings.current_filter_time_constant == CURRENT_TIME_CONSTANT
    assert settings.wind_filter_time_constant == WIND_TIME_CONSTANT

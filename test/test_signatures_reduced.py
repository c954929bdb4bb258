# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The reduced model of the signatures (buoys quasi-static) against the full model.

Tolerance (docs/validation.md §11): the pose transient of the reduced model stays within 4 % of
the peak excursion of the full model's, or 0.3 m when that is more (excursion: horizontal
distance plus half a ship length times the heading change; the identifier's shift tolerance is
2 m), the fairlead tension changes within 0.02 of the intact tension after the first sample (at
t = 0 the full model still holds a lost buoy's neighbours where they were), and both models
have the same equilibrium (buoys to 1e-3 m, vessel at rest).
Short horizons here; the whole hour, every condition, is in docs/validation.md.
"""

import math

from moor_ros.model.errors import ModelError
from moor_ros.model.integrity import reduced
from moor_ros.model.integrity.conditions import (analyse_conditions, fairlead_tensions, map_state,
                                                 single_conditions)
from moor_ros.model.integrity.signatures import compute, expected_seconds, transient
from moor_ros.model.scenario import load
from moor_ros.monitor.integrity_status import integrity_status, IntegritySnapshot
import numpy as np
import pytest

pytestmark = pytest.mark.model

POSE_SHARE = 0.04  # of the full model's peak excursion
POSE_FLOOR = 0.3  # [m]
TENSION_ABS = 0.02  # relative tension change, absolute


def _conditions(name, keys):
    scenario = load(name)
    chosen = [c for c in single_conditions(scenario) if c.key in keys]
    results = analyse_conditions(scenario, chosen)
    intact = results[0]
    names = tuple(line.name for line in intact.system.lines)
    tensions = fairlead_tensions(intact.system, intact.equilibrium.state)
    return scenario, intact, results[1:], names, np.array([tensions[n] for n in names])


def _excursion(pose, half):
    return np.hypot(pose[:, 0], pose[:, 1]) + half * np.abs(pose[:, 2])


def _compare(name, keys, duration):
    scenario, intact, results, names, tensions = _conditions(name, keys)
    half = 0.5 * scenario.vessel.hull.length
    for result in results:
        times_f, pose_f, tension_f, message_f = transient(result, intact, names, tensions,
                                                          duration, 10.0, 'full')
        times_r, pose_r, tension_r, message_r = transient(result, intact, names, tensions,
                                                          duration, 10.0, 'reduced')
        assert message_f == message_r == 'integrated the whole duration', result.condition.key
        np.testing.assert_allclose(times_r, times_f)
        peak = _excursion(pose_f, half).max()
        assert peak > 0.5  # a transient worth comparing
        error = _excursion(pose_r - pose_f, half).max()
        assert error <= max(POSE_SHARE * peak, POSE_FLOOR), (result.condition.key, error, peak)
        assert np.abs(tension_r - tension_f)[1:].max() <= TENSION_ABS, result.condition.key


def test_reduced_follows_the_full_model_on_paper_g2():
    """A line failure and a buoy loss on paper-g2 over 20 min: within the stated tolerance."""
    _compare('paper-g2', ('line3_failed', 'line3_buoy1_lost'), 1200.0)


def test_reduced_follows_the_full_model_on_paper_g1():
    """A forward line's failure on paper-g1 (the vessel swings far) over 10 min."""
    _compare('paper-g1', ('line1_failed',), 600.0)


def test_reduced_follows_the_full_model_on_the_fpso_start():
    """The FPSO's line5 failure and a bow buoy's loss over their first 2 min.

    Where the buoys ring in the full model (and a lost buoy's neighbour swings to its new place).
    """
    _compare('fpso', ('line5_failed', 'line1_buoy1_lost'), 120.0)


def test_reduced_and_full_model_share_the_equilibrium():
    """At the damaged equilibrium the reduced model's buoys are the full model's, at rest."""
    _, _, results, _, _ = _conditions('fpso', ('line5_failed', 'line1_buoy1_lost'))
    for result in results:
        system, x_eq = result.system, result.equilibrium.state
        model = reduced.QuasiStatic(system, x_eq)
        x = model.settle(x_eq[:6])
        buoys = [c for c in range(6, system.dimension) if (c - 6) % 6 >= 3]
        assert np.abs(x[buoys] - x_eq[buoys]).max() <= 1e-3
        rates = model.rates(0.0, x_eq[:6])
        # accelerations of the vessel: below 1e-3 m of drift over a minute
        assert np.abs(rates[:2]).max() * 60.0 ** 2 <= 1e-3
        assert abs(rates[2]) * 60.0 ** 2 * 0.5 * system.scenario.vessel.hull.length <= 1e-3


def test_linear_tail_changes_the_hour_by_little():
    """The linearised tail near the equilibrium against integrating the whole hour: 2 %."""
    scenario, intact, results, names, _ = _conditions('paper-g2', ('line3_failed',))
    result = results[0]
    system = result.system
    start = map_state(intact.system.labels(), system.labels(), intact.equilibrium.state)
    half = 0.5 * scenario.vessel.hull.length
    runs = [reduced.transient(system, start, 3600.0, 10.0, result.equilibrium.state, share)
            for share in (reduced.LINEAR_TAIL, 0.0)]
    (_, states, tensions, _, stats), (_, states_0, tensions_0, _, stats_0) = runs
    assert not math.isnan(stats.t_linear) and math.isnan(stats_0.t_linear)
    assert stats.n_eval < stats_0.n_eval
    pose, pose_0 = states[:, 3:6], states_0[:, 3:6]
    peak = _excursion(pose_0 - start[3:6], half).max()
    assert _excursion(pose - pose_0, half).max() <= 0.02 * peak
    assert np.abs(tensions - tensions_0).max() <= 0.01 * np.abs(tensions_0).max()


def test_fast_fairlead_tensions_are_the_reports():
    """The tensions from the cached segment solutions equal the line reports'."""
    _, intact, results, _, _ = _conditions('fpso', ('line5_failed',))
    for system, state in ((intact.system, intact.equilibrium.state),
                          (results[0].system, results[0].equilibrium.state)):
        reports = fairlead_tensions(system, state)
        fast = reduced.fairlead_tensions(system, state)
        np.testing.assert_allclose(fast, [reports[line.name] for line in system.lines],
                                   rtol=1e-12)


def test_unknown_model_is_refused():
    with pytest.raises(ModelError, match='model'):
        compute(load('paper-g2'), 60.0, 10.0, model='exact')


def test_expected_seconds_grows_with_the_mooring_and_the_horizon():
    """The estimate: larger for the FPSO than for paper-g2, for an hour than for 5 min."""
    fpso, g2 = load('fpso'), load('paper-g2')
    assert 0.0 < expected_seconds(g2, 3600.0) < expected_seconds(fpso, 3600.0)
    assert expected_seconds(fpso, 300.0) < expected_seconds(fpso, 3600.0)


def test_status_says_how_long_while_waiting():
    """While there are no signatures the status carries their expected time."""
    class Learning:
        state, label = 'learning', 'unknown'
        message = 'waiting for the model signatures'
        first_reached = declared = event_time = 0.0
        shift = (0.0, 0.0, 0.0)
        candidates, residuals, undetectable, confusable = (), {}, {}, {}

    level, message, values = integrity_status(
        IntegritySnapshot(Learning(), why='x', expected_s=9.3))
    assert level == 'STALE'
    assert message == 'waiting for the model signatures (about 9 s)'
    assert values['signatures_expected_s'] == '9.3'
    _, _, values = integrity_status(
        IntegritySnapshot(Learning(), failure='no equilibrium', why='x', expected_s=9.3))
    assert 'signatures_expected_s' not in values  # a failure is said instead

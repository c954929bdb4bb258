# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The streaming identifier (:mod:`moor_ros.model.integrity.identify`) on synthetic sensor streams.

The signatures are made up (two lines; line2 failing drifts the vessel 20 m in x and 5 m in y
with a 200 s time constant and unloads line2), so these tests need no model solve: the
low-pass filter, the intact tolerance under sensor noise, an event from a load cell alone, the
identification of the one condition whose shift history fits, and the rejection of bad
samples.
"""

import math

from moor_ros.model.integrity.fit import pose_weights, SignatureFit
from moor_ros.model.integrity.identify import Identifier
from moor_ros.model.integrity.lowpass import LowPass
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.integrity.signatures import ConditionSummary, Signature, Signatures
import numpy as np
import pytest

pytestmark = pytest.mark.model

LINES = ('line1', 'line2')
INTACT_POSE = np.array([40.0, 0.0, 0.0])  # [m, m, rad]
INTACT_TENSION = np.array([1.0e6, 1.2e6])  # [N]
DRIFT = np.array([20.0, 5.0, 0.02])  # line2 failed: final shift [m, m, rad]
DRIFT_TAU = 200.0  # [s]
LINE1_CHANGE = 0.3  # line2 failed: line1's relative fairlead tension change [-]
NOISE = (1.0, math.radians(0.2), 0.02)  # position [m], heading [rad], tension [relative]


def _summary(key, label, failed=(), shift=(0.0, 0.0, 0.0), lost=()):
    """Return a made-up condition whose equilibrium is ``shift`` (x, y, yaw) from intact."""
    vessel = tuple(INTACT_POSE + np.asarray(shift, dtype=float))
    return ConditionSummary(key=key, label=label, failed_lines=failed, lost_buoys=lost,
                            converged=True, reason='converged', state=np.zeros(3),
                            vessel=vessel, offset=float(np.hypot(*shift[:2])),
                            heading_change=float(shift[2]), region='I', margin=1e-3,
                            utilisation={}, allowed_utilisation=0.6)


def _line2_response(lag):
    """Return the made-up transient of line2 failing, ``lag`` [s] after the failure (0 before)."""
    share = np.where(lag > 0.0, 1.0 - np.exp(-np.maximum(lag, 0.0) / DRIFT_TAU), 0.0)
    pose = share[:, None] * DRIFT[None, :]
    tension = np.stack([LINE1_CHANGE * share, -share], axis=-1)
    return pose, tension


def _signatures():
    times = np.arange(0.0, 3600.0 + 1.0, 10.0)
    pose, tension = _line2_response(times)
    items = (Signature(_summary('intact', 'intact'), np.array([0.0, 3600.0]), np.zeros((2, 3)),
                       np.zeros((2, 2)), 'intact: no change'),
             Signature(_summary('line2_failed', 'line2 failed', ('line2',), DRIFT), times,
                       pose, tension, 'whole duration'))
    return Signatures(scenario_name='synthetic', current=(1.0, math.pi), line_names=LINES,
                      intact_tensions=INTACT_TENSION, items=items,
                      current_sensitivity=np.zeros((3, 2)), elapsed=0.0)


def _run(duration, pose_at, tension_at, seed=3, rate=1.0, update_every=10.0, cells=False):
    """Feed a noisy stream at ``rate`` [Hz]; returns [(t, Verdict)] every ``update_every`` s.

    ``cells``: the tension noise is a load cell's (a share of the intact tension, so a slack
    line reads zero plus noise, negative half the time); else relative to the reading.
    """
    rng = np.random.default_rng(seed)
    ident = Identifier(LINES, IdentifySettings())
    ident.set_signatures(_signatures())
    verdicts = []
    next_update = 0.0
    for t in np.arange(0.0, duration, 1.0 / rate):
        pose = pose_at(t) + rng.normal(0.0, 1.0, 3) * (NOISE[0], NOISE[0], NOISE[1])
        noise = NOISE[2] * rng.normal(0.0, 1.0, 2)
        tension = tension_at(t) + INTACT_TENSION * noise if cells else \
            np.abs(tension_at(t) * (1.0 + noise))
        ident.add_current(t, -1.0, 0.0)
        assert ident.add_tensions(t, dict(zip(LINES, tension))) is None, (t, tension)
        assert ident.add_pose(t, *pose) is None
        if t >= next_update:
            verdicts.append((t, ident.update(t)))
            next_update += update_every
    return verdicts


def test_low_pass_is_the_plain_mean_for_one_time_constant_then_exponential():
    rng = np.random.default_rng(0)
    f = LowPass(60.0)
    samples = []
    for t in np.arange(0.0, 59.95, 0.1):  # 10 Hz for (almost) one time constant
        samples.append(rng.normal(5.0, 1.0, 2))
        f.add(t, samples[-1])
        assert f.value == pytest.approx(np.mean(samples, axis=0), abs=1e-9)
    f.add(f.t, (1e6, 1e6))  # not after the last sample: ignored
    assert f.value == pytest.approx(np.mean(samples, axis=0), abs=1e-9)
    # afterwards a step decays with the time constant: 1 - exp(-3) of it after 3 tau
    before = f.value.copy()
    for t in np.arange(60.0, 240.0 + 1e-9, 0.1):
        f.add(t, (15.0, 15.0))
    reached = (f.value - before) / (15.0 - before)
    assert reached == pytest.approx(np.full(2, 1.0 - math.exp(-3.0)), abs=2e-3)


def test_intact_noisy_stream_gives_no_event():
    verdicts = _run(3600.0, lambda t: INTACT_POSE, lambda t: INTACT_TENSION)
    states = [v.state for _, v in verdicts]
    assert states[0] == 'learning'
    assert set(states) == {'learning', 'intact'}, set(states)
    learned = [t for t, v in verdicts if v.state == 'intact']
    assert learned[0] <= 3.0 * 60.0 + 10.0  # three filter time constants of data
    last = verdicts[-1][1]
    assert last.label == 'intact' and math.isnan(last.event_time)
    assert np.hypot(*last.shift[:2]) < 0.5 and max(abs(c) for c in last.tension_change) < 0.02


def test_step_in_one_load_cell_is_an_event_but_no_condition():
    """line1 reads 10 % more from 1500 s, the pose stays: an event no condition explains."""
    step = 1500.0
    verdicts = _run(2400.0, lambda t: INTACT_POSE,
                    lambda t: INTACT_TENSION * ((1.1, 1.0) if t >= step else (1.0, 1.0)))
    assert all(v.state in ('learning', 'intact') for t, v in verdicts if t < step)
    events = [(t, v) for t, v in verdicts if v.state == 'event']
    assert events, [v.state for _, v in verdicts]
    first, verdict = events[0]
    assert step < verdict.event_time == first <= step + 120.0  # within two time constants
    assert verdict.tension_change[0] > 0.05 and abs(verdict.tension_change[1]) < 0.03
    assert all(v.state != 'identified' and v.label == 'unknown'
               for t, v in verdicts if t >= first)


def test_the_condition_whose_shift_history_fits_is_identified_once():
    failure = 1500.0

    def pose_at(t):
        return INTACT_POSE + _line2_response(np.array([t - failure]))[0][0]

    def tension_at(t):
        return INTACT_TENSION * (1.0 + _line2_response(np.array([t - failure]))[1][0])

    verdicts = _run(2400.0, pose_at, tension_at)
    assert all(v.state in ('learning', 'intact') for t, v in verdicts if t < failure)
    named = {v.label for t, v in verdicts if v.state == 'identified'}
    assert named == {'line2 failed'}
    t, verdict = next((t, v) for t, v in verdicts if v.state == 'identified')
    assert failure < verdict.first_reached < failure + 300.0
    assert verdict.key == 'line2_failed' and verdict.residuals['line2_failed'] <= 1.0
    assert verdict.residuals['intact'] > 1.5
    assert verdicts[-1][1].state == 'identified'  # a verdict is never revised


def test_a_failed_lines_load_cell_reading_zero_plus_noise_is_no_rejected_tension():
    """After line2 fails its load cell reads 0 plus noise (2 % of its range, half negative).

    No reading is refused (``_run`` asserts it), the mean tension change of line2 is -1 within
    the noise, and line2's failure is identified. A negative reading far beyond the noise is
    still refused.
    """
    failure = 1500.0

    def pose_at(t):
        return INTACT_POSE + _line2_response(np.array([t - failure]))[0][0]

    def tension_at(t):
        return INTACT_TENSION * (1.0 + _line2_response(np.array([t - failure]))[1][0])

    verdicts = _run(2400.0, pose_at, tension_at, cells=True)
    assert {v.label for _, v in verdicts if v.state == 'identified'} == {'line2 failed'}
    assert verdicts[-1][1].tension_change[1] == pytest.approx(-1.0, abs=0.03)  # 99 % unloaded
    ident = Identifier(LINES, IdentifySettings())
    ident.set_signatures(_signatures())
    assert ident.add_tensions(0.0, {'line1': 1e6, 'line2': -0.1 * INTACT_TENSION[1]}) is None
    assert 'not a finite non-negative' in ident.add_tensions(
        0.1, {'line1': 1e6, 'line2': -0.5 * INTACT_TENSION[1]})


def test_bad_samples_are_refused_with_a_reason():
    ident = Identifier(LINES, IdentifySettings())
    assert ident.add_pose(0.0, 40.0, 0.0, 0.0) is None
    assert 'non-finite' in ident.add_pose(0.1, math.nan, 0.0, 0.0)
    assert 'jumped' in ident.add_pose(0.2, 440.0, 0.0, 0.0)  # a single GNSS jump of 400 m
    assert ident.add_pose(0.3, 40.2, 0.1, 0.0) is None
    assert 'goes back' in ident.add_pose(0.25, 40.0, 0.0, 0.0)
    assert 'not a finite non-negative' in ident.add_tensions(0.3, {'line1': -5.0,
                                                                   'line2': 1e6})
    assert 'not a finite non-negative' in ident.add_tensions(0.3, {'line1': math.nan})
    assert ident.add_tensions(0.3, {'line9': 1e6}) == 'no tension of a known line'


def test_what_the_model_itself_cannot_tell_apart_on_paper_g2():
    """On paper-g2, a failed aft line and its lost buoy look alike without load cells.

    They move the vessel the same way, by 91 m and 56 m: without load cells the buoy loss's
    transient is fitted by the line failure within the tolerance (an exact model already leaves
    them apart by less than a verdict needs), with load cells (the failed line reads zero)
    nothing is confusable.
    """
    from moor_ros.model.scenario import load
    from moor_ros.model.integrity.signatures import compute

    scenario = load('paper-g2')
    signatures = compute(scenario, duration=2700.0)
    identifier = Identifier(signatures.line_names,
                            IdentifySettings(heading_length=0.5 * scenario.vessel.hull.length))
    identifier.set_signatures(signatures)
    with_cells, without = identifier.fit.confusions(True), identifier.fit.confusions(False)
    assert with_cells == {}
    settings = identifier.settings
    for side in ('3', '4'):
        near = without[f'line{side}_buoy1_lost']
        assert near[f'line{side}_failed'] <= settings.reject  # apart by less than reject
        assert f'line{side}_failed' in without  # and the other way round within separation
    # the mirror pair is told apart by more than an exact model needs
    assert without['line3_buoy1_lost'].get('line4_buoy1_lost', math.inf) > settings.reject
    # the forward lines' failures swing the vessel 1 km: unmistakable
    assert 'line1_failed' not in without and 'line2_failed' not in without


def test_low_pass_knows_its_own_uncertainty():
    """The low-pass filter's standard error matches the scatter of white noise through it.

    White noise of 0.05 m/s at 10 Hz through a 300 s filter: the standard error of the
    mean is 0.05 / sqrt(n) while it is the plain mean, then 0.05 / sqrt(2 tau / dt) (6000
    samples); measured against the scatter of 400 independent components within 15 %.
    """
    rng = np.random.default_rng(3)
    tau, dt, sigma, components = 300.0, 0.1, 0.05, 400
    lowpass = LowPass(tau)
    for k in range(12000):  # 1200 s
        lowpass.add(k * dt, rng.normal(0.0, sigma, size=components))
        if k == 999:  # 100 s: the plain mean of 1000 samples
            assert np.std(lowpass.value) == pytest.approx(sigma / math.sqrt(1000), rel=0.15)
            # the largest component's spread: a little above the typical one
            assert lowpass.uncertainty == pytest.approx(sigma / math.sqrt(1000), rel=0.15)
    expected = sigma / math.sqrt(2.0 * tau / dt)
    assert np.std(lowpass.value) == pytest.approx(expected, rel=0.15)
    assert lowpass.uncertainty == pytest.approx(expected, rel=0.15)


BIG = 4.0  # the drifts of the position-only tests, times DRIFT: 85 m, well above min_shift
OTHER_DRIFT = BIG * np.array([20.0, -8.0, -0.03])  # line1 failed (made up): the other side
TODAY = IdentifySettings(magnitude_range=(1.0, 1.0), shape_allowance=0.35,
                         direction_allowance=0.15, time_scales=(0.8, 1.0, 1.25), separation=3.0)
"""The fit before the free magnitude factor: the model's size within 35 %, its time scale within
25 %, a verdict three times better than the rest (kept to show what the robust fit changes)."""


def _two_failures():
    """Signatures of line1 failed and line2 failed (made up, no tension data needed)."""
    times = np.arange(0.0, 3600.0 + 1.0, 10.0)
    share = (1.0 - np.exp(-times / DRIFT_TAU))[:, None]
    zeros = np.zeros((len(times), 2))
    items = (Signature(_summary('intact', 'intact'), np.array([0.0, 3600.0]), np.zeros((2, 3)),
                       np.zeros((2, 2)), 'intact: no change'),
             Signature(_summary('line1_failed', 'line1 failed', ('line1',), OTHER_DRIFT),
                       times, share * OTHER_DRIFT, zeros, 'whole duration'),
             Signature(_summary('line2_failed', 'line2 failed', ('line2',), BIG * DRIFT),
                       times, share * BIG * DRIFT, zeros, 'whole duration'))
    return Signatures(scenario_name='synthetic', current=(1.0, math.pi), line_names=LINES,
                      intact_tensions=INTACT_TENSION, items=items,
                      current_sensitivity=np.zeros((3, 2)), elapsed=0.0)


def _position_only(settings, magnitude, slower, failure=1200.0, duration=3000.0, seed=5,
                   drift=BIG * DRIFT):
    """Return [(t, Verdict)] every 10 s of a vessel that starts to drift at ``failure``.

    It moves ``magnitude`` times ``drift`` (default the model's line2 failed), ``slower`` times
    more slowly than the model's transient; no load cells.
    """
    return _noisy_stream(_two_failures(), settings, lambda lag: magnitude * drift * (
        1.0 - math.exp(-lag / (slower * DRIFT_TAU))), failure, duration, seed, 10.0)


def _noisy_stream(signatures, settings, path, failure, duration, seed, every):
    """Return [(t, Verdict)] every ``every`` s of a vessel shifted ``path(lag)`` from failure.

    One noisy pose (NOISE) a second from the intact pose, the current steady; no load cells.
    """
    rng = np.random.default_rng(seed)
    ident = Identifier(LINES, settings)
    ident.set_signatures(signatures)
    verdicts = []
    for t in np.arange(0.0, duration, 1.0):
        pose = INTACT_POSE + path(max(t - failure, 0.0))
        pose = pose + rng.normal(0.0, 1.0, 3) * (NOISE[0], NOISE[0], NOISE[1])
        ident.add_current(t, -1.0, 0.0)
        assert ident.add_pose(t, *pose) is None
        if t % every == 0.0:
            verdicts.append((t, ident.update(t)))
    return verdicts


def test_a_line_failure_under_a_wrong_model_is_identified_from_position_alone():
    """The real vessel shifts 0.76 times as far as the model says and twice as slowly.

    The free magnitude factor (0.75 ... 1.3) and time scale (0.5 ... 2) absorb that: line2
    failed is identified from the pose alone within 15 minutes and the other side's failure
    never; the fit of the model's own size and time scale (within 35 % and 25 %) does not
    identify it at all.
    """
    failure = 1200.0
    verdicts = _position_only(IdentifySettings(), 0.76, 2.0, failure)
    assert all(v.state in ('learning', 'intact') for t, v in verdicts if t < failure)
    named = {v.key for _, v in verdicts if v.state == 'identified'}
    assert named == {'line2_failed'}
    declared = next(t for t, v in verdicts if v.state == 'identified')
    assert declared - failure <= 900.0
    last = verdicts[-1][1]
    assert last.residuals['line2_failed'] <= 1.0 < 1.5 < last.residuals['line1_failed']
    before = _position_only(TODAY, 0.76, 2.0, failure)
    assert not any(v.state == 'identified' for _, v in before)


def test_a_shift_no_condition_points_to_is_never_forced_onto_one():
    """A 60 m sway, across both failures' directions (they shift mostly in surge): no verdict.

    The magnitude and the time scale are free; the direction is not.
    """
    verdicts = _position_only(IdentifySettings(), 1.0, 1.0, drift=np.array([0.0, 60.0, 0.0]))
    assert any(v.state == 'event' for _, v in verdicts)
    assert not any(v.state == 'identified' for _, v in verdicts)
    last = verdicts[-1][1]
    assert min(last.residuals['line1_failed'], last.residuals['line2_failed']) > 1.5


def test_magnitude_range_is_checked():
    with pytest.raises(ValueError, match='magnitude_range'):
        IdentifySettings(magnitude_range=(1.3, 0.75))
    with pytest.raises(ValueError, match='magnitude_range'):
        IdentifySettings(magnitude_range=(0.0, 1.0))
    assert len(IdentifySettings().time_scales) >= 5


# An aft line's failure and the loss of its own buoy, shaped as paper-g2's line3 (docs/model.md
# §12): the same direction, the buoy loss 0.6 times as far, both overshooting their new
# equilibrium (damping ratio about 0.5) and peaking 14-17 % beyond it after 17-20 minutes.
STERN = np.array([85.7, 35.9, 0.087])  # line3 failed: equilibrium shift [m, m, rad]
STERN_BUOY = np.array([52.8, 17.9, 0.053])  # line3's buoy lost


def _damped(lag, zeta, peak_time):
    """Return the share of the equilibrium shift of a damped step response, ``lag`` [s] on."""
    wd = math.pi / peak_time
    wn = wd / math.sqrt(1.0 - zeta ** 2)
    lag = np.maximum(np.asarray(lag, dtype=float), 0.0)
    decay = np.exp(-zeta * wn * lag)
    return 1.0 - decay * (np.cos(wd * lag) + zeta / math.sqrt(1.0 - zeta ** 2) * np.sin(wd * lag))


def _stern_signatures():
    times = np.arange(0.0, 3600.0 + 1.0, 10.0)
    zeros = np.zeros((len(times), 2))
    line = _damped(times, 0.53, 1230.0)[:, None] * STERN
    buoy = _damped(times, 0.50, 1000.0)[:, None] * STERN_BUOY
    items = (Signature(_summary('intact', 'intact'), np.array([0.0, 3600.0]), np.zeros((2, 3)),
                       np.zeros((2, 2)), 'intact: no change'),
             Signature(_summary('line2_failed', 'line2 failed', ('line2',), STERN), times, line,
                       zeros, 'whole duration'),
             Signature(_summary('line2_buoy1_lost', 'line2.buoy1 lost', (), STERN_BUOY,
                                ('line2.buoy1',)), times, buoy, zeros, 'whole duration'))
    return Signatures(scenario_name='synthetic', current=(1.0, math.pi), line_names=LINES,
                      intact_tensions=INTACT_TENSION, items=items,
                      current_sensitivity=np.zeros((3, 2)), elapsed=0.0)


def _stern_run(path, settings=IdentifySettings(), failure=600.0, duration=3000.0, seed=5):
    """Return [(t, Verdict)] every 60 s of a vessel whose shift ``path(lag)`` starts at failure."""
    return _noisy_stream(_stern_signatures(), settings, path, failure, duration, seed, 60.0)


def _no_overshoot(lag):
    """1.05 times the line failure's equilibrium shift, critically damped (no overshoot)."""
    return 1.05 * STERN * (1.0 - math.exp(-lag / 250.0) * (1.0 + lag / 250.0))


def test_a_line_failure_that_does_not_overshoot_is_told_from_its_buoy_once_at_rest():
    """The vessel goes 1.05 times the line failure's way without overshooting (more damping).

    1.3 times the buoy loss's overshoot peak (85 m) reaches within the tolerance of the 98 m, so
    on the transient both stay consistent for half an hour; once the vessel has rested 10
    minutes its position is compared with each condition's new equilibrium, which the buoy loss
    (at most 1.3 x 56 = 73 m) cannot reach: line2 failed, and never the buoy.
    """
    failure = 600.0
    verdicts = _stern_run(_no_overshoot, failure=failure)
    assert all(v.state in ('learning', 'intact') for t, v in verdicts if t < failure)
    named = {v.key for _, v in verdicts if v.state == 'identified'}
    assert named == {'line2_failed'}
    declared = next(t for t, v in verdicts if v.state == 'identified')
    assert declared - failure <= 1900.0  # on the transient alone: 2100 s
    last = verdicts[-1][1]
    assert last.residuals['line2_failed'] <= 1.0 and last.residuals['line2_buoy1_lost'] > 1.5
    # on the transient alone (never at rest) the same stream is still undecided then
    without = dict(_stern_run(_no_overshoot, IdentifySettings(settle_time=1e6), failure=failure,
                              duration=declared + 1.0))
    assert without[declared].state == 'event' and without[declared].located == ('line2',)
    assert without[declared].residuals['line2_buoy1_lost'] < 1.5


def test_a_buoy_loss_beyond_its_model_is_never_called_its_lines_failure():
    """The vessel does what the buoy loss's model does, 1.2 times as far (overshoot and all).

    0.75 times the line failure reaches it too, in the transient and at rest: no verdict, the
    damaged line located; never line2 failed.
    """
    verdicts = _stern_run(lambda lag: 1.2 * STERN_BUOY * _damped(lag, 0.50, 1000.0))
    assert not any(v.state == 'identified' for _, v in verdicts)
    assert verdicts[-1][1].located == ('line2',)


def test_at_rest_a_condition_reaches_its_equilibrium_times_the_range_and_no_further():
    """The equilibrium test in numbers, and no test for a transient that never gets there."""
    settings = IdentifySettings()
    fit = SignatureFit(_stern_signatures(), settings)
    weights = pose_weights(settings)
    line, buoy = STERN * weights, STERN_BUOY * weights
    at_rest = fit.equilibrium_residuals(1.05 * line)
    assert at_rest['line2_failed'] == pytest.approx(0.0, abs=1e-6)
    along = 1.05 * float(line @ buoy) / float(np.linalg.norm(buoy))
    reach = 1.3 * float(np.linalg.norm(buoy))
    assert at_rest['line2_buoy1_lost'] >= (along - reach) / (2.0 + 0.15 * reach) > 1.5
    assert at_rest['intact'] == pytest.approx(1.05 * np.linalg.norm(line) / 2.0)
    # a transient still 40 % short of its equilibrium after the hour: left out
    times = np.arange(0.0, 3600.0 + 1.0, 10.0)
    slow = Signature(_summary('line2_failed', 'line2 failed', ('line2',), STERN), times,
                     (0.6 * times / 3600.0)[:, None] * STERN, np.zeros((len(times), 2)),
                     'whole duration')
    signatures = _stern_signatures()
    signatures = Signatures(**{**signatures.__dict__,
                               'items': (signatures.items[0], slow, signatures.items[2])})
    assert 'line2_failed' not in SignatureFit(signatures, settings).equilibrium_residuals(line)

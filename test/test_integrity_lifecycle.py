# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The integrity policy's life cycle (no ROS): failures in sequence, reset, the current, workers.

- Failures in sequence (offline, the field vessel on paper-g2 with default noise and load
  cells): a buoy loss is identified, the damaged mooring becomes the reference once the vessel
  has settled, a line failure after it is identified with the combined label, the history
  holds both; :meth:`Integrity.reset` learns again from the nominal scenario and says intact.
- The signatures wait for the measured current to settle: two noise seeds of the same stream
  ask for signatures within :data:`CURRENT_TOLERANCE` of the true current (the first sample
  alone is up to 0.1 m/s off), signatures of the scenario's current are replaced once the
  measured one has settled, and a current that leaves their tolerance asks again.
- Worker supervision: a worker process killed by the test (its own child, by PID) is
  restarted after the backoff, meanwhile the integrity and the distances statuses say WARN;
  distances older than a few periods are WARN.

Every wait is bounded.
"""

import math
import os
import signal
import time

from moor_ros.model.integrity.conditions import Condition, INTACT
from moor_ros.model.integrity.field import FieldVessel
from moor_ros.model.integrity.lowpass import LowPass
from moor_ros.model.integrity.sample import filter_current, SensorSample
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.integrity.signatures import with_current
from moor_ros.model.scenario import load
from moor_ros.monitor import distances as live_distances, worker
from moor_ros.monitor.current import CURRENT_TIME_CONSTANT
from moor_ros.monitor.integrity import InProcess, Integrity, replay
from moor_ros.monitor.integrity_status import integrity_status, IntegritySnapshot
import psutil
import pytest

BUOY = Condition.from_spec('line1.buoy1')
LINE3 = Condition.from_spec('line3')
CURRENT_TOLERANCE = (0.015, math.radians(1.0))  # [m/s, rad]: three settled standard errors


class _Logger:
    def __init__(self):
        self.lines = []

    def info(self, text):
        self.lines.append(text)

    warning = error = info


def _scenario_for(scenario):
    return lambda s: with_current(scenario, math.hypot(*s.current),
                                  math.atan2(s.current[1], s.current[0]))


def _stream(vessel, failures, duration, rate=1.0, start=0.0, current=None):
    """Yield the vessel's samples (filtered current) at ``rate``; ``failures``: {t: Condition}.

    From ``start`` [s] for ``duration`` [s]; ``current``: the current's filter to go on with.
    """
    current = LowPass(CURRENT_TIME_CONSTANT) if current is None else current
    pending = dict(failures)
    for k in range(int(duration * rate) + 1):
        t = start + k / rate
        vessel.advance(t)
        for at in [a for a in pending if a <= t]:
            vessel.fail(pending.pop(at))
        yield filter_current(vessel.sample(), current)


def test_a_second_failure_after_a_first_is_identified_then_a_reset_learns_intact_again():
    """paper-g2: line1.buoy1 lost at 400 s, line3 failed at 2800 s; then a reset at 3400 s.

    Measured (seed 1, 1 Hz): the buoy identified at +70 s, the vessel settled and the damaged
    mooring taken as the reference at 1810 s, line3 identified at +70 s as ``line3 failed,
    line1.buoy1 lost``. The reset leaves the vessel as it is (damaged, still drifting from
    line3's failure): learning waits for it to settle (~6300 s), then intact (~6580 s).
    """
    scenario = load('paper-g2')
    vessel = FieldVessel(scenario.source, seed=1)
    integrity = Integrity(_Logger(), compute=InProcess)
    integrity.use(scenario, IdentifySettings(heading_length=0.5 * scenario.vessel.hull.length))
    seen = []  # (t, state, label, reference label)
    first, second, end = 400.0, 2800.0, 3400.0
    current = LowPass(CURRENT_TIME_CONSTANT)
    for sample, verdict, _ in replay(integrity, _stream(vessel, {first: BUOY, second: LINE3},
                                                        end, current=current),
                                     _scenario_for(scenario), sequence=True):
        seen.append((sample.t, verdict.state, verdict.label, integrity.reference.label))
    both = LINE3.union(BUOY)
    assert both.label == 'line3 failed, line1.buoy1 lost'
    identified = [(t, label) for t, state, label, _ in seen if state == 'identified']
    assert {label for _, label in identified} == {BUOY.label, both.label}, identified
    assert all(state in ('learning', 'intact') for t, state, _, _ in seen if t < first)
    assert [h['label'] for h in integrity.history] == [BUOY.label, both.label]
    assert [h['key'] for h in integrity.history] == [BUOY.key, both.key]
    for h, failed_at in zip(integrity.history, (first, second)):
        assert failed_at < h['t'] <= h['declared_s'] < failed_at + 300.0, integrity.history
    # between the two: the buoy loss became the reference and the intact state was learned on it
    between = [(state, label, ref) for t, state, label, ref in seen
               if integrity.history[0]['declared_s'] < t < second]
    assert ('intact', BUOY.label, BUOY.label) in between, between
    assert integrity.condition == both
    level, message, values = integrity_status(integrity.snapshot(failure=None))
    assert level == 'ERROR' and values['condition'] == both.label
    assert values['reference'] == BUOY.label
    assert values['history'].startswith(f'{BUOY.label} from ') and both.label in values['history']

    # the operator resets: learning from the nominal scenario, then intact (the vessel is left
    # as it is, the shift of line3's failure settling: learning waits for a settled vessel)
    done, text = integrity.reset()
    assert done and 'was line3 failed, line1.buoy1 lost' in text, text
    assert integrity.reference == INTACT and integrity.history == []
    assert integrity.condition == INTACT
    after = []  # at 0.5 Hz (CPU): learning needs no identification
    samples = _stream(vessel, {}, 4000.0, rate=0.5, start=end + 2.0, current=current)
    for sample, verdict, _ in replay(integrity, samples, _scenario_for(scenario),
                                     sequence=True):
        after.append((sample.t, verdict.state, verdict.label))
        if verdict.state == 'intact':
            break
    assert after[0][1] == 'learning', after[:3]
    assert after[-1][1:] == ('intact', 'intact'), after[-5:]
    assert all(state in ('learning', 'intact') for _, state, _ in after), after
    level, _, values = integrity_status(integrity.snapshot(failure=None))
    assert level == 'OK' and values['reference'] == 'intact' and values['history'] == 'none'
    print(f'sequence: identified {identified[0]} and {identified[-1]}; after the reset at '
          f'{end:.0f} s intact from {after[-1][0]:.0f} s')


def test_after_an_unexplained_shift_the_identifier_learns_again_and_a_later_failure_is_found():
    """paper-g2: two buoys lost at 400 s (no single condition explains it), line1 at 3700 s.

    Offline as ``moor field-eval`` (no ``sequence``), ``unexplained_after`` 600 s to keep it
    short. Measured (seed 1, 1 Hz): the event at 410 s, ``unexplained`` at 1010 s (89 m); the
    vessel settled at 3190 s and the identifier learned again (intact from 3380 s); line1 failed
    identified at +70 s. Before, the unexplained event never closed and line1 was never found.
    The status stays WARN naming the unexplained shift until the operator's reset.
    """
    scenario = load('paper-g2')
    vessel = FieldVessel(scenario.source, seed=1)
    integrity = Integrity(_Logger(), compute=InProcess)
    integrity.use(scenario, IdentifySettings(heading_length=0.5 * scenario.vessel.hull.length,
                                             unexplained_after=600.0))
    both_buoys = Condition.from_spec('line3.buoy1').union(Condition.from_spec('line4.buoy1'))
    line1 = Condition.from_spec('line1')
    seen = []  # (t, state, label, status level, status message)
    for sample, verdict, _ in replay(integrity, _stream(vessel, {400.0: both_buoys,
                                                                 3700.0: line1}, 4100.0),
                                     _scenario_for(scenario)):
        level, message, _ = integrity_status(integrity.snapshot(failure=None))
        seen.append((sample.t, verdict.state, verdict.label, level, message))
    unexplained = [row for row in seen if row[1] == 'unexplained']
    assert unexplained and 900.0 < unexplained[0][0] < 1200.0, [r[:2] for r in seen[::20]]
    assert all(level == 'WARN' and 'learning again once the vessel has settled' in message
               for _, _, _, level, message in unexplained), unexplained[-1]
    again = [row for row in seen if row[0] > unexplained[-1][0] and row[0] < 3700.0]
    assert again and again[0][1] == 'learning', again[:2]
    assert 'again after an unexplained shift' in again[0][4], again[0]
    intact = [row for row in again if row[1] == 'intact']
    assert intact and intact[-1][0] > 3600.0, again[-3:]  # watching again before line1 fails
    assert all(level == 'WARN' and 'unexplained shift from' in message
               for _, _, _, level, message in intact), intact[-1]
    found = [row for row in seen if row[1] == 'identified']
    assert found and found[0][2] == line1.label and 3700.0 < found[0][0] <= 3700.0 + 300.0, \
        found[:1]
    assert [h['key'] for h in integrity.history] == ['unexplained', line1.key]
    assert 400.0 <= integrity.history[0]['t'] < integrity.history[0]['declared_s'] < 1200.0
    integrity.reset()
    assert integrity.history == []
    assert integrity.snapshot(failure=None).unexplained is None


class _Recorder:
    """A signature computation that records the currents it is asked for (answers none)."""

    busy = False

    def __init__(self, done, failed=None, logger=None):
        self.currents = []

    def submit(self, context, job):
        self.currents.append((job[0].current_speed, job[0].current_direction))

    def close(self):
        pass


@pytest.mark.parametrize('seed', [0, 1])
def test_the_signatures_wait_for_the_measured_current_to_settle(seed):
    """paper-g2 intact, default noise (current 0.05 m/s per component per sample), 1 Hz.

    The signatures are asked for once, for a current within the tolerance of the truth, after
    the filtered current's standard error fell to CURRENT_SETTLED (some 100 samples).
    """
    scenario = load('paper-g2')
    truth = (scenario.current_speed, scenario.current_direction)
    integrity = Integrity(_Logger(), compute=_Recorder)
    integrity.use(scenario)
    asked = []
    for sample, _, requested in replay(integrity, _stream(FieldVessel(scenario.source,
                                                                      seed=seed), {}, 400.0),
                                       _scenario_for(scenario), update_interval=1.0):
        if requested:
            asked.append(sample.t)
    currents = integrity._worker.currents
    assert len(currents) == 1 == len(asked), (asked, currents)
    speed, direction = currents[0]
    turn = (direction - truth[1] + math.pi) % (2.0 * math.pi) - math.pi
    assert abs(speed - truth[0]) <= CURRENT_TOLERANCE[0], (speed, truth)
    assert abs(turn) <= CURRENT_TOLERANCE[1], (direction, truth)
    assert 20.0 <= asked[0] <= 250.0, asked
    print(f'seed {seed}: signatures asked at {asked[0]:.0f} s for {speed:.4f} m/s '
          f'(truth {truth[0]:.4f}), {math.degrees(turn):+.2f} deg')


def test_signatures_of_the_scenario_current_are_replaced_once_the_measured_one_settles():
    scenario = load('paper-g2')
    integrity = Integrity(_Logger(), compute=_Recorder)
    integrity.use(scenario)
    assert integrity.request(scenario)  # no current measured: the scenario's
    for k in range(200):  # a measured current 0.03 m/s faster, settled
        integrity.add(SensorSample(
            t=float(k), current=(scenario.current_speed + 0.03, 0.0), current_uncertainty=0.02
            if k < 150 else 0.004))
        moved = with_current(scenario, scenario.current_speed + 0.03, 0.0)
        asked = integrity.request(moved)
        assert asked == (k >= 150), (k, integrity.waiting)
        if asked:
            break
    assert integrity.waiting is None
    assert not integrity.request(moved)  # once


def test_a_killed_worker_is_restarted_and_its_statuses_say_so_meanwhile(monkeypatch):
    """SIGKILL of the signature and the distances workers (this test's own children, by PID).

    Both are restarted after the backoff (made 3 s here so the WARN can be seen); meanwhile
    the integrity status and the stability status's distance part are WARN; the restarted
    workers answer jobs; distances missing for more than three periods are WARN.
    """
    monkeypatch.setattr(worker, 'RESTART_BACKOFF', (3.0, 6.0))
    logger = _Logger()
    failures = []
    integrity = Integrity(logger)
    found = live_distances.LiveDistances(logger, lambda: None, lambda *answer: None)
    try:
        sig = integrity._worker
        sig._failed = lambda context, reason: failures.append(reason)
        sig.submit(None, (None, 1.0, 1.0, (1.67, 1.25), IdentifySettings()))  # a bad job
        deadline = time.monotonic() + 60.0
        while not failures and time.monotonic() < deadline:
            time.sleep(0.1)
        assert failures and 'Scenario expected' in failures[0], failures
        pids = {'signatures': sig.pid, 'distances': found._worker.pid}
        for pid in pids.values():
            assert psutil.Process(pid).ppid() == os.getpid()  # our own child
            os.kill(pid, signal.SIGKILL)
        deadline = time.monotonic() + 10.0
        while not (integrity.worker_state and found._worker.down) and \
                time.monotonic() < deadline:
            time.sleep(0.05)
        assert integrity.worker_state and 'SIGKILL' in integrity.worker_state
        level, message, values = integrity_status(IntegritySnapshot(
            why='waiting', worker=integrity.worker_state))
        assert level == 'WARN' and 'signature worker down' in message
        values = {}
        level, message = found.raise_status(1.0, 'OK', 'region I', values)
        assert level == 'WARN' and 'distances worker down' in message, message
        deadline = time.monotonic() + 30.0
        while (integrity.worker_state or found._worker.down) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert integrity.worker_state is None and found._worker.down is None
        assert sig.pid != pids['signatures'] and found._worker.pid != pids['distances']
        assert sig.restarts == 1 and found._worker.restarts == 1
        for pid in pids.values():  # reaped, not left defunct
            assert not psutil.pid_exists(pid) or \
                psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
        sig.submit(None, (None, 1.0, 1.0, (1.67, 1.25), IdentifySettings()))
        deadline = time.monotonic() + 60.0
        while len(failures) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        assert len(failures) == 2, failures  # the new process answers
        assert any('restarted' in line for line in logger.lines), logger.lines
        level, message = found.raise_status(1.0, 'OK', 'region I', {})  # no answer for > 3 s
        assert level == 'WARN' and 'no distances for' in message, message
        assert found.raise_status(0.0, 'OK', 'region I', {}) == ('OK', 'region I')
    finally:
        integrity.close()
        found.close()

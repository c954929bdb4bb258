# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The integrity policy: which condition is the mooring in.

One policy for the live monitor (:mod:`moor_ros.ros.monitor_node`) and the offline evaluation
(``moor field-eval``, :mod:`moor_ros.tools.field_eval`); no ROS here except the logger it is
given.

:class:`Integrity` feeds the identifier (:mod:`moor_ros.model.integrity.identify`) with the
sensor samples (:class:`~moor_ros.model.integrity.sample.SensorSample`), keeps the condition
signatures (:mod:`moor_ros.model.integrity.signatures`) up to date (at the start, for every new
scenario, and when the current has moved :data:`RECOMPUTE_SPEED` or turned
:data:`RECOMPUTE_TURN` from the one they were computed for, but never while an event is being
identified), and holds the verdict. How the signatures are computed is pluggable: in a worker
process live (:func:`in_worker`), here and now offline (:class:`InProcess`). :func:`replay`
drives the policy through a stream of samples as the offline evaluation does.

The signatures wait for the measured current to settle: they are computed for the filtered
current once its standard error is at most :data:`CURRENT_SETTLED` (or it has averaged
:data:`~moor_ros.monitor.current.CURRENT_TIME_CONSTANT` seconds), and signatures computed for
the scenario's current (before any measurement) are replaced once the measured one has
settled.

**Failures in sequence.** A verdict ``identified`` is recorded in :attr:`Integrity.history`;
then, once the vessel has settled (its filtered pose moved less than :data:`SETTLE_SHARE` of
``min_shift`` and its tensions less than that share of ``min_tension_change`` over half the
baseline lag), the damaged mooring becomes the reference (:attr:`Integrity.reference`): its
own conditions (each remaining line failed, each remaining buoy lost) get signatures in the
damaged system and a new identifier learns on it, so a further failure is identified too. Its
label is the combined condition's (``line1 failed, line3 failed``). :meth:`Integrity.reset`
(the monitor's ``~/reset_integrity``, after a repair or a false alarm) goes back to the
nominal scenario and learns again, once the vessel has settled.

**After an unexplained shift.** A verdict ``unexplained`` (a shift no condition explains) goes
to the history too (key :data:`UNEXPLAINED`); once the vessel has settled, judged on its pose
less the intact response to the environment (weather that keeps moving it is no unrest), the
identifier learns a new baseline on the same reference and watches again, also without
``sequence``: an unexplained event that never closed would blind it to every later failure. The
status stays WARN, naming the unexplained shift, until the operator's reset clears the history
(:mod:`moor_ros.monitor.integrity_status`).
"""

import dataclasses
import json
import logging
import math
import threading
import time

from moor_ros.model.integrity import fit as signature_fit
from moor_ros.model.integrity.conditions import (Condition, damaged_scenario, INTACT,
                                                 SAFETY_FACTORS)
from moor_ros.model.integrity.identify import Identifier, Verdict
from moor_ros.model.integrity.sample import SensorSample
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.scenario import Scenario
from moor_ros.monitor.current import CURRENT_TIME_CONSTANT
from moor_ros.monitor.integrity_status import IntegritySnapshot
from moor_ros.monitor.worker import ModelWorker

SIGNATURE_DURATION = 3600.0  # [s] predicted transient per condition
SIGNATURE_INTERVAL = 10.0  # [s] its sampling
RECOMPUTE_SPEED = 0.1  # [m/s] signatures are recomputed when the current moves this much ...
RECOMPUTE_TURN = math.radians(10.0)  # ... or turns this much [rad]
UPDATE_INTERVAL = 10.0  # [s] sensor time between the verdicts of :func:`replay`
JUDGING = ('event', 'identified', 'unexplained')  # states whose signatures are kept
UNEXPLAINED = 'unexplained'  # the history's key of an unexplained shift
RELEARN = ('reset', 'unexplained')  # pending references taken also without ``sequence``
CACHE_SIZE = 16  # signature answers :class:`InProcess` keeps for the whole process
CURRENT_SETTLED = 0.005  # [m/s] standard error of the filtered current the signatures wait for
SETTLE_SHARE = 0.5  # a new reference waits for the vessel to move less than this share of the
# event thresholds (min_shift, min_tension_change) over half the baseline lag


def in_worker(done, failed, logger) -> ModelWorker:
    """Compute the signatures in a worker process of their own (the live monitor).

    A :class:`~moor_ros.monitor.worker.ModelWorker` running
    :func:`moor_ros.model.integrity.fit.serve`; ``done(context, answer, elapsed [s])`` and
    ``failed(context, reason)`` are called from its thread.
    """
    return ModelWorker(signature_fit.serve, done, logger, 'moor_monitor signatures',
                       failed=failed)


_CACHE = {}  # job key: (Signatures, confusions), for the whole process


class InProcess:
    """Compute the signatures here and now (offline runs), cached for the whole process.

    :meth:`submit` computes the job (:func:`moor_ros.model.integrity.fit.compute_with_confusions`,
    or the cached answer of an equal job: the same scenario source, current included, and
    settings) and calls ``done`` before it returns. A model error is raised to the caller of
    :meth:`Integrity.request` (offline there is nothing to go on without signatures).

    Args:
        done: called with (context, answer, elapsed [s]).
        failed: unused (errors are raised).
        logger: unused.
    """

    busy = False  # a job is never waiting

    def __init__(self, done, failed=None, logger=None):
        self._done = done

    def submit(self, context, job):
        """Compute ``job`` (as the worker would receive it) and hand the answer to ``done``."""
        scenario, duration, interval, factors, settings = job
        key = (json.dumps(scenario.source, sort_keys=True, default=str), duration, interval,
               tuple(factors), settings)
        started = time.monotonic()
        if key not in _CACHE:
            if len(_CACHE) >= CACHE_SIZE:
                _CACHE.pop(next(iter(_CACHE)))
            _CACHE[key] = signature_fit.compute_with_confusions(scenario, duration, interval,
                                                                factors, settings)
        self._done(context, _CACHE[key], time.monotonic() - started)

    def close(self):
        """Nothing to stop."""


class Integrity:
    """Identifier, signatures and verdict of one monitor (live) or one run (offline).

    Args:
        logger: the node's logger (default the ``logging`` logger of this module).
        settings: the identifier's tuning.
        safety_factors: (intact, damaged) factors on the breaking strength.
        compute: how the signatures are computed: ``compute(done, failed, logger)`` returns
            an object with ``busy``, ``submit(context, job)`` and ``close()``;
            :func:`in_worker` (default, live) or :class:`InProcess` (offline).
        sequence: after a verdict, watch the damaged mooring (failures in sequence); False:
            the first verdict stays (:func:`replay`'s default, one failure per run).

    Attributes:
        reference: the :class:`~moor_ros.model.integrity.conditions.Condition` now taken as
            the reference (intact, or the damage identified so far).
        history: the verdicts, oldest first: dicts ``t`` (sensor time from which the data
            singled the condition out [s]), ``key``, ``label`` (the combined condition's),
            ``declared_s`` (sensor time it was declared [s]).
    """

    def __init__(self, logger=None, settings: IdentifySettings = IdentifySettings(),
                 safety_factors=SAFETY_FACTORS, compute=in_worker, sequence: bool = True):
        self._logger = logger if logger is not None else logging.getLogger(__name__)
        self.settings = settings
        self.safety_factors = tuple(safety_factors)
        self.sequence = sequence
        self._lock = threading.Lock()
        self.identifier = None
        self.base = None  # the intact system the signatures are for
        self.signatures = None
        self.verdict = None
        self.failure = None  # why the signatures could not be computed
        self.reference = INTACT
        self.history = []
        self.waiting = None  # why no signatures are asked for yet, or None
        self._requested = None
        self._measured = False  # the signatures were asked for a measured current
        self._pending = None  # (what, condition): a new reference awaiting a settled vessel
        self._judged = False  # the identifier's verdict is in the history
        self._raw = None  # the identifier's newest verdict
        self._generation = 0  # of the identifier: answers for an older one are dropped
        self._kept = {}  # reference key: (signatures, confusions) last computed for it
        self._current = None  # (first, newest sensor time, samples, standard error) of the
        # filtered measured current
        self._worker = compute(self._on_signatures, self._on_failure, self._logger)

    def close(self):
        """Stop the signature computation (the worker process, live)."""
        self._worker.close()

    @property
    def worker_state(self):
        """Why the signature worker is not available (restarting), or None."""
        return getattr(self._worker, 'down', None)

    def use(self, system, settings: IdentifySettings = None):
        """Watch a new intact system (None: nothing).

        ``system``: the intact :class:`~moor_ros.model.system.MooringSystem` (or its
        :class:`~moor_ros.model.scenario.Scenario`: only its lines' names are read). The
        identification starts anew (with ``settings`` when given), from the intact reference,
        with an empty history.
        """
        with self._lock:
            if settings is not None:
                self.settings = settings
            self.base = system
            self.history = []
            self._kept = {}
            self._start(INTACT)

    def reset(self) -> tuple:
        """Go back to the nominal scenario and learn again (after a repair or a false alarm).

        The reference becomes intact and the history is cleared; a new identifier learns once
        the vessel has settled. Returns (done, message for the operator).
        """
        with self._lock:
            if self.base is None:
                return False, 'no scenario is watched'
            was = self.reference.label
            pending = self._pending
            self.history = []
            if self.identifier is None or self.identifier.drift(0.0) is None:
                self._start(INTACT)
                message = 'learning from the nominal scenario'
            else:
                self.reference = INTACT
                self._pending = ('reset', INTACT)
                message = ('learning from the nominal scenario once the vessel has settled '
                           '(it moves less than half the event thresholds)')
            if pending is not None and pending[0] == 'identified':
                was = pending[1].label
        self._logger.warning(f'integrity: reset by the operator (was {was}): {message}')
        return True, f'integrity reset (was {was}): {message}'

    def _start(self, reference: Condition):
        """Take ``reference`` as the mooring watched now (the lock held)."""
        self.reference = reference
        self._pending = None
        self._judged = False
        self._raw = None
        self._generation += 1
        self.verdict = None
        self.failure = None
        self._requested = None
        self._measured = False
        self.signatures = None
        if self.base is None:
            self.identifier = None
            return
        scenario = getattr(self.base, 'scenario', self.base)
        if reference.damaged:
            scenario = damaged_scenario(scenario, reference)
        self.identifier = Identifier([line.name for line in scenario.lines], self.settings)
        kept = self._kept.get(reference.key)
        if kept is not None:
            self.signatures, self._measured = kept[0], kept[2]
            self.identifier.set_signatures(kept[0], kept[1])

    @property
    def condition(self) -> Condition:
        """All the damage identified so far: intact until a damaged condition is identified."""
        pending = self._pending
        if pending is not None and pending[0] == 'identified':
            return pending[1]
        return self.reference

    def values(self) -> dict:
        """Diagnostic values of the sequence: ``reference`` and ``history``."""
        with self._lock:
            return self._values()

    def _values(self) -> dict:
        """:meth:`values` (the lock held)."""
        return {'reference': self.reference.label,
                'history': '; '.join(f'{h["label"]} from {h["t"]:.0f} s (declared '
                                     f'{h["declared_s"]:.0f} s)' for h in self.history)
                or 'none'}

    def snapshot(self, **given) -> IntegritySnapshot:
        """Take what the integrity status is made of, at one moment (under the lock).

        The verdict, signatures, failure, reference, sequence values, waiting and worker state
        are this identification's; ``given`` (fields of
        :class:`~moor_ros.monitor.integrity_status.IntegritySnapshot`) adds the others or
        replaces them, e.g. the verdict the caller has just had from :meth:`update`.
        """
        with self._lock:
            unexplained = [h for h in self.history if h['key'] == UNEXPLAINED]
            mine = {'verdict': self.verdict, 'signatures': self.signatures,
                    'failure': self.failure, 'reference': self.reference,
                    'sequence': self._values(), 'waiting': self.waiting,
                    'unexplained': f'{unexplained[-1]["label"]} from {unexplained[-1]["t"]:.0f} s'
                    if unexplained else None}
        mine['worker'] = self.worker_state
        mine.update(given)
        return IntegritySnapshot(**mine)

    # --- samples -------------------------------------------------------------------------------

    def add(self, sample: SensorSample) -> str:
        """Add a sensor sample (its current the filtered one); None or why a part was rejected.

        See :meth:`moor_ros.model.integrity.identify.Identifier.add`.
        """
        with self._lock:
            if sample.current is not None:
                first, _, n, _ = self._current or (sample.t, sample.t, 0, 0.0)
                self._current = (first, sample.t, n + 1, float(sample.current_uncertainty))
            if self.identifier is None:
                return None
            return self.identifier.add(sample)

    def _current_settled(self):
        """Tell whether the measured current has settled; (settled, why not).

        Settled: a standard error of at most :data:`CURRENT_SETTLED`, or a filter that has
        averaged a whole time constant (sparse samples never get below the former).
        """
        if self._current is None:
            return True, None
        first, newest, n, error = self._current
        if (n >= 2 and error <= CURRENT_SETTLED) or newest - first >= CURRENT_TIME_CONSTANT:
            return True, None
        return False, (f'waiting for the measured current to settle (standard error '
                       f'{error:.4f} m/s of {CURRENT_SETTLED} m/s, {n} samples)')

    # --- signatures ----------------------------------------------------------------------------

    def request(self, scenario: Scenario) -> bool:
        """Ask for signatures of ``scenario`` when there are none for its current yet.

        ``scenario``: the intact one under the current in use (live
        :meth:`moor_ros.monitor.current.CurrentInUse.scenario`); the computation gets it in the
        reference condition. Asked for once a measured current has settled (or no current was
        measured), again when the signatures are far from its current (:func:`far`) or were
        computed before the measured current settled; never while an event is being
        identified (the newest verdict's state in :data:`JUDGING`), the vessel is settling for
        a new reference, or a computation is under way. Returns whether it asked.
        """
        speed, direction = scenario.current_speed, scenario.current_direction
        with self._lock:
            if self.base is None or self._worker.busy or self._pending is not None:
                return False
            if self.verdict is not None and self.verdict.state in JUDGING:
                return False
            settled, self.waiting = self._current_settled()
            if not settled:
                return False
            measured = self._current is not None
            have = self._requested if self.signatures is None else self.signatures.current
            if have is not None and not far(have, (speed, direction)) and \
                    (self._measured or not measured):
                return False
            self._requested = (speed, direction)
            self._measured = measured
            context = (self._generation, measured)
            reference = self.reference
        if reference.damaged:
            scenario = damaged_scenario(scenario, reference)
        self._worker.submit(context, (scenario, SIGNATURE_DURATION, SIGNATURE_INTERVAL,
                                      self.safety_factors, self.settings))
        return True

    def _on_signatures(self, context, answer, elapsed):
        result, confusions = answer
        with self._lock:
            if context[0] != self._generation or self.identifier is None:
                return  # the scenario or the reference was replaced meanwhile
            if self.signatures is not None and self.verdict is not None and \
                    self.verdict.state in JUDGING:
                return  # an event is judged on the signatures it started with
            self.signatures = result
            self._measured = context[1]
            self._kept[self.reference.key] = (result, confusions, context[1])
            self.identifier.set_signatures(result, confusions)
            reference = self.reference
        where = f' of {reference.label}' if reference.damaged else ''
        self._logger.info(f'integrity: signatures of {len(result.items)} conditions{where} in '
                          f'{elapsed:.1f} s')

    def _on_failure(self, context, reason):
        with self._lock:
            if context[0] == self._generation:
                self.failure = reason

    # --- verdict -------------------------------------------------------------------------------

    def update(self, t):
        """Return the verdict at sensor time ``t`` (None: nothing watched or no sample yet).

        A first ``identified`` verdict of the present reference goes to :attr:`history`; with
        ``sequence``, the damaged mooring becomes the reference once the vessel has settled.
        """
        with self._lock:
            if self.identifier is None:
                return None
            settling = self._pending is not None and self._raw is not None and (
                self.sequence or self._pending[0] in RELEARN)
            # while the vessel settles for a new reference nothing is judged: no refits
            raw = self._raw if settling else self.identifier.update(t)
            self._raw = raw
            if raw.state == 'identified' and not self._judged:
                self._judged = True
                total = self._total(raw.key)
                self.history.append({'t': raw.first_reached, 'key': total.key,
                                     'label': total.label, 'declared_s': raw.declared})
                self._pending = ('identified', total)
            elif raw.state == 'unexplained' and not self._judged:
                self._judged = True
                self.history.append({'t': raw.event_time, 'key': UNEXPLAINED,
                                     'label': 'unexplained shift', 'declared_s': t})
                self._pending = ('unexplained', self.reference)
            settled = None
            if self._pending is not None and (self.sequence or self._pending[0] in RELEARN):
                settled = self._settled(corrected=self._pending[0] == 'unexplained')
                if settled is True:
                    again = self._pending[0] == 'unexplained'
                    self._logger.warning(f'integrity: the vessel has settled; watching the '
                                         f'mooring as {self._pending[1].label}'
                                         + (' again (after an unexplained shift)' if again
                                            else ''))
                    self._start(self._pending[1])
                    if again:
                        self.identifier.restart('again after an unexplained shift')
                    raw = self.identifier.update(t)
            self.verdict = self._published(raw, settled)
            return self.verdict

    def _total(self, key: str) -> Condition:
        """Return the reference's damage with that of a condition key of its signatures."""
        try:
            s = self.signatures.by_key(key).summary
            more = Condition(failed_lines=s.failed_lines, lost_buoys=s.lost_buoys)
        except (KeyError, AttributeError):
            more = Condition.from_key(key)
        return self.reference.union(more)

    def _settled(self, corrected: bool = False):
        """Return True when the vessel has settled for a new reference, else why not (a text).

        ``corrected``: judged on the pose less the intact response to the environment (after an
        unexplained shift, in weather that keeps moving the vessel).
        """
        s = self.settings
        window = 0.5 * s.baseline_lag
        drift = self.identifier.drift(window, corrected)
        if drift is None:
            return f'collecting {window:.0f} s of filtered pose to see it has settled'
        pose, tension = drift
        if pose <= SETTLE_SHARE * s.min_shift and not (
                tension > SETTLE_SHARE * s.min_tension_change):
            return True
        text = f'moved {pose:.1f} m'
        if corrected:
            text += " beyond the environment's effect"
        if math.isfinite(tension):
            text += f', tensions {100.0 * tension:.1f} %'
        return f'{text} in the last {window:.0f} s'

    def _published(self, raw: Verdict, settled) -> Verdict:
        """Return the verdict as the monitor says it: damage combined with the reference's."""
        pending = self._pending
        if pending is not None and pending[0] == 'reset':
            return _learning(raw, f'reset by the operator: learning from the nominal scenario '
                                  f'once the vessel has settled ({settled})')
        if pending is not None and pending[0] == 'unexplained' and raw.state == 'unexplained':
            return dataclasses.replace(raw, message=f'{raw.message}; learning again once the '
                                                    f'vessel has settled ({settled})')
        if raw.state == 'identified':
            total = self._total(raw.key)
            message = raw.message.replace(raw.label, total.label, 1)
            if pending is not None and self.sequence and isinstance(settled, str):
                message += (f'; the damaged mooring is watched once the vessel has settled '
                            f'({settled})')
            return dataclasses.replace(raw, label=total.label, key=total.key, message=message)
        if self.reference.damaged and raw.state in ('learning', 'intact'):
            return dataclasses.replace(raw, label=self.reference.label, key=self.reference.key)
        return raw


def _learning(raw: Verdict, message: str) -> Verdict:
    """Return a ``learning`` verdict with ``message`` (nothing identified)."""
    nan = math.nan
    return dataclasses.replace(raw, state='learning', label='unknown', key='unknown',
                               residuals={k: nan for k in raw.residuals}, first_reached=nan,
                               declared=nan, event_time=nan, candidates=(), message=message)


def far(a, b) -> bool:
    """Return whether two currents (speed [m/s], direction [rad]) are far enough to recompute.

    More than :data:`RECOMPUTE_SPEED` apart in speed or :data:`RECOMPUTE_TURN` in direction.
    """
    turn = abs((a[1] - b[1] + math.pi) % (2.0 * math.pi) - math.pi)
    return abs(a[0] - b[0]) > RECOMPUTE_SPEED or turn > RECOMPUTE_TURN


def replay(integrity: Integrity, samples, scenario_for, update_interval: float = UPDATE_INTERVAL,
           sequence: bool = False):
    """Drive ``integrity`` through a stream of samples; yield ``(sample, verdict, requested)``.

    Every sample goes to :meth:`Integrity.add`. At the first sample and then every
    ``update_interval`` seconds of sensor time the verdict is updated
    (:meth:`Integrity.update`) and then signatures are asked for under ``scenario_for(sample)``
    (:meth:`Integrity.request`, whose answer is ``requested``). Without ``sequence`` (one
    failure per run) the first verdict stays and, once the state is ``identified``, only the
    last sample's update is made (a verdict is never revised, and an update then changes
    nothing but the residuals it reports, whose fits are most of a run's time); with
    ``sequence`` the damaged mooring becomes the reference and every update is made.
    """
    integrity.sequence = sequence
    next_update, identified, last, reported = -math.inf, False, None, None
    for sample in samples:
        integrity.add(sample)
        last = sample
        if sample.t >= next_update:
            next_update = sample.t + update_interval
            if not identified:
                verdict = integrity.update(sample.t)
                identified = verdict.state == 'identified' and not sequence
                reported = sample
                yield sample, verdict, integrity.request(scenario_for(sample))
    if identified and last is not reported:
        yield last, integrity.update(last.t), False

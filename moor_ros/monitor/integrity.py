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
"""

import json
import logging
import math
import threading
import time

from moor_ros.model.integrity import fit as signature_fit
from moor_ros.model.integrity.conditions import Condition, INTACT, SAFETY_FACTORS
from moor_ros.model.integrity.identify import Identifier
from moor_ros.model.integrity.sample import SensorSample
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.scenario import Scenario
from moor_ros.monitor.worker import ModelWorker

SIGNATURE_DURATION = 3600.0  # [s] predicted transient per condition
SIGNATURE_INTERVAL = 10.0  # [s] its sampling
RECOMPUTE_SPEED = 0.1  # [m/s] signatures are recomputed when the current moves this much ...
RECOMPUTE_TURN = math.radians(10.0)  # ... or turns this much [rad]
UPDATE_INTERVAL = 10.0  # [s] sensor time between the verdicts of :func:`replay`
JUDGING = ('event', 'identified', 'unexplained')  # states whose signatures are kept
CACHE_SIZE = 16  # signature answers :class:`InProcess` keeps for the whole process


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
    """

    def __init__(self, logger=None, settings: IdentifySettings = IdentifySettings(),
                 safety_factors=SAFETY_FACTORS, compute=in_worker):
        self._logger = logger if logger is not None else logging.getLogger(__name__)
        self.settings = settings
        self.safety_factors = tuple(safety_factors)
        self._lock = threading.Lock()
        self.identifier = None
        self.base = None  # the intact system the signatures are for
        self.signatures = None
        self.verdict = None
        self.failure = None  # why the signatures could not be computed
        self._requested = None
        self._worker = compute(self._on_signatures, self._on_failure, self._logger)

    def close(self):
        """Stop the signature computation (the worker process, live)."""
        self._worker.close()

    def use(self, system, settings: IdentifySettings = None):
        """Watch a new intact system (None: nothing).

        ``system``: the intact :class:`~moor_ros.model.system.MooringSystem` (or its
        :class:`~moor_ros.model.scenario.Scenario`: only its lines' names are read). The
        identification starts anew (with ``settings`` when given).
        """
        with self._lock:
            if settings is not None:
                self.settings = settings
            self.base = system
            self.signatures = None
            self.verdict = None
            self.failure = None
            self._requested = None
            self.identifier = None if system is None else Identifier(
                [line.name for line in system.lines], self.settings)

    @property
    def condition(self) -> Condition:
        """The identified condition: intact until a damaged one is identified."""
        v = self.verdict
        if v is None or v.state != 'identified' or self.signatures is None:
            return INTACT
        try:
            s = self.signatures.by_key(v.key).summary
        except KeyError:
            return INTACT
        return Condition(failed_lines=s.failed_lines, lost_buoys=s.lost_buoys)

    # --- samples -------------------------------------------------------------------------------

    def add(self, sample: SensorSample) -> str:
        """Add a sensor sample (its current the filtered one); None or why a part was rejected.

        See :meth:`moor_ros.model.integrity.identify.Identifier.add`.
        """
        with self._lock:
            if self.identifier is None:
                return None
            return self.identifier.add(sample)

    # --- signatures ----------------------------------------------------------------------------

    def request(self, scenario: Scenario) -> bool:
        """Ask for signatures of ``scenario`` when there are none for its current yet.

        ``scenario``: the intact one under the current in use (live
        :meth:`moor_ros.monitor.current.CurrentInUse.scenario`; the computation gets this
        object). Also asked for when the signatures are far from its current (:func:`far`);
        never while an event is being identified (the newest verdict's state in
        :data:`JUDGING`) or a computation is under way. Returns whether it asked.
        """
        speed, direction = scenario.current_speed, scenario.current_direction
        with self._lock:
            if self.base is None or self._worker.busy:
                return False
            if self.verdict is not None and self.verdict.state in JUDGING:
                return False
            have = self._requested if self.signatures is None else self.signatures.current
            if have is not None and not far(have, (speed, direction)):
                return False
            self._requested = (speed, direction)
            base = self.base
        self._worker.submit(base, (scenario, SIGNATURE_DURATION, SIGNATURE_INTERVAL,
                                   self.safety_factors, self.settings))
        return True

    def _on_signatures(self, base, answer, elapsed):
        result, confusions = answer
        with self._lock:
            if base is not self.base or self.identifier is None:
                return  # the scenario was replaced meanwhile
            if self.signatures is not None and self.verdict is not None and \
                    self.verdict.state in JUDGING:
                return  # an event is judged on the signatures it started with
            self.signatures = result
            self.identifier.set_signatures(result, confusions)
        self._logger.info(f'integrity: signatures of {len(result.items)} conditions in '
                          f'{elapsed:.1f} s')

    def _on_failure(self, base, reason):
        with self._lock:
            if base is self.base:
                self.failure = reason

    # --- verdict -------------------------------------------------------------------------------

    def update(self, t):
        """Return the verdict at sensor time ``t`` (None: nothing watched or no sample yet)."""
        with self._lock:
            if self.identifier is None:
                return None
            self.verdict = self.identifier.update(t)
            return self.verdict


def far(a, b) -> bool:
    """Return whether two currents (speed [m/s], direction [rad]) are far enough to recompute.

    More than :data:`RECOMPUTE_SPEED` apart in speed or :data:`RECOMPUTE_TURN` in direction.
    """
    turn = abs((a[1] - b[1] + math.pi) % (2.0 * math.pi) - math.pi)
    return abs(a[0] - b[0]) > RECOMPUTE_SPEED or turn > RECOMPUTE_TURN


def replay(integrity: Integrity, samples, scenario_for, update_interval: float = UPDATE_INTERVAL):
    """Drive ``integrity`` through a stream of samples; yield ``(sample, verdict, requested)``.

    Every sample goes to :meth:`Integrity.add`. At the first sample and then every
    ``update_interval`` seconds of sensor time the verdict is updated
    (:meth:`Integrity.update`) and then signatures are asked for under ``scenario_for(sample)``
    (:meth:`Integrity.request`, whose answer is ``requested``). Once the state is
    ``identified`` only the last sample's update is made (a verdict is never revised, and an
    update then changes nothing but the residuals it reports, whose fits are most of a run's
    time).
    """
    next_update, identified, last, reported = -math.inf, False, None, None
    for sample in samples:
        integrity.add(sample)
        last = sample
        if sample.t >= next_update:
            next_update = sample.t + update_interval
            if not identified:
                verdict = integrity.update(sample.t)
                identified, reported = verdict.state == 'identified', sample
                yield sample, verdict, integrity.request(scenario_for(sample))
    if identified and last is not reported:
        yield last, integrity.update(last.t), False

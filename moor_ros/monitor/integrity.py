# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The stability monitor's integrity part: which condition is the mooring in.

No ROS here except the logger it is given.

It feeds the identifier (:mod:`moor_ros.model.integrity.identify`) with the sensor samples, keeps
the condition signatures (:mod:`moor_ros.model.integrity.signatures`) up to date in a worker
process (at the start, for every new scenario, and when the measured current has moved far from the
one they were computed for, but never while an event is being identified), and holds the verdict.
"""

import math
import threading

from moor_ros.model.integrity import fit as signature_fit
from moor_ros.model.integrity.conditions import Condition, INTACT, SAFETY_FACTORS
from moor_ros.model.integrity.identify import Identifier
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.scenario import Scenario
from moor_ros.monitor.worker import ModelWorker

SIGNATURE_DURATION = 3600.0  # [s] predicted transient per condition
SIGNATURE_INTERVAL = 10.0  # [s] its sampling
RECOMPUTE_SPEED = 0.1  # [m/s] signatures are recomputed when the current moves this much ...
RECOMPUTE_TURN = math.radians(10.0)  # ... or turns this much


class Integrity:
    """Identifier, signatures and verdict of one monitor.

    Args:
        logger: the node's logger.
        settings: the identifier's tuning.
        safety_factors: (intact, damaged) factors on the breaking strength.
    """

    def __init__(self, logger, settings: IdentifySettings = IdentifySettings(),
                 safety_factors=SAFETY_FACTORS):
        self._logger = logger
        self.settings = settings
        self.safety_factors = tuple(safety_factors)
        self._lock = threading.Lock()
        self.identifier = None
        self.base = None  # the intact system the signatures are for
        self.signatures = None
        self.verdict = None
        self.failure = None  # why the signatures could not be computed
        self._requested = None
        self._worker = ModelWorker(signature_fit.serve, self._on_signatures, logger,
                                   'moor_monitor signatures', failed=self._on_failure)

    def close(self):
        """Stop the worker process."""
        self._worker.close()

    def use(self, system, settings: IdentifySettings = None):
        """Watch a new intact system (None: nothing).

        The identification starts anew (with ``settings`` when given).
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

    def add_pose(self, t, pose) -> str:
        """Add a navigation sample; return None or why it was rejected."""
        with self._lock:
            if self.identifier is None:
                return None
            return self.identifier.add_pose(t, *pose)

    def add_current(self, t, current):
        """Add the filtered current the analysis uses [m/s], mooring frame."""
        with self._lock:
            if self.identifier is not None:
                self.identifier.add_current(t, *current)

    def add_tensions(self, t, tensions: dict) -> str:
        """Load-cell fairlead tensions [N]; returns None or why they were rejected."""
        with self._lock:
            if self.identifier is None:
                return None
            return self.identifier.add_tensions(t, tensions)

    # --- signatures ----------------------------------------------------------------------------

    def request(self, scenario: Scenario):
        """Ask for signatures of ``scenario`` when there are none for its current yet.

        ``scenario``: the intact one under the current in use
        (:meth:`moor_ros.monitor.current.CurrentInUse.scenario`; the worker gets this object). Also
        asked for when the signatures are far from its current; never while an event is being
        identified.
        """
        speed, direction = scenario.current_speed, scenario.current_direction
        with self._lock:
            if self.base is None or self._worker.busy:
                return
            if self.verdict is not None and self.verdict.state in ('event', 'identified',
                                                                   'unexplained'):
                return
            have = self._requested if self.signatures is None else self.signatures.current
            if have is not None and not _far(have, (speed, direction)):
                return
            self._requested = (speed, direction)
            base = self.base
        self._worker.submit(base, (scenario, SIGNATURE_DURATION, SIGNATURE_INTERVAL,
                                   self.safety_factors, self.settings))

    def _on_signatures(self, base, answer, elapsed):
        result, confusions = answer
        with self._lock:
            if base is not self.base or self.identifier is None:
                return  # the scenario was replaced meanwhile
            if self.signatures is not None and self.verdict is not None and \
                    self.verdict.state in ('event', 'identified', 'unexplained'):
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


def _far(a, b) -> bool:
    turn = abs((a[1] - b[1] + math.pi) % (2.0 * math.pi) - math.pi)
    return abs(a[0] - b[0]) > RECOMPUTE_SPEED or turn > RECOMPUTE_TURN

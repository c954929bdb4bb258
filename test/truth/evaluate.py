# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The package's identifier on MoorDyn-truth samples, offline (as ``moor field-eval`` runs it).

:func:`identify` drives :class:`moor_ros.monitor.integrity.Integrity` (signatures of the NOMINAL
scenario under the filtered current, computed in this process) through
:func:`moor_ros.monitor.integrity.replay`, exactly as
:func:`moor_ros.tools.field_eval.run_one` does, and returns the outcome of one run.
"""

from dataclasses import dataclass
import math

from moor_ros.model.integrity.conditions import Condition, INTACT
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.integrity.signatures import with_current
from moor_ros.model.scenario import load
from moor_ros.monitor.integrity import InProcess, Integrity, replay


@dataclass(frozen=True)
class Outcome:
    """One run's outcome (sensor times [s]).

    Attributes:
        truth: the true condition's label at the end.
        verdict: the first identified condition's label, or None.
        correct: that verdict names the true condition (and it is damaged).
        delay: the verdict's declaration minus the failure time (NaN when none / wrong).
        false: verdicts naming a wrong condition (0 or 1: a verdict is latched).
        first_event: sensor time the state first became ``event`` (NaN when never).
        final_state: the identifier's state at the end.
        residuals: ``{condition key: residual}`` at the end.
        events: how many times the state became ``event`` (an intact run's false alarms).
        event_s: sensor time spent in ``event`` [s] (between the updates that reported it).
    """

    truth: str
    verdict: str
    correct: bool
    delay: float
    false: int
    first_event: float
    final_state: str
    residuals: dict
    events: int = 0
    event_s: float = 0.0


def identify(scenario_name: str, samples, failure: Condition = INTACT,
             at_s: float = math.inf) -> Outcome:
    """Run the identifier on ``samples`` (current already low-passed, ``run_case``'s default)."""
    scenario = load(scenario_name)
    integrity = Integrity(compute=InProcess)
    integrity.use(scenario, IdentifySettings(heading_length=0.5 * scenario.vessel.hull.length))
    verdict, previous = None, None
    label, correct, delay, false, first_event = None, False, math.nan, 0, math.nan
    events, event_s, last_t = 0, 0.0, None

    def scenario_for(sample):
        cx, cy = sample.current
        return with_current(scenario, math.hypot(cx, cy), math.atan2(cy, cx))

    for sample, verdict, _ in replay(integrity, iter(samples), scenario_for):
        if previous == 'event':
            event_s += sample.t - last_t
        if verdict.state == 'event' and previous != 'event':
            events += 1
        if verdict.state == 'event' and math.isnan(first_event):
            first_event = sample.t
        last_t = sample.t
        if verdict.state == 'identified' and previous != 'identified':
            label = verdict.label
            truth_then = failure if verdict.first_reached >= at_s else INTACT
            correct = failure.damaged and label == truth_then.label
            if correct:
                delay = sample.t - at_s
            else:
                false += 1
        previous = verdict.state
    residuals = dict(verdict.residuals) if verdict is not None else {}
    return Outcome(failure.label, label, correct, delay, false, first_event,
                   verdict.state if verdict is not None else 'learning', residuals, events,
                   event_s)

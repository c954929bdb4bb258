# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Make the stability monitor's ``moor_monitor: integrity`` status.

Level, message and values of the identifier's verdict (no ROS here;
:mod:`moor_ros.monitor.integrity` holds the verdict).

ERROR when a damaged condition is identified (with the damaged mooring's region and margin),
while a damaged mooring is the reference (failures in sequence: the damage stays whatever the
identifier of the next failure says) or the condition signatures could not be computed, WARN
during an event, for an unexplained shift (also after the identifier has learned again, until
the operator's reset) or while the signature worker is down (restarting), STALE while learning
or without a verdict, else OK.
"""

from dataclasses import dataclass
import math

LEVELS = {'identified': 'ERROR', 'unexplained': 'WARN', 'event': 'WARN', 'learning': 'STALE'}


@dataclass(frozen=True)
class IntegritySnapshot:
    """What the integrity status is made of, taken at one moment.

    :meth:`moor_ros.monitor.integrity.Integrity.snapshot` fills it from the monitor's
    identification (under its lock, so that the parts belong together).

    Attributes:
        verdict: the :class:`~moor_ros.model.integrity.identify.Verdict`, or None.
        signatures: the :class:`~moor_ros.model.integrity.signatures.Signatures` in use, or
            None.
        failure: why the signatures could not be computed, or None.
        stability: the last analysis' :class:`~moor_ros.model.stability.Stability`, or None.
        why: the message without a verdict.
        reference: the :class:`~moor_ros.model.integrity.conditions.Condition` taken as the
            reference (:attr:`moor_ros.monitor.integrity.Integrity.reference`), or None.
        sequence: the values ``reference`` and ``history``
            (:meth:`moor_ros.monitor.integrity.Integrity.values`), or None.
        waiting: why no signatures are asked for yet (the measured current settling), or None.
        worker: why the signature worker is down (restarting), or None.
        expected_s: while there are no signatures (and no failure), about how long they take
            [s] (:func:`~moor_ros.model.integrity.signatures.expected_seconds`), or None.
        unexplained: the latest unexplained shift of the history, for people (``unexplained
            shift from 410 s``), or None: the status stays WARN after the identifier has
            learned again, until the operator's reset clears the history.
    """

    verdict: object = None
    signatures: object = None
    failure: str = None
    stability: object = None
    why: str = ''
    reference: object = None
    sequence: dict = None
    waiting: str = None
    worker: str = None
    expected_s: float = None
    unexplained: str = None


def integrity_status(snapshot: IntegritySnapshot) -> tuple:
    """Return (level, message, values) of the identification in ``snapshot``."""
    verdict, signatures, stability = snapshot.verdict, snapshot.signatures, snapshot.stability
    failure, waiting, expected_s = snapshot.failure, snapshot.waiting, snapshot.expected_s
    reference, worker = snapshot.reference, snapshot.worker
    values = {'condition': verdict.label if verdict is not None else 'unknown',
              'state': verdict.state if verdict is not None else 'learning'}
    if verdict is None:
        level, message = 'STALE', snapshot.why
    else:
        values.update({
            'first_reached_s': f'{verdict.first_reached:.3f}',
            'declared_s': f'{verdict.declared:.3f}',
            'event_s': f'{verdict.event_time:.3f}',
            'shift_x_m': f'{verdict.shift[0]:.3f}', 'shift_y_m': f'{verdict.shift[1]:.3f}',
            'shift_yaw_deg': f'{math.degrees(verdict.shift[2]):.4f}',
            'candidates': ','.join(verdict.candidates)})
        values.update({f'residual.{k}': f'{r:.4f}' for k, r in verdict.residuals.items()})
        values['undetectable'] = '; '.join(f'{k}: {reason}' for k, reason in
                                           verdict.undetectable.items()) or 'none'
        values['confusable'] = '; '.join(
            f'{k} ~ ' + ', '.join(f'{o} ({r:.2f})' for o, r in near.items())
            for k, near in verdict.confusable.items()) or 'none'
        level = LEVELS.get(verdict.state, 'OK')
        message = verdict.message
        if verdict.state == 'identified' and stability is not None:
            message = (f'{verdict.label}: damaged mooring in region {stability.region}, '
                       f'margin {stability.margin:.3e} 1/s')
    if signatures is not None:
        values['signatures_current_speed'] = f'{signatures.current[0]:.4f}'
        values['signatures_time_s'] = f'{signatures.elapsed:.2f}'
    elif failure:
        level, message = 'ERROR', f'no condition signatures: {failure}'
    elif waiting:
        message = f'{message} ({waiting})'
    elif expected_s is not None and math.isfinite(expected_s):
        values['signatures_expected_s'] = f'{expected_s:.1f}'
        if verdict is not None and verdict.state == 'learning':
            message = f'{message} (about {max(1, round(expected_s))} s)'
    if waiting:
        values['signatures_waiting'] = waiting
    values.update(snapshot.sequence or {})
    if reference is not None and reference.damaged and (
            verdict is None or verdict.state != 'identified'):
        level = 'ERROR'
        message = f'{reference.label} (the reference now): {message}'
        if stability is not None:
            message += f'; damaged mooring in region {stability.region}'
    if snapshot.unexplained and level in ('OK', 'STALE'):
        level = 'WARN'
        message = (f'{message}; {snapshot.unexplained} before, not identified '
                   f'(~/reset_integrity clears it)')
    if worker:
        values['worker'] = worker
        if level in ('OK', 'STALE'):
            level = 'WARN'
        message = f'{message}; signature worker down: {worker}'
    return level, message, values

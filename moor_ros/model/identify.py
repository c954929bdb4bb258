# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Which condition is the mooring in? Identification from a vessel's sensor stream.

The identifier sees what a real vessel gives: position and heading (navigation), the current
(a current meter) and, where fitted, fairlead tensions (load cells). It never sees buoys. The
model is wrong by some per cent in its hull coefficients and chain weight and knows nothing of
an unmodelled steady load, so the absolute position says little; what survives is the *shift*
of the mean position, heading and tensions against a baseline, compared with each condition's
predicted shift history (:mod:`.signatures`).

1. **Filters.** Position, heading and tensions are low-pass filtered (time constant
   ``pose_time_constant``, exact for irregular sampling); a sample that jumps further than a
   vessel can move is rejected (``jump_gate``), and a jump that persists restarts the baseline.
2. **Baseline.** The filtered pose ``baseline_lag`` seconds ago, corrected for the change of the
   measured current since then with the model's sensitivity of the intact equilibrium.
3. **Event.** When the shift from the baseline exceeds ``min_shift`` (position, heading scaled by
   ``heading_length``) or a tension changes by more than ``min_tension_change``, the baseline is
   frozen.
4. **Residuals.** For each condition, the observed shift history since shortly before the event
   is fitted by the predicted transient with a free onset time (up to ``max_onset_lead`` before
   the event) and a free time scale (``time_scales``: the model's damping is uncertain). The
   residual is the largest normalised misfit over the history: the misfit divided by
   ``min_shift`` plus ``model_allowance`` times the predicted shift (the model's error grows with
   the shift it predicts). The intact condition predicts no shift. Residual <= ``accept``: the
   data are consistent with the condition.
5. **Verdict.** A condition is identified when it is consistent and every other condition has
   a residual above ``reject`` and above ``separation`` times its own, for ``confirm_time``
   seconds on end. A shift that no
   condition explains for ``unexplained_after`` seconds is reported as unexplained. A verdict is
   never revised automatically (a broken line does not heal).
6. **Undetectable** conditions (a predicted peak shift below twice ``min_shift`` and, without
   load cells, no tension signature) are reported as such with their numbers, never guessed.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from .jobs import serve_jobs
from .scenario import parse
from .signatures import compute, Signatures

STATES = ('learning', 'intact', 'event', 'identified', 'unexplained')
REFRESH_IDENTIFIED = 60.0  # [s] residuals of an identified condition are refreshed this often


@dataclass(frozen=True)
class IdentifySettings:
    """Tuning of the identifier (times in the sensor clock)."""

    pose_time_constant: float = 60.0  # [s] low-pass of position, heading, tensions
    baseline_lag: float = 1200.0  # [s] how far back the baseline is taken
    min_shift: float = 2.0  # [m] smallest shift that is an event; the pose tolerance
    heading_length: float = 130.0  # [m/rad] weight of heading against position (~ L/2)
    min_tension_change: float = 0.05  # [-] relative fairlead tension change that is an event
    model_allowance: float = 0.35  # [-] tolerated error of a predicted shift's size, relative
    direction_allowance: float = 0.15  # [-] tolerated error across a predicted shift, relative
    accept: float = 1.0  # residual up to which a condition is consistent
    reject: float = 1.5  # residual from which a condition is ruled out ...
    separation: float = 3.0  # ... and which must exceed this many times the best one's
    confirm_time: float = 60.0  # [s] a verdict must hold this long
    unexplained_after: float = 1800.0  # [s] after the event with no consistent condition
    max_onset_lead: float = 900.0  # [s] the failure may precede the event by this much
    onset_step: float = 30.0  # [s] grid of the onset time
    time_scales: tuple = (0.8, 1.0, 1.25)  # [-] the model's transient may run slower/faster
    current_deadband: float = 0.01  # [m/s] current changes below this (or below five times
    # the filtered current's own standard error) are not corrected for
    history_interval: float = 10.0  # [s] decimation of the filtered history
    history_length: float = 7200.0  # [s] history kept
    jump_gate: float = 30.0  # [m] a sample this far beyond where the vessel can be is rejected
    max_speed: float = 3.0  # [m/s] fastest a moored vessel moves (for the jump gate)
    jump_reset: float = 30.0  # [s] a jump persisting this long restarts the baseline

    def __post_init__(self):
        """Every number must be finite and positive (ValueError naming it)."""
        for name, value in self.__dict__.items():
            values = value if isinstance(value, tuple) else (value,)
            if not values or not all(isinstance(v, (int, float)) and math.isfinite(v)
                                     and v > 0 for v in values):
                raise ValueError(f'{name} = {value!r}: must be finite and > 0')
        if self.reject < self.accept:
            raise ValueError(f'reject = {self.reject}: must be >= accept = {self.accept}')


@dataclass(frozen=True)
class Verdict:
    """The identifier's answer at one time.

    Attributes:
        state: one of :data:`STATES`.
        label: ``intact``, a condition's label, or ``unknown`` (learning, during an event, or
            unexplained).
        key: the condition's key (``intact``, ``line3_failed``, ...) or ``unknown``.
        residuals: ``{condition key: residual}`` (NaN before an event).
        first_reached: sensor time from which the data singled the verdict out [s] (NaN when
            none).
        declared: sensor time the verdict was declared, ``confirm_time`` or more later [s].
        event_time: sensor time of the event [s] (NaN when none).
        shift: present shift from the baseline (x [m], y [m], yaw [rad]).
        tension_change: present relative fairlead tension change per line (NaN without data).
        candidates: keys of the conditions consistent with the data.
        undetectable: ``{key: reason}`` of conditions the sensors cannot reveal.
        confusable: ``{key: {other key: residual}}``: conditions the model cannot tell apart
            with the sensors present (:meth:`Identifier.confusions`).
        message: one sentence for people.
    """

    state: str
    label: str
    key: str
    residuals: dict
    first_reached: float
    declared: float
    event_time: float
    shift: tuple
    tension_change: tuple
    candidates: tuple
    undetectable: dict
    confusable: dict
    message: str


class LowPass:
    """Exponential mean of a vector sampled at irregular times, with its own uncertainty.

    Until one time constant of data has arrived it is the plain mean of the samples so far, so
    the first sample's noise does not linger. :attr:`uncertainty` is the standard error of the
    mean for white noise: the samples' spread over the root of the number of samples it
    averages (n, then about 2 tau / dt).

    Args:
        time_constant: [s].
    """

    def __init__(self, time_constant: float):
        self.tau = time_constant
        self.t = None
        self.first = None
        self.value = None
        self._count = 0
        self._spread = None  # mean square deviation of the samples, per component
        self._weight = 1.0  # the last sample's weight in the mean

    def add(self, t: float, value):
        """Add a sample at time ``t`` [s]; a sample not after the last one is ignored."""
        value = np.asarray(value, dtype=float)
        if self.value is None:
            self.t = self.first = t
            self.value = value.copy()
            self._spread = np.zeros_like(value)
            self._count = 1
            return
        if t <= self.t:
            return
        self._count += 1
        a = max(1.0 - math.exp(-(t - self.t) / self.tau), 1.0 / self._count
                if t - self.first < self.tau else 0.0)
        deviation = value - self.value
        self.value = self.value + a * deviation
        self._spread = (1.0 - a) * (self._spread + a * deviation * deviation)
        self._weight = a
        self.t = t

    @property
    def uncertainty(self) -> float:
        """Standard error of the mean, largest component (0 before a second sample)."""
        if self.value is None or self._count < 2:
            return 0.0
        samples = min(self._count, (2.0 - self._weight) / self._weight)
        return float(math.sqrt(float(self._spread.max()) / samples))


@dataclass
class _Event:
    time: float
    baseline_time: float
    pose: np.ndarray
    tensions: np.ndarray
    current: np.ndarray
    candidate: str = None
    candidate_since: float = math.nan
    quiet_since: float = math.nan
    residuals: dict = field(default_factory=dict)
    residuals_time: float = -math.inf


class Identifier:
    """Streaming identification of the mooring's condition from sensor samples.

    Feed it with :meth:`add_pose`, :meth:`add_current` and :meth:`add_tensions` as the samples
    arrive (sensor times in seconds, increasing) and ask :meth:`update` for the verdict. It needs
    the :class:`~moor_ros.model.signatures.Signatures` of the mooring (:meth:`set_signatures`).

    Args:
        line_names: the intact scenario's lines, in the order of the tensions.
        settings: the tuning.
    """

    def __init__(self, line_names, settings: IdentifySettings = IdentifySettings()):
        self.line_names = tuple(line_names)
        self.settings = settings
        self.signatures = None
        self._confusions = {True: {}, False: {}}
        self._weights = np.array([1.0, 1.0, settings.heading_length])
        self.restart('started')

    def restart(self, reason: str):
        """Forget the history and learn a new baseline (a verdict already reached stays)."""
        s = self.settings
        self._pose = LowPass(s.pose_time_constant)
        self._tension = LowPass(s.pose_time_constant)
        self._pending_tension = None
        self._current = None
        self._first = None
        self._hist_t, self._hist_pose, self._hist_tension, self._hist_current = [], [], [], []
        self._next_history = -math.inf
        self._last_accepted = None
        self._jump_since = None
        self._event = None
        self._restart_reason = reason
        self._unexplained_since = math.nan
        if not hasattr(self, '_verdict'):
            self._verdict = None  # (label, key, first_reached)

    def set_signatures(self, signatures: Signatures, confusions=None):
        """Use new signatures (kept while an event is being identified).

        ``confusions``: :meth:`confusions` for both sensor sets, ``{True: ..., False: ...}``
        (with and without load cells), if already computed (e.g. by a worker process);
        computed here otherwise.
        """
        if tuple(signatures.line_names) != self.line_names:
            raise ValueError(f'signatures for lines {signatures.line_names}, the identifier '
                             f'has {self.line_names}')
        self.signatures = signatures
        tau = self.settings.pose_time_constant
        self._filtered = {item.summary.key: filtered_signal(item.times, np.hstack(
            (item.pose, item.tension)), tau) for item in signatures.items}
        self._confusions = confusions if confusions is not None else {
            cells: self.confusions(cells) for cells in (True, False)}

    def confusions(self, load_cells: bool) -> dict:
        """Which conditions the model itself cannot tell apart with these sensors.

        Each damaged condition's predicted transient is taken as the observation (30 minutes
        after the failure, as the identifier would see it) and every other condition is fitted
        to it. A residual up to ``reject`` means the two cannot be told apart even by an exact
        model; up to ``separation`` (the ratio a verdict needs), a model error that fits the
        true condition only to a residual of 1 leaves them apart by too little:
        ``{condition key: {other key: residual}}`` for the residuals up to ``separation``
        (the intact condition among the others: the failure may be undetectable).
        """
        s = self.settings
        out = {}
        for truth in self.signatures.items[1:]:
            key = truth.summary.key
            grid, values = self._filtered[key]
            times = np.arange(-s.max_onset_lead, s.unexplained_after + 1e-9,
                              s.history_interval)
            data = _uniform_interp((grid, values), times, np.arange(values.shape[1]))
            shifts = data[:, :3] * self._weights
            changes = data[:, 3:] if load_cells else np.full((len(times), len(self.line_names)),
                                                             math.nan)
            big = (np.linalg.norm(shifts, axis=1) > s.min_shift) | (
                np.abs(np.nan_to_num(changes)).max(axis=1) > s.min_tension_change)
            event = times[np.argmax(big)] if big.any() else times[-1]
            onsets = np.arange(event, event - s.max_onset_lead - 1e-9, -s.onset_step)
            near = {}
            for other in self.signatures.items:
                if other is truth:
                    continue
                r = self._fit(other, times, shifts, changes, onsets)
                if r <= s.separation * s.accept:
                    near[other.summary.key] = r
            if near:
                out[key] = near
        return out

    # --- samples -------------------------------------------------------------------------------

    def add_pose(self, t: float, x: float, y: float, yaw: float) -> str:
        """A navigation sample (mooring frame [m, m, rad]); returns None, or why it was
        rejected."""
        s = self.settings
        sample = np.array([x, y, yaw], dtype=float)
        if not np.all(np.isfinite(sample)) or not math.isfinite(t):
            return 'non-finite position or heading'
        if self._pose.value is not None:
            if t < self._pose.t:
                return f'time {t:.3f} s goes back (last {self._pose.t:.3f} s)'
            sample[2] = self._pose.value[2] + _wrap(sample[2] - self._pose.value[2])
            last_t, last = self._last_accepted
            reach = s.jump_gate + s.max_speed * (t - last_t)
            jump = float(np.hypot(*(sample[:2] - last[:2])))
            turn = abs(sample[2] - last[2])
            if jump > reach or turn > s.jump_gate / s.heading_length + 0.05 * (t - last_t):
                self._jump_since = t if self._jump_since is None else self._jump_since
                if t - self._jump_since >= s.jump_reset:
                    self.restart(f'navigation jumped by {jump:.0f} m and stayed: baseline '
                                 f'restarted')
                    return self.add_pose(t, x, y, yaw)
                return (f'position jumped {jump:.1f} m / heading {math.degrees(turn):.1f} deg in '
                        f'{t - last_t:.2f} s (gate {reach:.0f} m)')
        self._jump_since = None
        self._last_accepted = (t, sample)
        if self._first is None:
            self._first = t
        self._pose.add(t, sample)
        if self._pending_tension is not None:
            self._tension.add(t, self._pending_tension)
            self._pending_tension = None
        if t >= self._next_history and t - self._first >= 3.0 * s.pose_time_constant:
            self._record(t)
        return None

    def add_current(self, t: float, cx: float, cy: float, uncertainty: float = 0.0):
        """The current the analysis uses now (filtered, mooring frame [m/s]) and the standard
        error of that filtered value [m/s] (:attr:`LowPass.uncertainty`)."""
        self._current = np.array([cx, cy, uncertainty], dtype=float)

    def add_tensions(self, t: float, tensions: dict) -> str:
        """Fairlead tensions [N] by line name (load cells); returns None, or why rejected.

        They enter the filter with the next navigation sample's time (load cells carry no
        stamp of their own, and their order against the navigation is not guaranteed).
        """
        values = np.array([tensions.get(name, math.nan) for name in self.line_names],
                          dtype=float)
        bad = [n for n, v in zip(self.line_names, values) if not (math.isfinite(v) and v >= 0)
               and n in tensions]
        if bad:
            return f'tension of {", ".join(bad)} not a finite non-negative number'
        if np.isnan(values).all():
            return 'no tension of a known line'
        if self._tension.value is not None:  # a line without a reading keeps its mean
            values = np.where(np.isnan(values), self._tension.value, values)
        self._pending_tension = values
        return None

    def _record(self, t):
        s = self.settings
        self._next_history = t + s.history_interval
        self._hist_t.append(t)
        self._hist_pose.append(self._pose.value.copy())
        self._hist_tension.append(self._tension.value.copy() if self._tension.value is not None
                                  else np.full(len(self.line_names), math.nan))
        self._hist_current.append(self._current.copy() if self._current is not None
                                  else np.full(3, math.nan))
        while self._hist_t and self._hist_t[0] < t - s.history_length:
            for h in (self._hist_t, self._hist_pose, self._hist_tension, self._hist_current):
                h.pop(0)

    # --- the verdict ---------------------------------------------------------------------------

    def update(self, t: float = None) -> Verdict:
        """The verdict from the samples so far (``t``: the present sensor time, default the
        newest sample's)."""
        s = self.settings
        t = self._pose.t if t is None else t
        undetectable = self.undetectable()
        if self._verdict is not None and self._verdict[1] != 'unknown':
            state = 'identified'
        else:
            state = None
        if self._pose.value is None or self.signatures is None or not self._hist_t \
                or t - self._first < 3.0 * s.pose_time_constant:
            why = 'waiting for the model signatures' if self.signatures is None else \
                f'learning the baseline ({self._restart_reason})'
            return self._answer(state or 'learning', why, undetectable)
        shift, tension_change = self._present_shift()
        if self._event is None:
            r = self._intact_residual(shift, tension_change)
            if r <= s.accept:
                return self._answer(state or 'intact', 'no shift beyond the tolerance',
                                    undetectable, shift=shift, tension_change=tension_change)
            self._start_event(t)
            shift, tension_change = self._present_shift()
        ev = self._event
        if state != 'identified' or t - ev.residuals_time >= REFRESH_IDENTIFIED:
            ev.residuals, ev.residuals_time = self._residuals(), t
        candidates = tuple(k for k, r in ev.residuals.items() if r <= s.accept)
        if state == 'identified':
            return self._answer(state, f'identified at {self._verdict[2]:.0f} s',
                                undetectable, shift, tension_change, candidates)
        best = min(ev.residuals, key=ev.residuals.get)
        others = [r for k, r in ev.residuals.items() if k != best]
        bar = max(s.reject, s.separation * ev.residuals[best])
        clear = ev.residuals[best] <= s.accept and all(r > bar for r in others)
        if clear and best == 'intact':
            if math.isnan(ev.quiet_since):
                ev.quiet_since = t
            if t - ev.quiet_since >= s.confirm_time:
                self._event = None  # the shift went away: back to watching
                return self._answer('intact', 'the shift returned within the tolerance',
                                    undetectable, shift, tension_change, candidates)
        else:
            ev.quiet_since = math.nan
        if clear and best != 'intact' and best not in undetectable:
            if ev.candidate != best:
                ev.candidate, ev.candidate_since = best, t
            if t - ev.candidate_since >= s.confirm_time:
                label = self.signatures.by_key(best).summary.label
                self._verdict = (label, best, ev.candidate_since, t)
                return self._answer('identified', f'{label}: the only consistent condition '
                                                  f'(residual {ev.residuals[best]:.2f})',
                                    undetectable, shift, tension_change, candidates)
        else:
            ev.candidate, ev.candidate_since = None, math.nan
        if t - ev.time >= s.unexplained_after and not candidates:
            self._verdict = ('unknown', 'unknown', t, t)
            return self._answer('unexplained', f'a shift of {math.hypot(*shift[:2]):.1f} m no '
                                               f'condition explains', undetectable, shift,
                                tension_change, candidates)
        names = ', '.join(candidates) if candidates else 'none yet'
        return self._answer('event', f'shift of {math.hypot(*shift[:2]):.1f} m, '
                                     f'{math.degrees(shift[2]):.2f} deg since '
                                     f'{ev.time:.0f} s; consistent: {names}',
                            undetectable, shift, tension_change, candidates)

    def _answer(self, state, message, undetectable, shift=(math.nan,) * 3,
                tension_change=None, candidates=()):
        if tension_change is None:
            tension_change = (math.nan,) * len(self.line_names)
        residuals = dict(self._event.residuals) if self._event is not None else {}
        if self.signatures is not None:
            residuals = {item.summary.key: residuals.get(item.summary.key, math.nan)
                         for item in self.signatures.items}
        label, key, first, declared = (self._verdict if self._verdict is not None
                                       else ('unknown', 'unknown', math.nan, math.nan))
        if state == 'intact' and self._verdict is None:
            label, key = 'intact', 'intact'
        return Verdict(state=state, label=label, key=key, residuals=residuals,
                       first_reached=first, declared=declared,
                       event_time=self._event.time if self._event is not None else math.nan,
                       shift=tuple(float(v) for v in shift),
                       tension_change=tuple(float(v) for v in tension_change),
                       candidates=candidates, undetectable=undetectable,
                       confusable=self._confusions[self._tension.value is not None],
                       message=message)

    def _baseline_index(self, t):
        """Index of the history sample the baseline is taken from (at ``t - baseline_lag``,
        never before the filter has settled)."""
        s = self.settings
        target = t - s.baseline_lag
        times = np.asarray(self._hist_t)
        k = int(np.searchsorted(times, target))
        return min(k, len(times) - 1)

    def _present_shift(self):
        if self._event is not None:
            pose, tensions, current = self._event.pose, self._event.tensions, \
                self._event.current
        else:
            k = self._baseline_index(self._pose.t)
            pose, tensions, current = (self._hist_pose[k], self._hist_tension[k],
                                       self._hist_current[k])
        now_current = self._current if self._current is not None else current
        shift = self._pose.value - pose - self._current_effect(now_current, current)
        now_t = self._tension.value if self._tension.value is not None else \
            np.full(len(self.line_names), math.nan)
        return shift, now_t / tensions - 1.0

    def _current_effect(self, current, baseline_current):
        if self.signatures is None or current is None or baseline_current is None:
            return np.zeros(3)
        delta = np.asarray(current[:2]) - np.asarray(baseline_current[:2])
        size = float(np.linalg.norm(delta))
        band = max(self.settings.current_deadband,
                   5.0 * math.hypot(current[2], baseline_current[2]))  # noise is no change
        if not math.isfinite(size) or size <= band:
            return np.zeros(3)
        delta *= 1.0 - band / size
        return self.signatures.current_sensitivity @ delta

    def _intact_residual(self, shift, tension_change) -> float:
        s = self.settings
        r = float(np.linalg.norm(shift * self._weights)) / s.min_shift
        known = tension_change[np.isfinite(tension_change)]
        if known.size:
            r = max(r, float(np.abs(known).max()) / s.min_tension_change)
        return r

    def _start_event(self, t):
        k = self._baseline_index(t)
        self._event = _Event(time=t, baseline_time=self._hist_t[k],
                             pose=self._hist_pose[k].copy(),
                             tensions=self._hist_tension[k].copy(),
                             current=self._hist_current[k].copy())

    def _residuals(self) -> dict:
        """Residual of each condition over the history since the event's window start."""
        s = self.settings
        ev = self._event
        times = np.asarray(self._hist_t)
        start = ev.time - s.max_onset_lead
        keep = times >= start
        if self._pose.t > times[-1]:  # the newest filtered value too
            times = np.append(times, self._pose.t)
            keep = np.append(keep, True)
            poses = np.vstack(self._hist_pose + [self._pose.value])
            tens = np.vstack(self._hist_tension + [self._tension.value if self._tension.value
                                                   is not None else self._hist_tension[-1]])
            currents = np.vstack(self._hist_current + [self._current if self._current is not
                                                       None else self._hist_current[-1]])
        else:
            poses, tens = np.vstack(self._hist_pose), np.vstack(self._hist_tension)
            currents = np.vstack(self._hist_current)
        times, poses, tens, currents = times[keep], poses[keep], tens[keep], currents[keep]
        effect = np.array([self._current_effect(c, ev.current) for c in currents])
        shifts = (poses - ev.pose - effect) * self._weights  # (n, 3) [m]
        changes = tens / ev.tensions - 1.0  # (n, lines)
        onsets = np.arange(ev.time, start - 1e-9, -s.onset_step)
        out = {}
        for item in self.signatures.items:
            out[item.summary.key] = self._fit(item, times, shifts, changes, onsets)
        return out

    def _fit(self, item, times, shifts, changes, onsets) -> float:
        """Smallest over onset and time scale of the largest normalised misfit: on the onset
        grid first, then, per time scale, on a grid ten times finer around its best onset."""
        scales = self.settings.time_scales
        errors = self._misfits(item, times, shifts, changes, onsets, scales)
        step = self.settings.onset_step
        best = float(errors.min())
        for k, scale in enumerate(scales):
            fine = onsets[int(np.argmin(errors[k]))] + np.linspace(-step, step, 21)
            best = min(best, float(self._misfits(item, times, shifts, changes, fine,
                                                 (scale,)).min()))
        return best

    def _misfits(self, item, times, shifts, changes, onsets, scales) -> np.ndarray:
        """Largest normalised misfit over the history per (time scale, onset)."""
        s = self.settings
        lags = times[None, :] - onsets[:, None]  # (onsets, n)
        taus = np.concatenate([scale * lags for scale in scales])  # (k, n)
        known = np.flatnonzero(np.isfinite(changes).all(axis=0))
        columns = np.concatenate(([0, 1, 2], 3 + known)).astype(int)
        values = _uniform_interp(self._filtered[item.summary.key], taus, columns)
        predicted = values[..., :3] * self._weights
        size = np.sqrt(np.einsum('...c,...c->...', predicted, predicted))
        miss = shifts[None] - predicted
        along = np.einsum('...c,...c->...', miss, predicted) / np.maximum(size, 1e-12)
        across = np.sqrt(np.maximum(np.einsum('...c,...c->...', miss, miss) - along ** 2,
                                    0.0))
        error = np.maximum(np.abs(along) / (s.min_shift + s.model_allowance * size),
                           across / (s.min_shift + s.direction_allowance * size))
        if known.size:
            ptens = values[..., 3:]
            terr = np.abs(changes[None][..., known] - ptens) / (
                s.min_tension_change + s.model_allowance * np.abs(ptens))
            error = np.maximum(error, terr.max(axis=-1))
        return error.max(axis=1).reshape(len(scales), len(onsets))

    def undetectable(self) -> dict:
        """``{key: reason}`` of the conditions whose signature the sensors cannot show."""
        if self.signatures is None:
            return {}
        s = self.settings
        load_cells = self._tension.value is not None
        out = {}
        for item in self.signatures.items[1:]:
            peak = item.peak_shift * self._weights
            size = float(np.linalg.norm(peak))
            tension = item.peak_tension_change
            if size < 2.0 * s.min_shift and not (load_cells and
                                                 tension >= 2.0 * s.min_tension_change):
                out[item.summary.key] = (
                    f'predicted peak shift {float(np.hypot(*item.peak_shift[:2])):.2f} m, '
                    f'{math.degrees(item.peak_shift[2]):.3f} deg (tolerance {s.min_shift:g} m)'
                    + (f', tension change {tension:.1%}' if load_cells else ', no load cells'))
        return out


def _uniform_interp(signal, taus, columns) -> np.ndarray:
    """Linear interpolation of a :func:`filtered_signal` (uniform grid, held at both ends) at
    ``taus`` for the given columns: shape ``taus.shape + (len(columns),)``."""
    grid, values = signal
    step = grid[1] - grid[0]
    u = np.clip((taus - grid[0]) / step, 0.0, len(grid) - 1.0)
    i = np.minimum(u.astype(int), len(grid) - 2)
    w = (u - i)[..., None]
    v = values[:, columns]
    return v[i] * (1.0 - w) + v[i + 1] * w


def filtered_signal(times, values, time_constant: float, step: float = 1.0):
    """A predicted signal (zero before ``times[0]``) as the identifier's low-pass filter would
    show it: (times, values) on a grid of ``step`` [s] from ``times[0] - step``."""
    grid = np.arange(times[0] - step, times[-1] + 0.5 * step, step)
    raw = np.stack([np.interp(grid, times, values[:, c], left=0.0)
                    for c in range(values.shape[1])], axis=-1)
    a = 1.0 - math.exp(-step / time_constant)
    out = np.empty_like(raw)
    mean = np.zeros(values.shape[1])
    for k in range(len(grid)):
        mean += a * (raw[k] - mean)
        out[k] = mean
    return grid, out


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def serve(connection) -> None:
    """Loop of the monitor's worker process: signatures and what they cannot tell apart.

    A job is ``(raw scenario, duration [s], interval [s], safety factors, IdentifySettings)``;
    the answer is ``('done', (Signatures, confusions), elapsed_s)`` (confusions as
    :meth:`Identifier.set_signatures` takes them) or ``('failed', reason, elapsed_s)``.
    """
    serve_jobs(connection, _answer)


def _answer(job, connection):
    raw, duration, interval, factors, settings = job
    signatures = compute(parse(raw), duration, interval, factors)
    identifier = Identifier(signatures.line_names, settings)
    identifier.set_signatures(signatures)
    return signatures, identifier._confusions


def identify_stream(identifier: Identifier, samples, update_interval: float = 10.0):
    """Feed :class:`~moor_ros.model.field.SensorSample`-like samples (attributes ``t``, ``pose``,
    ``current``, ``tensions``) and yield ``(t, Verdict)`` every ``update_interval`` seconds."""
    next_update = -math.inf
    for sample in samples:
        identifier.add_current(sample.t, *sample.current[:2],
                               *(sample.current[2:] or (0.0,)))
        if sample.tensions:
            identifier.add_tensions(sample.t, sample.tensions)
        identifier.add_pose(sample.t, *sample.pose)
        if sample.t >= next_update:
            next_update = sample.t + update_interval
            yield sample.t, identifier.update(sample.t)

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Which condition is the mooring in? Identification from a vessel's sensor stream.

The identifier sees what a real vessel gives: position and heading (navigation), the current
(a current meter) and, where fitted, fairlead tensions (load cells). It never sees buoys. The
model is wrong by some per cent in its hull coefficients and chain weight and knows nothing of
an unmodelled steady load, so the absolute position says little; what survives is the *shift*
of the mean position, heading and tensions against a baseline, compared with each condition's
predicted shift history (:mod:`moor_ros.model.integrity.signatures`).

1. **Filters.** Position, heading and tensions are low-pass filtered (time constant
   ``pose_time_constant``, exact for irregular sampling); a sample that jumps further than a
   vessel can move is rejected (``jump_gate``), and a jump that persists restarts the baseline.
2. **Baseline.** The filtered pose ``baseline_lag`` seconds ago, corrected for the change of the
   measured current and wind since then: the intact mooring's predicted response to them,
   quasi-static target and slow dynamics (:class:`~.signatures.IntactResponse`, one step per
   history sample), so an environment change is no shift; the linear model's error on a big
   swing is allowed for (``environment_allowance`` of the predicted change on top of
   ``min_shift``).
3. **Event.** When the shift from the baseline exceeds ``min_shift`` (position, heading scaled by
   ``heading_length``) or a tension changes by more than ``min_tension_change``, the baseline is
   frozen.
4. **Residuals.** For each condition, the observed shift history since shortly before the event
   is fitted by the predicted transient with a free onset time (up to ``max_onset_lead`` before
   the event), a free time scale (``time_scales``: the model's damping is uncertain) and a free
   factor on the size of the pose shift (``magnitude_range``: so is its stiffness); the
   residual is the largest normalised misfit over the history (:mod:`moor_ros.model.integrity.fit`:
   the model's error grows with the shift it predicts). The intact condition predicts no shift.
   Residual <= ``accept``: the data are consistent with the condition.
5. **Verdict.** A condition is identified when it is consistent and every other condition has
   a residual above ``reject`` and above ``separation`` times its own, for ``confirm_time``
   seconds on end, and the evidence has grown enough (:meth:`.SignatureFit.grown_enough`: a
   tension signature, or a shift of ``min_share`` of the condition's peak). Once the vessel has
   come to rest (``settle_time``, ``settle_share``) each condition's new equilibrium must also
   match the shift (:meth:`.SignatureFit.equilibrium_residuals`): the residual is the larger of
   the two, so an overshoot peak the vessel did not make no longer explains it. A shift that no
   condition explains for ``unexplained_after`` seconds is reported as unexplained (the
   monitor's policy then learns again once the vessel has settled:
   :class:`~moor_ros.monitor.integrity.Integrity`). A verdict is never revised automatically
   (a broken line does not heal).
6. **Undetectable** conditions (a predicted peak shift below twice ``min_shift`` and, without
   load cells, no tension signature) are reported as such with their numbers, never guessed.
"""

from dataclasses import dataclass, field
import math

from moor_ros.model.integrity.fit import pose_weights, SignatureFit
from moor_ros.model.integrity.lowpass import LowPass
from moor_ros.model.integrity.sample import SensorSample
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.integrity.signatures import IntactResponse, Signatures
import numpy as np

STATES = ('learning', 'intact', 'event', 'identified', 'unexplained')
REFRESH_IDENTIFIED = 60.0  # [s] residuals of an identified condition are refreshed this often
LOAD_CELL_ZERO = 0.25  # [-] a reading this share of the intact tension below 0 is a zero's noise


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
            with the sensors present (:meth:`.SignatureFit.confusions`).
        message: one sentence for people.
        located: during an event, the lines every condition not ruled out puts the damage on,
            when there are two or more such conditions and they agree (a failed line and its
            lost buoy): where the damage is, though not what failed there; () otherwise.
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
    located: tuple = ()


@dataclass
class _Event:
    time: float
    baseline_time: float
    pose: np.ndarray
    tensions: np.ndarray
    current: np.ndarray
    response: np.ndarray = None  # the intact response predicted at the baseline (x, y, yaw)
    candidate: str = None
    candidate_since: float = math.nan
    quiet_since: float = math.nan
    residuals: dict = field(default_factory=dict)
    residuals_time: float = -math.inf


class Identifier:
    """Streaming identification of the mooring's condition from sensor samples.

    Feed it with :meth:`add` (or :meth:`add_pose`, :meth:`add_current` and :meth:`add_tensions`)
    as the samples arrive (sensor times in seconds, increasing) and ask :meth:`update` for the
    verdict. It needs the :class:`~moor_ros.model.integrity.signatures.Signatures` of the
    mooring (:meth:`set_signatures`).

    Args:
        line_names: the intact scenario's lines, in the order of the tensions.
        settings: the tuning.
    """

    def __init__(self, line_names, settings: IdentifySettings = IdentifySettings()):
        self.line_names = tuple(line_names)
        self.settings = settings
        self.signatures = None
        self.fit = None  # the signatures ready to be fitted (:class:`SignatureFit`)
        self._confusions = {True: {}, False: {}}
        self._weights = pose_weights(settings)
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
        self._hist_response, self._response = [], None  # the intact response to the environment
        self._allowance = 0.0  # [m] the pose tolerance's share of that response's change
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

        ``confusions``: :meth:`.SignatureFit.confusions` for both sensor sets, ``{True: ...,
        False: ...}`` (with and without load cells), if already computed (e.g. by a worker
        process); computed here otherwise.
        """
        if tuple(signatures.line_names) != self.line_names:
            raise ValueError(f'signatures for lines {signatures.line_names}, the identifier '
                             f'has {self.line_names}')
        self.signatures = signatures
        self._response = None  # predicted again from the history with these signatures
        self.fit = SignatureFit(signatures, self.settings)
        self._confusions = confusions if confusions is not None else \
            self.fit.both_confusions()

    # --- samples -------------------------------------------------------------------------------

    def add(self, sample: SensorSample) -> str:
        """Add one sensor sample: its current, then its tensions, then its pose (when present).

        The current is the filtered one (:func:`~moor_ros.model.integrity.sample.filter_current`)
        with its standard error. Returns None, or why a part was rejected (the reasons of
        :meth:`add_tensions` and :meth:`add_pose`, joined).
        """
        reasons = []
        if sample.current is not None:
            self.add_current(sample.t, *sample.current, sample.current_uncertainty)
        if sample.wind is not None:
            self.add_wind(sample.t, *sample.wind, sample.wind_uncertainty)
        if sample.tensions:
            reasons.append(self.add_tensions(sample.t, sample.tensions))
        if sample.pose is not None:
            reasons.append(self.add_pose(sample.t, *sample.pose))
        return '; '.join(r for r in reasons if r) or None

    def add_pose(self, t: float, x: float, y: float, yaw: float) -> str:
        """Add a navigation sample (mooring frame [m, m, rad]).

        Returns None, or why it was rejected.
        """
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

    def add_current(self, t: float, cx: float, cy: float, uncertainty: float = 0.0) -> None:
        """Set the current the analysis uses from now on, and the standard error of that value.

        The current (cx, cy) is the filtered one in the mooring frame [m/s]; ``uncertainty`` is
        the standard error of that filtered value [m/s] (:attr:`LowPass.uncertainty`).
        """
        self._current = np.concatenate(([cx, cy, uncertainty], self._environment()[3:]))

    def add_wind(self, t: float, wx: float, wy: float, uncertainty: float = 0.0) -> None:
        """Set the wind the analysis uses from now on, as :meth:`add_current` (toward, [m/s]).

        Kept with the current (entries 3-5 of its vector): a change of the filtered measured
        wind since the baseline is corrected for with the signatures' wind sensitivity.
        """
        self._current = np.concatenate((self._environment()[:3], [wx, wy, uncertainty]))

    def _environment(self) -> np.ndarray:
        """Return (current x, y, error, wind x, y, error), NaN where none was given."""
        return self._current if self._current is not None else np.full(6, math.nan)

    def add_tensions(self, t: float, tensions: dict) -> str:
        """Fairlead tensions [N] by line name (load cells); returns None, or why rejected.

        They enter the filter with the next navigation sample's time (load cells carry no
        stamp of their own, and their order against the navigation is not guaranteed).
        """
        values = np.array([tensions.get(name, math.nan) for name in self.line_names],
                          dtype=float)
        floor = self._tension_floor()
        bad = [n for n, v, low in zip(self.line_names, values, floor)
               if not (math.isfinite(v) and v >= low) and n in tensions]
        if bad:
            return f'tension of {", ".join(bad)} not a finite non-negative number'
        if np.isnan(values).all():
            return 'no tension of a known line'
        if self._tension.value is not None:  # a line without a reading keeps its mean
            values = np.where(np.isnan(values), self._tension.value, values)
        self._pending_tension = values
        return None

    def _tension_floor(self) -> np.ndarray:
        """Return the lowest reading accepted per line [N].

        A slack or failed line's load cell reads zero plus its noise: a reading down to
        :data:`LOAD_CELL_ZERO` times the line's intact fairlead tension below zero is such a
        reading, taken as it is (clipping it would bias the mean up). Without signatures
        (nothing to scale by) a negative reading is refused.
        """
        if self.signatures is None:
            return np.zeros(len(self.line_names))
        return -LOAD_CELL_ZERO * np.abs(np.asarray(self.signatures.intact_tensions, dtype=float))

    def _tension_change(self, tensions, baseline) -> np.ndarray:
        """Return the tensions' change relative to the baseline's.

        A baseline below :data:`LOAD_CELL_ZERO` of the line's intact tension (a slack or
        failed line's load cell: zero plus noise) counts as that much, so its noise is no
        change of hundreds of per cent.
        """
        baseline = np.asarray(baseline, dtype=float)
        scale = baseline
        if self.signatures is not None:
            floor = LOAD_CELL_ZERO * np.abs(np.asarray(self.signatures.intact_tensions,
                                                       dtype=float))
            scale = np.where(np.abs(baseline) < floor, floor, baseline)
        return (np.asarray(tensions, dtype=float) - baseline) / scale

    def _record(self, t):
        s = self.settings
        self._next_history = t + s.history_interval
        self._hist_t.append(t)
        self._hist_pose.append(self._pose.value.copy())
        self._hist_tension.append(self._tension.value.copy() if self._tension.value is not None
                                  else np.full(len(self.line_names), math.nan))
        self._hist_current.append(self._environment().copy())
        self._sync_response()
        while self._hist_t and self._hist_t[0] < t - s.history_length:
            for h in (self._hist_t, self._hist_pose, self._hist_tension, self._hist_current,
                      self._hist_response):
                if h:
                    h.pop(0)

    def _sync_response(self):
        """Predict the intact response for every history sample that has none yet.

        From scratch over the whole history with new signatures (their sensitivities and
        dynamics), one step per new sample otherwise; nothing without signatures.
        """
        if self.signatures is None:
            self._hist_response, self._response = [], None
            return
        s = self.settings
        if self._response is None or len(self._hist_response) > len(self._hist_t):
            self._response = IntactResponse(
                self.signatures, s.current_deadband, s.wind_deadband,
                (s.current_filter_time_constant, s.wind_filter_time_constant))
            self._hist_response = []
            if self._event is not None:
                self._event.response = None
        for k in range(len(self._hist_response), len(self._hist_t)):
            self._hist_response.append(self._response.step(self._hist_t[k],
                                                           self._hist_current[k]))
        ev = self._event
        if ev is not None and ev.response is None:
            k = int(np.searchsorted(self._hist_t, ev.baseline_time))
            ev.response = self._hist_response[k].copy() if k < len(self._hist_t) and \
                self._hist_t[k] == ev.baseline_time else np.zeros(3)

    def _response_now(self) -> np.ndarray:
        """Return the intact response predicted at the newest pose sample (x, y, yaw)."""
        self._sync_response()
        if self._response is None or not self._hist_t:
            return np.zeros(3)
        if self._pose.t > self._hist_t[-1]:
            return self._response.step(self._pose.t, self._environment(), commit=False)
        return self._hist_response[-1]

    # --- the verdict ---------------------------------------------------------------------------

    def update(self, t: float = None) -> Verdict:
        """Return the verdict from the samples so far.

        ``t``: the present sensor time, default the newest sample's.
        """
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
        if clear and best != 'intact' and best not in undetectable and self.fit.grown_enough(
                best, shift, self._tension.value is not None):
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
        where = self.damaged_lines([k for k, r in ev.residuals.items() if r <= bar])
        if where:
            names += (f' (damage on {", ".join(where)}: what failed there these sensors cannot '
                      f'tell apart)')
        return self._answer('event', f'shift of {math.hypot(*shift[:2]):.1f} m, '
                                     f'{math.degrees(shift[2]):.2f} deg since '
                                     f'{ev.time:.0f} s; consistent: {names}',
                            undetectable, shift, tension_change, candidates, where)

    def _answer(self, state, message, undetectable, shift=(math.nan,) * 3,
                tension_change=None, candidates=(), located=()):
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
                       message=message, located=tuple(located))

    def _baseline_index(self, t):
        """Return the index of the history sample the baseline is taken from.

        The sample at ``t - baseline_lag``, never before the filter has settled.
        """
        s = self.settings
        target = t - s.baseline_lag
        times = np.asarray(self._hist_t)
        k = int(np.searchsorted(times, target))
        return min(k, len(times) - 1)

    def _present_shift(self):
        now = self._response_now()
        if self._event is not None:
            pose, tensions, response = self._event.pose, self._event.tensions, \
                self._event.response
        else:
            k = self._baseline_index(self._pose.t)
            pose, tensions = self._hist_pose[k], self._hist_tension[k]
            response = self._hist_response[k] if self._hist_response else None
        effect = self._environment_effect(now, response)
        shift = self._pose.value - pose - effect
        self._allowance = self.settings.environment_allowance * float(
            np.linalg.norm(effect * self._weights))
        now_t = self._tension.value if self._tension.value is not None else \
            np.full(len(self.line_names), math.nan)
        return shift, self._tension_change(now_t, tensions)

    @staticmethod
    def _environment_effect(response, baseline_response) -> np.ndarray:
        """Return the intact pose change the environment made from the baseline (x, y, yaw).

        The difference of the predicted intact responses (:class:`IntactResponse`): zero
        without signatures.
        """
        if response is None or baseline_response is None:
            return np.zeros(3)
        return np.asarray(response) - np.asarray(baseline_response)

    def _intact_residual(self, shift, tension_change) -> float:
        s = self.settings
        r = float(np.linalg.norm(shift * self._weights)) / (s.min_shift + self._allowance)
        known = tension_change[np.isfinite(tension_change)]
        if known.size:
            r = max(r, float(np.abs(known).max()) / s.min_tension_change)
        return r

    def _start_event(self, t):
        k = self._baseline_index(t)
        self._event = _Event(time=t, baseline_time=self._hist_t[k],
                             pose=self._hist_pose[k].copy(),
                             tensions=self._hist_tension[k].copy(),
                             current=self._hist_current[k].copy(),
                             response=self._hist_response[k].copy() if self._hist_response
                             else None)

    def _residuals(self) -> dict:
        """Residual of each condition over the history since the event's window start."""
        s = self.settings
        ev = self._event
        now = self._response_now()
        times = np.asarray(self._hist_t)
        start = ev.time - s.max_onset_lead
        keep = times >= start
        if self._pose.t > times[-1]:  # the newest filtered value too
            times = np.append(times, self._pose.t)
            keep = np.append(keep, True)
            poses = np.vstack(self._hist_pose + [self._pose.value])
            tens = np.vstack(self._hist_tension + [self._tension.value if self._tension.value
                                                   is not None else self._hist_tension[-1]])
            responses = self._hist_response + [now]
        else:
            poses, tens = np.vstack(self._hist_pose), np.vstack(self._hist_tension)
            responses = list(self._hist_response)
        times, poses, tens = times[keep], poses[keep], tens[keep]
        effect = np.array([self._environment_effect(r, ev.response)
                           for r, k in zip(responses, keep) if k]).reshape(-1, 3) \
            if responses else np.zeros((len(times), 3))
        shifts = (poses - ev.pose - effect) * self._weights  # (n, 3) [m]
        changes = self._tension_change(tens, ev.tensions)  # (n, lines)
        onsets = np.arange(ev.time, start - 1e-9, -s.onset_step)
        residuals = self.fit.residuals(times, shifts, changes, onsets)
        if self._at_rest(times, shifts):
            at_rest = self.fit.equilibrium_residuals(shifts[-1])
            residuals = {k: max(r, at_rest.get(k, r)) for k, r in residuals.items()}
        return residuals

    def _at_rest(self, times, shifts) -> bool:
        """Return whether the vessel has come to rest since the event.

        Its weighted shift has stayed within ``min_shift`` plus ``settle_share`` of the present
        one for the last ``settle_time`` seconds, all after the event: then it is at (or near)
        the damaged mooring's equilibrium, or at a broad overshoot peak, which the magnitude
        range and the tolerance absorb for the true condition (docs/model.md §12).
        """
        s = self.settings
        ev = self._event
        if times[-1] - ev.time < s.settle_time:
            return False
        recent = shifts[times >= times[-1] - s.settle_time]
        band = s.min_shift + s.settle_share * float(np.linalg.norm(shifts[-1]))
        return bool(np.linalg.norm(recent - shifts[-1], axis=1).max() <= band)

    def drift(self, window: float, corrected: bool = False) -> tuple:
        """How far the filtered pose and tensions moved over the last ``window`` seconds.

        (pose [m]: the largest weighted distance of a filtered pose of the window from its
        newest, heading scaled by ``heading_length``; tensions [-]: the same for the fairlead
        tensions relative to the intact ones, NaN without signatures or load cells), or None
        while the history does not cover the window. What the monitor asks before it takes a
        new reference (:class:`~moor_ros.monitor.integrity.Integrity`). ``corrected``: the
        poses less the intact response to the environment predicted for each (what is left
        when the weather moves the vessel; as they are without signatures).
        """
        times = np.asarray(self._hist_t)
        if not self._hist_t or self._pose.t - times[0] < window:
            return None
        keep = times >= self._pose.t - window
        poses = np.vstack([p for p, k in zip(self._hist_pose, keep) if k] + [self._pose.value])
        if corrected:
            self._sync_response()
            if self._response is not None and len(self._hist_response) == len(self._hist_t):
                poses = poses - np.vstack([r for r, k in zip(self._hist_response, keep) if k]
                                          + [self._response_now()])
        pose = float(np.linalg.norm((poses - poses[-1]) * self._weights, axis=1).max())
        tension = math.nan
        if self.signatures is not None and self._tension.value is not None:
            tens = np.vstack([v for v, k in zip(self._hist_tension, keep) if k]
                             + [self._tension.value])
            scale = np.abs(np.asarray(self.signatures.intact_tensions, dtype=float))
            changes = np.abs(tens - tens[-1]) / scale
            if np.isfinite(changes).any():
                tension = float(np.nanmax(changes))
        return pose, tension

    def damaged_lines(self, candidates) -> tuple:
        """Return the lines all of ``candidates`` put the damage on, when they agree.

        Two or more conditions, none of them intact, all failing or losing buoys on the same
        lines: the damage is located though what failed there is not known. Else ().
        """
        if len(candidates) < 2 or 'intact' in candidates or self.signatures is None:
            return ()
        places = set()
        for key in candidates:
            summary = self.signatures.by_key(key).summary
            places.add(tuple(sorted(set(summary.failed_lines)
                                    | {b.split('.')[0] for b in summary.lost_buoys})))
        return places.pop() if len(places) == 1 else ()

    def undetectable(self) -> dict:
        """Return ``{key: reason}`` of the conditions whose signature the sensors cannot show.

        See :meth:`SignatureFit.undetectable`.
        """
        if self.fit is None:
            return {}
        return self.fit.undetectable(self._tension.value is not None)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi

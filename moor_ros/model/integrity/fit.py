# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Fit the conditions' predicted transients to an observed shift history.

Also what the model itself cannot tell apart (:func:`confusions`).

An observed history (vessel pose shifts and relative fairlead tension changes since the
identifier's baseline) is fitted by each condition's predicted transient, as the identifier's
low-pass filter shows it (:func:`~moor_ros.model.integrity.lowpass.filtered_signal`), with a free
onset time and a free time scale. The misfit is normalised by ``min_shift`` plus
``model_allowance`` (along the predicted shift) or ``direction_allowance`` (across it) times the
predicted shift, and by ``min_tension_change`` plus ``model_allowance`` times the predicted tension
change; the residual of a condition is the largest normalised misfit over the history, minimised
over onset and time scale. The tuning is an
:class:`~moor_ros.model.integrity.settings.IdentifySettings`.

The monitor's signatures and their confusions: :func:`compute_with_confusions`, in its worker
process (:func:`serve`) live.
"""

import math

from moor_ros.model.integrity.lowpass import filtered_signal
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.integrity.signatures import compute, Signatures
from moor_ros.model.jobs import serve_jobs
from moor_ros.model.scenario import Scenario
import numpy as np


def pose_weights(settings: IdentifySettings) -> np.ndarray:
    """Return the weights of a pose shift (x, y, yaw).

    Metres, and the heading scaled by ``heading_length`` [m/rad].
    """
    return np.array([1.0, 1.0, settings.heading_length])


class SignatureFit:
    """The conditions' predicted transients, filtered, ready to be fitted to observations.

    Args:
        signatures: the conditions' signatures.
        settings: the identifier's tuning.
    """

    def __init__(self, signatures: Signatures, settings: IdentifySettings):
        self.signatures = signatures
        self.settings = settings
        self.weights = pose_weights(settings)
        tau = settings.pose_time_constant
        self._filtered = {item.summary.key: filtered_signal(item.times, np.hstack(
            (item.pose, item.tension)), tau) for item in signatures.items}
        self.peaks = {item.summary.key: float(np.linalg.norm(item.pose * self.weights,
                                                             axis=1).max())
                      for item in signatures.items}  # largest weighted pose shift [m]
        self.reach = {item.summary.key: _reach(item, self.weights, settings.unexplained_after)
                      for item in signatures.items}  # ... within the identifier's window [m]
        self.equilibria = {item.summary.key: _equilibrium(item, signatures.intact, settings)
                           for item in signatures.items}  # weighted shift at rest, or None

    def residuals(self, times, shifts, changes, onsets) -> dict:
        """Return ``{condition key: residual}`` of an observed history.

        The history: sample times [s] (n,), weighted pose shifts [m] (n, 3), relative tension
        changes (n, lines; NaN where unknown), over the candidate onset times [s].
        """
        return {item.summary.key: self.fit(item, times, shifts, changes, onsets)
                for item in self.signatures.items}

    def fit(self, item, times, shifts, changes, onsets) -> float:
        """Return the smallest over onset and time scale of the largest normalised misfit.

        Searched on the onset grid first, then, for the two best time scales, on a grid five
        times finer around their best onsets.
        """
        scales = self.settings.time_scales
        errors = self._misfits(item, times, shifts, changes, onsets, scales)
        step = self.settings.onset_step
        best = float(errors.min())
        for k in np.argsort(errors.min(axis=1))[:2]:
            scale = scales[int(k)]
            fine = onsets[int(np.argmin(errors[k]))] + np.linspace(-step, step, 11)
            best = min(best, float(self._misfits(item, times, shifts, changes, fine,
                                                 (scale,)).min()))
        return best

    def _misfits(self, item, times, shifts, changes, onsets, scales) -> np.ndarray:
        """Largest normalised misfit over the history per (time scale, onset).

        Minimised over the magnitude factors (:meth:`_factors`) that scale the predicted pose
        shift.
        """
        s = self.settings
        lags = times[None, :] - onsets[:, None]  # (onsets, n)
        taus = np.concatenate([scale * lags for scale in scales])  # (k, n)
        known = np.flatnonzero(np.isfinite(changes).all(axis=0))
        columns = np.concatenate(([0, 1, 2], 3 + known)).astype(int)
        values = _uniform_interp(self._filtered[item.summary.key], taus, columns)
        unit = values[..., :3] * self.weights  # (k, n, 3): the model's own shift
        size = np.sqrt(np.einsum('...c,...c->...', unit, unit))
        # the observed shift along the predicted direction, and across it (whatever the factor)
        along = np.einsum('...c,...c->...', shifts[None], unit) / np.maximum(size, 1e-12)
        across = np.sqrt(np.maximum(np.einsum('...c,...c->...', shifts, shifts)[None]
                                    - along ** 2, 0.0))
        factors = self._factors(along, size)  # (m, k, 1)
        scaled = factors * size[None]  # (m, k, n)
        error = np.maximum(
            np.abs(along[None] - scaled) / (s.min_shift + s.shape_allowance * scaled),
            across[None] / (s.min_shift + s.direction_allowance * scaled))
        error = error.max(axis=2).min(axis=0)  # worst over the history, best factor
        if known.size:
            ptens = values[..., 3:]
            terr = np.abs(changes[None][..., known] - ptens) / (
                s.min_tension_change + s.model_allowance * np.abs(ptens))
            error = np.maximum(error, terr.max(axis=-1).max(axis=1))
        return error.reshape(len(scales), len(onsets))

    def _factors(self, along, size) -> np.ndarray:
        """Magnitude factors to try per time scale and onset, shape (3, k, 1).

        The least-squares factor of the shift along the prediction, and one step of half the
        ``shape_allowance`` either side, within ``magnitude_range``.
        """
        low, high = self.settings.magnitude_range
        best = np.einsum('kn,kn->k', along, size) / np.maximum(
            np.einsum('kn,kn->k', size, size), 1e-12)
        step = 1.0 + 0.5 * self.settings.shape_allowance
        return np.clip(best[None, :, None] * np.array([1.0 / step, 1.0, step])[:, None, None],
                       low, high)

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
        n_lines = len(self.signatures.line_names)
        out = {}
        for truth in self.signatures.items[1:]:
            key = truth.summary.key
            grid, values = self._filtered[key]
            times = np.arange(-s.max_onset_lead, s.unexplained_after + 1e-9,
                              s.history_interval)
            data = _uniform_interp((grid, values), times, np.arange(values.shape[1]))
            shifts = data[:, :3] * self.weights
            changes = data[:, 3:] if load_cells else np.full((len(times), n_lines), math.nan)
            big = (np.linalg.norm(shifts, axis=1) > s.min_shift) | (
                np.abs(np.nan_to_num(changes)).max(axis=1) > s.min_tension_change)
            event = times[np.argmax(big)] if big.any() else times[-1]
            onsets = np.arange(event, event - s.max_onset_lead - 1e-9, -s.onset_step)
            near = {}
            for other in self.signatures.items:
                if other is truth:
                    continue
                r = self.fit(other, times, shifts, changes, onsets)
                if r <= s.separation * s.accept:
                    near[other.summary.key] = r
            if near:
                out[key] = near
        return out

    def grown_enough(self, key: str, shift, load_cells: bool) -> bool:
        """Return whether an observed shift is evidence enough for a verdict on ``key``.

        A tension signature (load cells present, a predicted change of at least twice
        ``min_tension_change``) is; otherwise the weighted pose shift must have grown to
        ``min_share`` of the condition's predicted peak within ``unexplained_after`` (the
        window in which the identifier expects a shift to be explained; a drift that goes on
        for hours counts by what it does in that window) at the lowest magnitude factor. With
        a free time scale and magnitude the first metres of a slow shift fit the start of many
        a large transient; a verdict waits until the shift says which.
        """
        s = self.settings
        item = self.signatures.by_key(key)
        if load_cells and item.peak_tension_change >= 2.0 * s.min_tension_change:
            return True
        size = float(np.linalg.norm(np.asarray(shift) * self.weights))
        return size >= s.min_share * s.magnitude_range[0] * self.reach[key]

    def equilibrium_residuals(self, shift) -> dict:
        """Return ``{condition key: residual}`` of a shift at rest against the new equilibria.

        ``shift``: the weighted pose shift [m] (x, y, heading times ``heading_length``) of a
        vessel that has come to rest. Each condition's damaged equilibrium (statics: what the
        model knows best) is scaled by the factor within ``magnitude_range`` closest to the
        shift along it; the misfit along and across is normalised as in the transient fit
        (``shape_allowance``, ``direction_allowance``). The transient's overshoot peak, which
        the damping sets (what the model knows least), no longer counts once the vessel has
        stopped there. Conditions without an equilibrium, or whose transient does not reach it
        within the signature's horizon, are left out.
        """
        s = self.settings
        low, high = s.magnitude_range
        shift = np.asarray(shift, dtype=float)
        out = {}
        for key, target in self.equilibria.items():
            if target is None:
                continue
            size = float(np.linalg.norm(target))
            if size < 1e-9:
                out[key] = float(np.linalg.norm(shift)) / s.min_shift
                continue
            along = float(shift @ target) / size
            across = math.sqrt(max(float(shift @ shift) - along ** 2, 0.0))
            scaled = min(max(along / size, low), high) * size
            out[key] = max(abs(along - scaled) / (s.min_shift + s.shape_allowance * scaled),
                           across / (s.min_shift + s.direction_allowance * scaled))
        return out

    def undetectable(self, load_cells: bool) -> dict:
        """Return ``{key: reason}`` of the conditions whose signature the sensors cannot show.

        Those with a predicted peak shift below twice ``min_shift`` and, without load cells or
        with a peak tension change below twice ``min_tension_change``, nothing else to see.
        """
        s = self.settings
        out = {}
        for item in self.signatures.items[1:]:
            peak = item.peak_shift * self.weights
            size = float(np.linalg.norm(peak))
            tension = item.peak_tension_change
            if size < 2.0 * s.min_shift and not (load_cells and
                                                 tension >= 2.0 * s.min_tension_change):
                out[item.summary.key] = (
                    f'predicted peak shift {float(np.hypot(*item.peak_shift[:2])):.2f} m, '
                    f'{math.degrees(item.peak_shift[2]):.3f} deg (tolerance {s.min_shift:g} m)'
                    + (f', tension change {tension:.1%}' if load_cells else ', no load cells'))
        return out

    def both_confusions(self) -> dict:
        """:meth:`confusions` with and without load cells, ``{True: ..., False: ...}``."""
        return {cells: self.confusions(cells) for cells in (True, False)}


def _reach(item, weights, window: float) -> float:
    """Return the largest weighted pose shift [m] of a signature within ``window`` [s]."""
    keep = item.times <= window
    if not keep.any():
        keep = item.times <= item.times[0]
    return float(np.linalg.norm(item.pose[keep] * weights, axis=1).max())


def _equilibrium(item, intact, settings: IdentifySettings):
    """Return a condition's weighted equilibrium shift from the intact one [m], or None.

    None without an equilibrium, and when the predicted transient has not come to it by the
    signature's end (its last sample farther from it than ``min_shift`` plus
    ``shape_allowance`` of it): a mooring with a mode slower than the horizon (paper-g1's
    sway after a failure creeps for hours) may look at rest long before it is there.
    """
    summary = item.summary
    if not (summary.converged and intact.converged):
        return None
    weights = pose_weights(settings)
    shift = np.array([summary.vessel[0] - intact.vessel[0], summary.vessel[1] - intact.vessel[1],
                      summary.heading_change], dtype=float) * weights
    if not np.all(np.isfinite(shift)):
        return None
    size = float(np.linalg.norm(shift))
    if float(np.linalg.norm(item.pose[-1] * weights - shift)) > \
            settings.min_shift + settings.shape_allowance * size:
        return None
    return shift


def _uniform_interp(signal, taus, columns) -> np.ndarray:
    """Interpolate a :func:`~.lowpass.filtered_signal` linearly at ``taus``.

    The signal is on a uniform grid, held at both ends; for the given columns, shape
    ``taus.shape + (len(columns),)``.
    """
    grid, values = signal
    step = grid[1] - grid[0]
    u = np.clip((taus - grid[0]) / step, 0.0, len(grid) - 1.0)
    i = np.minimum(u.astype(int), len(grid) - 2)
    w = (u - i)[..., None]
    v = values[:, columns]
    return v[i] * (1.0 - w) + v[i + 1] * w


def serve(connection) -> None:
    """Loop of the monitor's worker process: signatures and what they cannot tell apart.

    A job is ``(Scenario, duration [s], interval [s], safety factors, IdentifySettings)``
    (the scenario under the current to predict for, as the monitor has it: nothing is parsed
    again); the answer is ``('done', (Signatures, confusions), elapsed_s)`` (confusions as
    :meth:`~moor_ros.model.integrity.identify.Identifier.set_signatures` takes them) or
    ``('failed', reason, elapsed_s)``.
    """
    serve_jobs(connection, _answer)


def compute_with_confusions(scenario: Scenario, duration: float, interval: float,
                            safety_factors, settings: IdentifySettings) -> tuple:
    """Return the signatures of ``scenario`` and what they cannot tell apart.

    ``(Signatures, confusions)``: :func:`~moor_ros.model.integrity.signatures.compute` of the
    scenario (under its current; transients of ``duration`` [s] sampled every ``interval`` [s],
    ``safety_factors`` (intact, damaged) on the breaking strength) and
    :meth:`SignatureFit.both_confusions` with ``settings``, as
    :meth:`~moor_ros.model.integrity.identify.Identifier.set_signatures` takes them.
    """
    signatures = compute(scenario, duration, interval, safety_factors)
    return signatures, SignatureFit(signatures, settings).both_confusions()


def _answer(job, connection):
    scenario, duration, interval, factors, settings = job
    if not isinstance(scenario, Scenario):
        raise ValueError(f'signature job: a Scenario expected, got {type(scenario).__name__}')
    return compute_with_confusions(scenario, duration, interval, factors, settings)

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The integrity part of `moor report`: condition timeline, residuals and predicted equilibria.

Sources in a recording (all optional; without any the report has no integrity part):

- ``/diagnostics`` status ``moor_monitor: integrity``: values ``condition`` (label), ``state``,
  ``first_reached_s`` (sensor time of the verdict [s]) and ``residual.<key>``;
- ``/moor/integrity/conditions``: per condition key ``<key>.residual``, ``<key>.x``, ``<key>.y``
  (predicted equilibrium in odom [m]) and more;
- ``/moor/integrity/condition``: the label alone, used for the timeline when no status was
  recorded.

The functions here take the :class:`moor_ros.tools.report.Run` series (lists of
``(t [s], value)``) and know nothing of messages or files.
"""

import math

from moor_ros.model.integrity.conditions import Condition, INTACT
import numpy as np

STATUS_NAME = 'moor_monitor: integrity'
PLOTS = ('integrity_timeline.png', 'integrity_plan.png')
UNKNOWN = 'unknown'
STATES = ('learning', 'intact', 'event', 'identified', 'unexplained')


def condition_label(key: str) -> str:
    """Return the label of a condition key.

    ``line3_failed`` -> ``line3 failed``, ``line1_buoy2_lost`` -> ``line1.buoy2 lost``,
    ``intact`` -> ``intact`` (a recording's legacy ``buoy_line1_lost`` -> ``buoy on line1
    lost``); an unrecognised key is returned as is.
    """
    try:
        return Condition.from_key(key).label
    except ValueError:
        return key


def number(text) -> float:
    """Return a diagnostic value as a float (NaN when it is not a number)."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def has_integrity(run) -> bool:
    """Tell whether the recording shows the monitor identifying.

    That is, condition signatures or a status past ``learning`` (with a full-state input the
    status only says the identification does not run).
    """
    return bool(run.integrity_conditions) or any(values.get('state') not in (None, 'learning')
                                                 for _, values in run.integrity_status)


def condition_timeline(run) -> list:
    """Return the monitor's condition over time as ``[(t [s], label)]``.

    From its status where recorded, else from ``/moor/integrity/condition``.
    """
    if run.integrity_status:
        return [(t, values['condition']) for t, values in run.integrity_status
                if 'condition' in values]
    return list(run.integrity_condition)


def state_timeline(run) -> list:
    """``[(t [s], state)]`` of the monitor's status (``learning``, ``intact``, ...)."""
    return [(t, values['state']) for t, values in run.integrity_status if 'state' in values]


def condition_keys(run) -> list:
    """Return the condition keys in the monitor's order.

    From ``/moor/integrity/conditions``, else from the status's ``residual.<key>`` values.
    """
    keys = {}
    for _, values in run.integrity_conditions:
        for label in values:
            key, _, item = label.rpartition('.')
            if key and item == 'residual':
                keys.setdefault(key)
    if not keys:
        for _, values in run.integrity_status:
            for name in values:
                if name.startswith('residual.'):
                    keys.setdefault(name[len('residual.'):])
    return list(keys)


def residual_series(run) -> dict:
    """Return each condition's residuals over time, ``{key: (times [s], residuals)}``.

    NaN before an event; from ``/moor/integrity/conditions`` where recorded, else from the
    status.
    """
    keys = condition_keys(run)
    if run.integrity_conditions:
        source = [(t, {k: values.get(f'{k}.residual', math.nan) for k in keys})
                  for t, values in run.integrity_conditions]
    else:
        source = [(t, {k: number(values.get(f'residual.{k}')) for k in keys})
                  for t, values in run.integrity_status]
    return {k: (np.array([t for t, _ in source]), np.array([v[k] for _, v in source]))
            for k in keys}


def predicted_positions(run) -> dict:
    """``{key: (x, y)}`` [m]: each condition's latest finite predicted equilibrium in odom."""
    out = {}
    keys = condition_keys(run)
    for _, values in run.integrity_conditions:
        for key in keys:
            x, y = values.get(f'{key}.x', math.nan), values.get(f'{key}.y', math.nan)
            if math.isfinite(x) and math.isfinite(y):
                out[key] = (x, y)
    return out


def integrity_summary(run) -> dict:
    """Summarise the conditions seen and identified.

    ``{conditions_seen: [{condition, first_s}], final_condition, final_state,
    identified: [{condition, at_s}]}``; ``at_s`` [s] is the status's ``first_reached_s`` when the
    condition changed to a damaged one (the status time when that is NaN or not recorded).
    """
    timeline = condition_timeline(run)
    seen = {}
    for t, label in timeline:
        seen.setdefault(label, t)
    identified = []
    previous = None
    reached = [number(v.get('first_reached_s')) for _, v in run.integrity_status
               if 'condition' in v] if run.integrity_status else [math.nan] * len(timeline)
    for (t, label), first_reached in zip(timeline, reached):
        if label != previous and label not in (INTACT.label, UNKNOWN):
            identified.append({'condition': label,
                               'at_s': first_reached if math.isfinite(first_reached) else t})
        previous = label
    states = state_timeline(run)
    return {'conditions_seen': [{'condition': c, 'first_s': t} for c, t in seen.items()],
            'final_condition': timeline[-1][1] if timeline else None,
            'final_state': states[-1][1] if states else None,
            'identified': identified}


def integrity_text(doc: dict) -> list:
    """Rows of the text summary for :func:`integrity_summary`."""
    seen = ', '.join(f"{c['condition']} (from {c['first_s']:.1f} s)"
                     for c in doc['conditions_seen'])
    rows = [f"integrity: conditions seen {seen or 'none'}; final condition "
            f"{doc['final_condition']}" + (f" (state {doc['final_state']})"
                                           if doc['final_state'] else '')]
    for item in doc['identified']:
        rows.append(f"integrity: {item['condition']} identified at {item['at_s']:.1f} s")
    return rows


def _colours(labels) -> dict:
    import matplotlib
    palette = matplotlib.colormaps['tab10'].colors
    return {label: palette[k % len(palette)] for k, label in enumerate(labels)}


def _labels(run, keys) -> list:
    """Return every condition label to show, in order.

    Unknown, intact, the monitor's conditions, then others seen.
    """
    labels = [condition_label(k) for k in keys]
    labels = ([INTACT.label] if INTACT.label not in labels else []) + labels
    for _, label in condition_timeline(run):
        if label not in labels and label != UNKNOWN:
            labels.append(label)
    return [UNKNOWN] + labels


def plot_timeline(run, plt):
    """Figure: the condition (step plot), the monitor's state and the residuals (log axis)."""
    keys = condition_keys(run)
    labels = _labels(run, keys)
    colours = _colours(labels[1:])
    timeline = condition_timeline(run)
    states = state_timeline(run)
    series = residual_series(run)
    heights = [max(2.0, 0.3 * len(labels)), 1.3 if states else 0.0, 2.8 if series else 0.0]
    heights = [h for h in heights if h]
    fig, axes = plt.subplots(len(heights), 1, figsize=(8, 1.2 + sum(heights)), sharex=True,
                             gridspec_kw={'height_ratios': heights}, squeeze=False)
    axes = list(axes[:, 0])
    ax = axes.pop(0)
    if timeline:
        t, label = zip(*timeline)
        ax.step(t, [labels.index(v) for v in label], where='post', color='0.2', lw=1.6)
        for identified in integrity_summary(run)['identified']:
            ax.axvline(identified['at_s'], color='tab:red', lw=0.8, ls='--')
            ax.annotate(f" {identified['condition']} identified at {identified['at_s']:.1f} s",
                        (identified['at_s'], len(labels) - 0.5), va='top', fontsize=8,
                        color='tab:red')
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    ax.set_ylim(-0.5, len(labels) - 0.5)
    ax.set(ylabel='condition', title='Integrity: condition, monitor state and residuals'
           if series else 'Integrity: condition and monitor state')
    ax.grid(True, alpha=0.3)
    if states:
        ax = axes.pop(0)
        order = list(STATES) + sorted({s for _, s in states} - set(STATES))
        t, state = zip(*states)
        ax.step(t, [order.index(s) for s in state], where='post', color='tab:purple')
        ax.set_yticks(range(len(order)), order, fontsize=8)
        ax.set_ylim(-0.5, len(order) - 0.5)
        ax.set(ylabel='state')
        ax.grid(True, alpha=0.3)
    if series:
        ax = axes.pop(0)
        for key, (t, values) in series.items():
            shown = np.where(values > 0.0, values, np.nan)
            if np.isfinite(shown).any():
                label = condition_label(key)
                ax.plot(t, shown, label=label, color=colours.get(label), lw=1.2)
        ax.set_yscale('log')
        ax.set(ylabel='residual')
        if ax.get_lines():
            ax.legend(fontsize=7, ncol=3, loc='best')
        else:
            ax.text(0.5, 0.5, 'no residual yet (NaN before an event)', transform=ax.transAxes,
                    ha='center', va='center', fontsize=9)
        ax.grid(True, which='both', alpha=0.3)
    fig.axes[-1].set_xlabel('simulated time [s]')
    return fig


def _zoom_window(track, predicted, pad=0.12, least=20.0, reach=3.0):
    """Return the plot window (x_min, x_max, y_min, y_max) [m] around the track.

    A square around the track [m] and the predicted equilibria [m] within ``reach`` track spans
    of its centre, with a margin, at least ``least`` m wide.
    """
    points = np.asarray(track, dtype=float).reshape(-1, 2)
    if len(points):
        centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
        span = max(least, float(np.ptp(points, axis=0).max()))
        near = [p for p in predicted if np.hypot(*(np.asarray(p) - centre)) <= reach * span]
        points = np.vstack([points] + [np.asarray(near).reshape(-1, 2)])
    else:
        points = np.asarray(predicted or [(0.0, 0.0)], dtype=float)
    x, y = points.T
    half = max(least / 2.0, 0.5 * (1.0 + 2.0 * pad) * max(np.ptp(x), np.ptp(y)))
    cx, cy = 0.5 * (x.min() + x.max()), 0.5 * (y.min() + y.max())
    return cx - half, cx + half, cy - half, cy + half


def plot_plan(run, plt):
    """Plot the plan view of the vessel track with each condition's predicted equilibrium.

    Returns the figure: the whole set on the left, the track and the equilibria near it on the
    right.
    """
    labels = _labels(run, condition_keys(run))
    colours = _colours(labels[1:])
    final = integrity_summary(run)['final_condition']
    predicted = {condition_label(k): p for k, p in predicted_positions(run).items()}
    track = np.array([(x, y) for _, x, y, _ in run.track]).reshape(-1, 2)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2))
    window = _zoom_window(track, list(predicted.values()))
    for ax, zoom in zip(axes, (False, True)):
        if len(track):
            ax.plot(track[:, 0], track[:, 1], color='0.3', lw=1.0, label='vessel track')
            ax.plot(*track[0], 'o', color='0.3', ms=5, label='start')
            ax.plot(*track[-1], 's', color='0.3', ms=5, label='end')
        for label, (px, py) in predicted.items():
            current = label == final
            ax.plot(px, py, '*' if current else 'o', color=colours.get(label),
                    ms=15 if current else 8, mec='k', mew=0.6, ls='none',
                    label=f'{label} (final verdict)' if current else label)
            inside = window[0] <= px <= window[1] and window[2] <= py <= window[3]
            if zoom and inside:
                ax.annotate(label, (px, py), xytext=(6, 4), textcoords='offset points',
                            fontsize=7, color='0.15')
        ax.set_aspect('equal', adjustable='datalim')
        ax.set(xlabel='x [m] (odom)', ylabel='y [m] (odom)')
        ax.grid(True, alpha=0.3)
    axes[0].set_title('predicted equilibrium of each condition', fontsize=10)
    axes[1].set_title('near the vessel track', fontsize=10)
    axes[1].set_xlim(window[0], window[1])
    axes[1].set_ylim(window[2], window[3])
    axes[1].set_aspect('equal', adjustable='box')
    axes[1].legend(fontsize=8, loc='center left', bbox_to_anchor=(1.03, 0.5), frameon=False)
    fig.suptitle('Vessel track and the equilibria the monitor predicts per condition')
    return fig

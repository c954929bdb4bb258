# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Run `moor sensitivity`: how the regions move within published coefficient ranges.

The options: :mod:`moor_ros.cli.sensitivity`.

The paper finds dynamic loss (Hopf, region III) for geometry G2 at 750 and 800 m; our model
with the docs/model.md §8 coefficients does not (docs/model.md §7). This study varies, one at a
time, every coefficient the linearised dynamics depends on to both ends of its published range,
then all of them at once at their destabilising ends, and reports over a coarse grid of the
design square: the smallest dynamic margin (-max Re of the complex eigenvalues) and where it is,
the smallest static margin, and the shares of the regions (from crossings located along the
grid rows).
Last it searches how far a few knobs must go for a Hopf point at three nodes of the square
(for the first scenario only, to bound the run time).

The hull ranges are the spread of the sources docs/model.md §8 names, evaluated for this hull
where they are regressions: Clarke et al. 1983 and Kijima et al. 1990 (linear derivatives from
L, B, T, C_B), and the KVLCC2 MMG set (Yasukawa & Yoshimura 2015). Drag: spheres beyond the
drag crisis (Re = U D / nu ~ 5e6 here) have C_D ~ 0.2 (Achenbach 1972), subcritical or fouled
~ 0.5; chain C_Dn / C_Dt 2.4 / 1.15 studless, 2.6 / 1.4 studlink (DNV-OS-E301).
"""

import copy
from dataclasses import dataclass
import json
import math
from pathlib import Path
import sys
import time

from moor_ros.model.scenario import apply_overrides, load_raw, parse
import numpy as np


@dataclass(frozen=True)
class Knob:
    """A coefficient of the raw scenario the study varies.

    Attributes:
        key: where it lives: ``hull.NAME``, ``buoy.drag_coefficient``, ``chain.NAME`` or
            ``drag.lines``.
        symbol: how the paper / docs/model.md write it.
        low: one end of the published range.
        high: the other end.
        sources: the published values behind the range.
    """

    key: str
    symbol: str
    low: object
    high: object
    sources: str


KNOBS = (
    Knob('hull.yv', "Y'_v", -0.39, -0.31,
         'KVLCC2 MMG -0.315; Clarke 1983 -0.369 and Kijima 1990 -0.389 for this hull'),
    Knob('hull.yr', "Y'_r", 0.06, 0.09,
         'Clarke 1983 +0.068 for this hull; KVLCC2 MMG +0.083 (widened by 10 %)'),
    Knob('hull.nv', "N'_v", -0.14, -0.11,
         'Kijima 1990 -0.125 and Clarke 1983 -0.127 for this hull; KVLCC2 MMG -0.137'),
    Knob('hull.nr', "N'_r", -0.060, -0.045,
         'KVLCC2 MMG -0.049; Clarke 1983 -0.051 and Kijima 1990 -0.052 for this hull'),
    Knob('hull.x0', "X'_0", -0.040, -0.020, "KVLCC2 MMG R'_0 = 0.022; tankers up to ~0.04"),
    Knob('hull.cross_flow_drag', 'C_D (hull cross-flow)', 0.5, 0.8,
         '2-D Hoerner value 0.75 at B/2T = 1.33 (Leite et al. 1998); lower in 3-D'),
    Knob('buoy.drag_coefficient', 'C_D (buoy)', 0.2, 0.6,
         'sphere beyond the drag crisis ~0.2 (Achenbach 1972); subcritical / fouled ~0.5'),
    Knob('chain.studless', 'C_Dn, C_Dt (chain)', (2.4, 1.15), (2.6, 1.4),
         'DNV-OS-E301: studless 2.4 / 1.15, studlink 2.6 / 1.4'),
    Knob('drag.lines', 'line drag mode', 'current', 'off',
         "docs/model.md §3: 'current' = full Morison drag; 'off' = no line drag (a limit, not "
         'physics)'),
)


def edit(raw: dict, key: str, value) -> dict:
    """Return a copy of the raw scenario with one coefficient set (see :class:`Knob`)."""
    out = copy.deepcopy(raw)
    group, _, name = key.partition('.')
    if group == 'hull':
        out['vessel']['hull'][name] = value
    elif group == 'buoy':
        for line in out['lines']:
            for buoy in line.get('buoys') or []:
                buoy[name] = value
    elif group == 'chain':
        for chain in out['chains'].values():
            chain['cd_normal'], chain['cd_tangential'] = value
    elif group == 'drag':
        out.setdefault('drag', {})[name] = value
    else:
        raise ValueError(f'knob key {key!r}: unknown group {group!r}')
    return out


def variants(raw: dict) -> list:
    """(name, knob key, value) for the baseline and both ends of every knob."""
    out = [('baseline', None, None)]
    for knob in KNOBS:
        for value in (knob.low, knob.high):
            text = '/'.join(f'{v:g}' for v in value) if isinstance(value, tuple) else (
                f'{value:g}' if isinstance(value, float) else str(value))
            out.append((f'{knob.symbol} = {text}', knob.key, value))
    return out


def summarise(result) -> dict:
    """Smallest margins over the grid, where they are, the region shares and the failures.

    A grid point without an equilibrium (the model failed there) is left out of the margins
    and listed in ``failures`` with its reason; with none converged the margins are None.
    """
    points = [p for row in result.grid for p in row if p.converged]
    spec = result.spec
    failures = [{'at': [round(x, 4), round(y, 4)], 'region': 'none', 'reason': reason}
                for x, y, reason in result.failures()]
    out = {'dynamic_margin': None, 'dynamic_at': None, 'static_margin': None,
           'fractions': result.fractions, 'unconverged': len(failures),
           'failures': failures}
    if points:
        worst_dyn = min(points, key=lambda p: p.dynamic_margin)
        worst_stat = min(points, key=lambda p: p.static_margin)
        out.update(dynamic_margin=worst_dyn.dynamic_margin,
                   dynamic_at=[round(v, 4) for v in spec.values(worst_dyn.s, worst_dyn.t)],
                   static_margin=worst_stat.static_margin)
    return out


def _margin(spec, raw, s, t, start=None):
    """Dynamic margin [1/s] at one node of a modified scenario, and the equilibrium state.

    Newton from ``start`` (the node's state at the previous knob value) when given, else (or
    when that fails) the search from the default start. A model failure at the node gives
    ``(NaN, None)``, like no equilibrium (:data:`.plane.POINT_FAILURES`).
    """
    from moor_ros.model.catastrophe.plane import classify, POINT_FAILURES
    from moor_ros.model.equilibrium import find_equilibrium, newton
    from moor_ros.model.system import MooringSystem
    try:
        system = MooringSystem(parse(apply_overrides(raw, spec.overrides(s, t))))
        eq = newton(system, start) if start is not None else None
    except POINT_FAILURES:
        return math.nan, None
    try:
        if eq is None or not eq.converged:
            eq = find_equilibrium(system)
        if not eq.converged:
            return math.nan, None
        return classify(system, eq.state, s, t).dynamic_margin, eq.state
    except POINT_FAILURES:
        return math.nan, None


NODES = ((0.0, 0.0), (1.0, 0.0), (0.5, 0.5))
"""Where the threshold searches look (scaled): the small-l_w2 corners, where the baseline's
smallest dynamic margins lie, and the centre of the square."""


SEARCHES = (
    ('nr_scale', "N'_r scale (C_rN-type yaw-rate damping)", -1.0),
    ('nr_scale_no_line_drag', "N'_r scale, no line drag", -1.0),
    ('current_speed', 'current speed [m/s]', 4.0),
)
"""The threshold searches: key, label, how far to go (from the baseline value)."""


def _searched(raw: dict, key: str, value: float) -> dict:
    nr = raw['vessel']['hull']['nr']
    if key == 'nr_scale':
        return edit(raw, 'hull.nr', nr * value)
    if key == 'nr_scale_no_line_drag':
        return edit(edit(raw, 'drag.lines', 'off'), 'hull.nr', nr * value)
    return apply_overrides(raw, {'current_speed': value})


def hopf_threshold(job) -> dict:
    """Return the knob value of the first Hopf point at the nodes (one search, picklable job).

    The knob is stepped 8 times from its baseline value to the search's end at every node of
    :data:`NODES` (each equilibrium continued from the previous step's); at the first value
    that makes a node's dynamic margin negative, the crossing is bisected 10 times. A node
    without an equilibrium (a model failure there) is left out; the search ends at a value
    where no node has one, and a bisection at a point without one.

    Args:
        job: ``(spec, key, label, start, stop)``: the plane (its scenario is the baseline), the
            search key of :data:`SEARCHES`, its label, baseline value and end.
    """
    spec, key, label, start, stop = job
    raw = spec.raw
    previous, states, margins = None, [None] * len(NODES), [math.nan]
    found = None
    for value in np.linspace(start, stop, 9):
        results = [_margin(spec, _searched(raw, key, value), s, t, states[k])
                   for k, (s, t) in enumerate(NODES)]
        margins = [m for m, _ in results]
        if all(math.isnan(m) for m in margins):
            break  # no equilibrium at any node: the search ends here
        worst = int(np.nanargmin(margins))
        if margins[worst] < 0.0 and previous is not None:
            (s, t), state = NODES[worst], states[worst]
            lo, hi = previous, value
            for _ in range(10):
                mid = 0.5 * (lo + hi)
                margin, _ = _margin(spec, _searched(raw, key, mid), s, t, state)
                if math.isnan(margin):
                    break  # no equilibrium in the bracket: keep it as it is
                lo, hi = (mid, hi) if margin > 0.0 else (lo, mid)
            found = {'hopf_at': 0.5 * (lo + hi), 'node': list(spec.values(s, t)),
                     'margin_at_stop': None}
            break
        previous, states = value, [state for _, state in results]
    if found is None:
        known = [m for m in margins if not math.isnan(m)]
        found = {'hopf_at': None, 'node': None,
                 'margin_at_stop': float(min(known)) if known else None}
    return dict(scenario=spec.label, depth=spec.depth, knob=label, start=start, stop=stop,
                **found)


DEFAULT_SCENARIOS = ('paper-g2', 'paper-g1')
DEFAULT_DEPTHS = (700.0, 750.0, 800.0)
DEFAULT_RESOLUTION = (5, 4)
"""Grid nodes along x and y (a coarse grid: the study computes many sets)."""


def run_sensitivity(names, x, y, out: Path, workers, scheduler, depths=DEFAULT_DEPTHS,
                    overrides=None, force: bool = False, stream=sys.stderr) -> dict:
    """Run the study on a Dask cluster and write ``sensitivity.csv`` and ``sensitivity.json``.

    A local cluster of ``workers`` processes, or the one at ``scheduler`` (see
    :func:`moor_ros.tools.sweep.choose_cluster`); the progress bars on ``stream``. Every
    scenario and depth is checked, and the output folder prepared, before the cluster starts.

    Args:
        names: the scenarios (built-in names or YAML files); the threshold searches run for the
            first only.
        x: the horizontal :class:`~moor_ros.model.catastrophe.plane.Axis` (not water_depth).
        y: the vertical axis (not water_depth).
        out: the output folder (created if missing).
        workers: worker processes of a local cluster (when ``scheduler`` is None).
        scheduler: address of an existing cluster, or None.
        depths: the water depths [m].
        overrides: ``{canonical name: value}`` for every scenario.
        force: overwrite existing output files.
        stream: where the progress bars go (only when it is a terminal).

    Returns:
        The JSON document; ``doc['interrupted']`` when Ctrl-C stopped it.
    """
    from moor_ros.model.catastrophe.plane import PlaneSpec
    from moor_ros.tools.catastrophe_run import check_depth, prepare_output, Progress, run_sets
    from moor_ros.tools.outputs import write_text
    from moor_ros.tools.sweep import sweep_client
    overrides = overrides or {}
    bases = {name: apply_overrides(load_raw(name), overrides) for name in names}
    for raw in bases.values():
        own = parse(raw).water_depth
        for depth in depths:
            if depth != own:
                check_depth(raw, depth)

    def specs_of(batch):  # each checked here, before anything is submitted
        return [PlaneSpec(label, raw, depth, x, y) for label, _, raw, depth in batch]

    batch = [(name, v[0], bases[name] if v[1] is None else edit(bases[name], v[1], v[2]), h)
             for name in names for v in variants(bases[name]) for h in depths]
    specs = specs_of(batch)
    out = Path(out)
    prepare_output(out, [out / 'sensitivity.csv', out / 'sensitivity.json'], force)
    started = time.monotonic()
    rows = []

    def run(client, batch, specs):
        progress = Progress(stream, len(specs))
        results, interrupted = run_sets(specs, client, lambda k, r: None, progress,
                                        'crossings')
        progress.close()
        for (label, variant, _, depth), result in zip(batch, results):
            if result is not None:
                rows.append(dict(scenario=label, depth=depth, variant=variant,
                                 **summarise(result)))
        return interrupted

    thresholds = []
    with sweep_client(workers, scheduler) as client:
        interrupted = run(client, batch, specs)
        if not interrupted:
            worst = _worst_ends(rows, names, bases)
            batch = [(name, 'all at destabilising ends', raw, h)
                     for name, raw in worst.items() for h in depths]
            interrupted = run(client, batch, specs_of(batch))
        if not interrupted:
            try:
                thresholds = _thresholds(client, names[0], bases[names[0]], x, y, depths)
            except KeyboardInterrupt:
                interrupted = True
    doc = {'x': {'name': x.name, 'min': x.minimum, 'max': x.maximum, 'count': x.count},
           'y': {'name': y.name, 'min': y.minimum, 'max': y.maximum, 'count': y.count},
           'knobs': [{'key': k.key, 'symbol': k.symbol, 'low': k.low, 'high': k.high,
                      'sources': k.sources} for k in KNOBS],
           'results': rows, 'thresholds': thresholds, 'interrupted': interrupted,
           'wall_s': round(time.monotonic() - started, 1)}
    write_text(out / 'sensitivity.csv', sensitivity_csv(rows), force)
    write_text(out / 'sensitivity.json', json.dumps(doc, indent=2, default=str) + '\n', force)
    return doc


def sensitivity_csv(rows) -> str:
    """Return ``sensitivity.csv``: a row per scenario, depth and variant.

    With the count of grid points without an equilibrium (``failed``) and the first one's
    reason (``reason``); the margins are empty when no point has one.
    """
    from moor_ros.tools.catastrophe_run import csv_field
    lines = ['scenario,depth,variant,dynamic_margin,dynamic_at_x,dynamic_at_y,static_margin,'
             'I,II,III,failed,reason']
    for r in rows:
        f = r['fractions']
        at = [f'{v:g}' for v in r['dynamic_at']] if r['dynamic_at'] else ['', '']
        failures = r['failures']
        lines.append(f'{r["scenario"]},{r["depth"]:g},"{r["variant"]}",'
                     f'{_csv_number(r["dynamic_margin"])},{at[0]},{at[1]},'
                     f'{_csv_number(r["static_margin"])},{f.get("I", 0):.3f},'
                     f'{f.get("II", 0):.3f},{f.get("III", 0):.3f},{len(failures)},'
                     f'{csv_field(failures[0]["reason"]) if failures else ""}')
    return '\n'.join(lines) + '\n'


def _csv_number(value) -> str:
    return '' if value is None else f'{value:.4e}'


def _worst_ends(rows, names, bases) -> dict:
    """Per scenario: every knob at the end that lowered the smallest dynamic margin most."""
    out = {}
    for name in names:
        raw = bases[name]
        for knob in KNOBS:
            best, best_margin = None, math.inf
            for value in (knob.low, knob.high):
                label = next(v[0] for v in variants(raw) if v[1] == knob.key and v[2] == value)
                margins = [r['dynamic_margin'] for r in rows
                           if r['scenario'] == name and r['variant'] == label
                           and r['dynamic_margin'] is not None]
                if margins and min(margins) < best_margin:
                    best, best_margin = value, min(margins)
            if best is not None:
                raw = edit(raw, knob.key, best)
        out[name] = raw
    return out


def _thresholds(client, name, raw, x, y, depths) -> list:
    """Find how far the knobs of :data:`SEARCHES` must go for a Hopf point, per depth.

    One Dask task per depth and search.
    """
    from moor_ros.model.catastrophe.plane import PlaneSpec
    from moor_ros.tools.sweep import map_ordered
    start = {'nr_scale': 1.0, 'nr_scale_no_line_drag': 1.0,
             'current_speed': parse(raw).current_speed}
    jobs = [(PlaneSpec(name, raw, depth, x, y), key, label, start[key], stop)
            for depth in depths for key, label, stop in SEARCHES]
    return map_ordered(client, hopf_threshold, jobs,
                       [f'{name} {depth:g} m, Hopf search over {key}'
                        for depth in depths for key, _, _ in SEARCHES])


def sensitivity_text(doc: dict) -> str:
    """Readable tables of the study."""
    lines = ['smallest dynamic margin over the grid [1/s] (< 0: Hopf, region III), where, and '
             'the share of region II / III']
    for r in doc['results']:
        f = r['fractions']
        head = f'{r["scenario"]:9s} {r["depth"]:5.0f} m  {r["variant"]:34s} '
        failures = r.get('failures') or []
        failed = (f'  {len(failures)} point(s) without an equilibrium (region none), the first: '
                  f'{failures[0]["reason"]}' if failures else '')
        if r['dynamic_margin'] is None:
            lines.append(f'{head}no equilibrium at any grid point{failed}')
            continue
        lines.append(f'{head}{r["dynamic_margin"]:+.3e} at ({r["dynamic_at"][0]:g}, '
                     f'{r["dynamic_at"][1]:g})  static {r["static_margin"]:+.3e}  '
                     f'II {f.get("II", 0):.2f}  III {f.get("III", 0):.2f}{failed}')
    if doc['thresholds']:
        lines.append('what it takes for a Hopf point (at the small-l_w2 corners or the centre):')
    for t in doc['thresholds']:
        found = ('none (no equilibrium at the nodes)' if t['hopf_at'] is None
                 and t['margin_at_stop'] is None else
                 f'none (smallest dynamic margin {t["margin_at_stop"]:+.2e} 1/s)'
                 if t['hopf_at'] is None else
                 f'Hopf at {t["hopf_at"]:.4g} (node {t["node"][0]:g}, {t["node"][1]:g})')
        lines.append(f'{t["scenario"]:9s} {t["depth"]:5.0f} m  {t["knob"]:40s} '
                     f'{t["start"]:g} -> {t["stop"]:g}: {found}')
    lines.append(f'wall time {doc["wall_s"]:.0f} s')
    return '\n'.join(lines)

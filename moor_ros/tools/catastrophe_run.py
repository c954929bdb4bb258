# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Run `moor catastrophe`: catastrophe sets over two design parameters.

Like the paper's Figure 4 (the options: :mod:`moor_ros.cli.catastrophe`).

The sets (one per scenario and depth) are computed by :mod:`moor_ros.model.catastrophe.plan`
(imported when the command runs, so `moor --help` stays fast), their tasks run on a Dask
cluster (:mod:`moor_ros.tools.sweep`: a local one, or ``--scheduler``). Everything is checked
before the cluster starts. Each set's CSV files are written here, as soon as it is finished, so
an interrupted run (Ctrl-C) keeps every finished set; the summary (fractions, JSON, figure)
covers the finished sets.
"""

from dataclasses import dataclass
import json
import math
from pathlib import Path
import sys
import time

from moor_ros.model.errors import ModelError
from moor_ros.model.scenario import apply_overrides, CANONICAL, load_raw, parse, parse_override
from moor_ros.model.scenario import DEFAULT_SCENARIO
from moor_ros.tools.outputs import check_writable, OutputError, write_atomic
from moor_ros.tools.sweep import run_planners, sweep_client

DEFAULT_X = 'buoy_diameter:5:7'
DEFAULT_Y = 'suspended_length:600:750'
DEFAULT_RESOLUTION = '21x16'


class CatastropheUsageError(ModelError):
    """Bad `moor catastrophe` arguments (exit 2)."""


# --- arguments ------------------------------------------------------------------------------

def parse_axis(text: str, option: str, count: int):
    """``NAME:MIN:MAX`` to an :class:`~.catastrophe.plane.Axis` of ``count`` values."""
    from moor_ros.model.catastrophe.plane import Axis
    parts = text.split(':')
    if len(parts) != 3:
        raise CatastropheUsageError(f'{option} {text!r}: expected NAME:MIN:MAX')
    name = parts[0].strip()
    if name not in CANONICAL:
        raise CatastropheUsageError(f'{option} {text!r}: unknown parameter {name!r} (allowed: '
                                    f'{", ".join(CANONICAL)})')
    try:
        low, high = float(parts[1]), float(parts[2])
    except ValueError:
        raise CatastropheUsageError(f'{option} {text!r}: MIN and MAX must be numbers') from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise CatastropheUsageError(f'{option} {text!r}: MIN and MAX must be finite')
    if not low < high:
        raise CatastropheUsageError(f'{option} {text!r}: MIN must be below MAX')
    return Axis(name, low, high, count)


def parse_resolution(text: str) -> tuple:
    """``NXxNY`` (or ``NX,NY``, or ``N``) to (nx, ny), each in 2..1001."""
    parts = text.lower().replace(',', 'x').split('x')
    try:
        counts = [int(p) for p in parts]
    except ValueError:
        raise CatastropheUsageError(f'--resolution {text!r}: expected NXxNY, e.g. 21x16') \
            from None
    if len(counts) == 1:
        counts *= 2
    if len(counts) != 2 or not all(2 <= c <= 1001 for c in counts):
        raise CatastropheUsageError(f'--resolution {text!r}: expected NXxNY with each in '
                                    f'2..1001')
    return tuple(counts)


def parse_depths(text):
    """``700,750,800`` to a tuple of depths [m] (None: the scenario's own)."""
    if text is None:
        return None
    depths = []
    for item in text.split(','):
        try:
            value = float(item)
        except ValueError:
            raise CatastropheUsageError(f'--depths {text!r}: {item.strip()!r} is not a '
                                        f'number') from None
        if not (math.isfinite(value) and 0.0 < value <= 12000.0):
            raise CatastropheUsageError(f'--depths {text!r}: each depth must lie in '
                                        f'(0, 12000] m')
        if value in depths:
            raise CatastropheUsageError(f'--depths {text!r}: {value:g} m given twice')
        depths.append(value)
    return tuple(depths)


def scenario_names(items) -> list:
    """Return the scenarios of repeated/comma-separated ``--scenario`` options."""
    names = [n.strip() for item in (items or [DEFAULT_SCENARIO]) for n in item.split(',')]
    if not all(names):
        raise CatastropheUsageError('--scenario: empty name')
    if len(set(names)) != len(names):
        raise CatastropheUsageError(f'--scenario: {names} names a scenario twice')
    return names


def build_specs(args) -> list:
    """Every set to compute, as :class:`~.catastrophe.plane.PlaneSpec` s, in order."""
    from moor_ros.model.catastrophe.plane import PlaneSpec
    nx, ny = parse_resolution(args.resolution or DEFAULT_RESOLUTION)
    x = parse_axis(args.x, '--x', nx)
    y = parse_axis(args.y, '--y', ny)
    if x.name == y.name:
        raise CatastropheUsageError(f'--x and --y are both {x.name}: choose two parameters')
    depths = parse_depths(args.depths)
    overrides = dict(parse_override(item) for item in args.set)
    for axis, option in ((x, '--x'), (y, '--y')):
        if axis.name in overrides:
            raise CatastropheUsageError(f'--set {axis.name} conflicts with {option} '
                                        f'{axis.name}')
    on_axis = 'water_depth' in (x.name, y.name)
    if depths is not None and (on_axis or 'water_depth' in overrides):
        raise CatastropheUsageError('--depths cannot be combined with water_depth as an axis '
                                    'or in --set')
    specs = []
    for name in scenario_names(args.scenario):
        raw = apply_overrides(load_raw(name), overrides)
        label = Path(name).stem if name.endswith(('.yaml', '.yml')) else name
        own = parse(raw).water_depth
        for depth in (depths or ((None,) if on_axis else (own,))):
            if depth is not None and depth != own:
                check_depth(raw, depth)
            specs.append(PlaneSpec(label, raw, depth, x, y))
    return specs


def check_depth(raw, depth):
    """Refuse a depth the scenario's lines cannot reach before any output is created."""
    from moor_ros.model.system import MooringSystem
    MooringSystem(parse(apply_overrides(raw, {'water_depth': depth})))


def set_key(spec) -> str:
    """File-name stem of a set, e.g. ``paper-g1_750m``."""
    safe = ''.join(c if c.isalnum() or c in '-_.' else '_' for c in spec.label)
    return safe if spec.depth is None else f'{safe}_{spec.depth:g}m'


# --- running --------------------------------------------------------------------------------

class Progress:
    """A one-line progress bar on a terminal (nothing when the stream is not a terminal)."""

    def __init__(self, stream, total_sets: int, width: int = 28):
        self.stream = stream if stream is not None and stream.isatty() else None
        self.total = total_sets
        self.width = width
        self.started = time.monotonic()
        self.shown = 0.0

    def update(self, fraction: float, sets_done: int, evaluations: int, force=False):
        """Redraw (at most five times a second)."""
        now = time.monotonic()
        if self.stream is None or (now - self.shown < 0.2 and not force):
            return
        self.shown = now
        filled = int(round(self.width * min(max(fraction, 0.0), 1.0)))
        elapsed = int(now - self.started)
        self.stream.write(f'\rmoor catastrophe [{"#" * filled}{"-" * (self.width - filled)}] '
                          f'{100 * fraction:3.0f}%  {sets_done}/{self.total} sets  '
                          f'{evaluations} equilibria  {elapsed // 60:02d}:{elapsed % 60:02d} ')
        self.stream.flush()

    def close(self):
        """End the bar's line."""
        if self.stream is not None:
            self.stream.write('\n')
            self.stream.flush()


def run_sets(specs, client, on_done, progress: Progress = None, boundaries: str = 'curves'):
    """Compute every set on a Dask cluster.

    Compute every set on a Dask cluster; ``on_done(index, CatastropheSet)`` is called here as
    each one finishes.

    Args:
        specs: the planes.
        client: a :class:`distributed.Client` (see :func:`moor_ros.tools.sweep.sweep_client`).
        on_done: called with (index, set) as each set finishes.
        progress: the progress bar, or None.
        boundaries: as :class:`~moor_ros.model.catastrophe.plan.SetPlanner`'s.

    Returns:
        ``(results, interrupted)``: the finished sets by index (None where unfinished) and
        whether Ctrl-C stopped the run (its outstanding tasks are cancelled).
    """
    from moor_ros.model.catastrophe.plan import SetPlanner
    planners = [SetPlanner(spec, k, boundaries) for k, spec in enumerate(specs)]
    results = [None] * len(specs)

    def accept(outcome):
        planner = planners[outcome[0].set_index]
        planner.accept(*outcome)
        if planner.done and results[planner.set_index] is None:
            result = planner.result()
            on_done(planner.set_index, result)  # a set counts as finished once it is written
            results[planner.set_index] = result

    def report(force=False):
        if progress is not None:
            progress.update(sum(p.progress for p in planners) / len(planners),
                            sum(r is not None for r in results),
                            sum(p.evaluations for p in planners), force)

    try:
        run_planners(client, planners, accept, report)
    except KeyboardInterrupt:
        return results, True
    finally:
        report(force=True)
    return results, False


# --- outputs --------------------------------------------------------------------------------

def set_files(out: Path, spec) -> tuple:
    """Return the per-set files: boundary points and grid classification."""
    key = set_key(spec)
    return out / f'{key}_boundaries.csv', out / f'{key}_grid.csv'


def summary_files(out: Path, plot: bool) -> tuple:
    """Return the run's summary files."""
    return (out / 'fractions.csv', out / 'catastrophe.json') + (
        (out / 'catastrophe.png',) if plot else ())


def prepare_output(out: Path, paths, force: bool):
    """Create the folder ``out`` and refuse to overwrite any of ``paths`` without ``force``."""
    if not out.exists():
        parent = out.parent if str(out.parent) else Path('.')
        if not parent.is_dir():
            raise OutputError(f'cannot create {out}: folder {parent} does not exist')
        out.mkdir()
    elif not out.is_dir():
        raise OutputError(f'{out} exists and is not a folder')
    for path in paths:
        check_writable(path, force)


def _write_text(path: Path, text: str, force: bool):
    try:
        write_atomic(path, lambda handle: handle.write(text), force)
    except OSError as err:
        raise OutputError(f'cannot write {path}: {err.strerror or err}') from None


def write_set(out: Path, result, force: bool):
    """Write one finished set's boundary and grid CSVs."""
    spec = result.spec
    bounds, grid = set_files(out, spec)
    lines = [f'kind,curve,{spec.x.name},{spec.y.name}']
    for k, curve in enumerate(result.curves):
        lines += [f'{curve.kind},{k},{x:.10g},{y:.10g}' for x, y in curve.points]
    _write_text(bounds, '\n'.join(lines) + '\n', force)
    lines = [f'{spec.x.name},{spec.y.name},region,margin,static_margin,dynamic_margin,'
             f'static_test,hopf_test,unstable_real,unstable_pairs,converged,restarted']
    for row in result.grid:
        for p in row:
            x, y = spec.values(p.s, p.t)
            lines.append(f'{x:.10g},{y:.10g},{p.region},{p.margin:.6g},{p.static_margin:.6g},'
                         f'{p.dynamic_margin:.6g},{p.static_test:.6g},{p.hopf_test:.6g},'
                         f'{p.unstable_real},{p.unstable_pairs},{int(p.converged)},'
                         f'{int(p.restarted)}')
    _write_text(grid, '\n'.join(lines) + '\n', force)


def axis_dict(axis) -> dict:
    """JSON form of an axis."""
    return {'name': axis.name, 'min': axis.minimum, 'max': axis.maximum, 'count': axis.count,
            'unit': axis.unit}


def set_dict(result) -> dict:
    """JSON form of a finished set (the issue's contract plus bookkeeping)."""
    spec = result.spec
    return {'scenario': spec.label, 'depth': spec.depth,
            'fractions': {k: round(v, 6) for k, v in result.fractions.items()},
            'boundaries': [{'kind': c.kind, 'closed': c.closed,
                            'points': [[float(x), float(y)] for x, y in c.points]}
                           for c in result.curves],
            'evaluations': result.evaluations, 'restarts': result.restarts,
            'unconverged': sum(not p.converged for row in result.grid for p in row),
            'compute_s': round(result.compute_s, 2)}


def write_summary(out: Path, specs, results, doc: dict, plot: bool, force: bool) -> list:
    """Write fractions.csv, catastrophe.json and (if asked) the figure for the finished sets."""
    done = [r for r in results if r is not None]
    fractions, json_path, *png = summary_files(out, plot)
    lines = ['scenario,depth,I,II,III']
    for r in done:
        f = r.fractions
        depth = '' if r.spec.depth is None else f'{r.spec.depth:g}'
        lines.append(f'{r.spec.label},{depth},{f.get("I", 0.0):.4f},{f.get("II", 0.0):.4f},'
                     f'{f.get("III", 0.0):.4f}')
    _write_text(fractions, '\n'.join(lines) + '\n', force)
    written = [fractions, json_path]
    if png and done:
        from moor_ros.tools.catastrophe_plot import figure4
        fig = figure4(done)
        try:
            write_atomic(png[0], lambda handle: fig.savefig(handle.buffer, format='png',
                                                            dpi=150), force)
        except OSError as err:
            raise OutputError(f'cannot write {png[0]}: {err.strerror or err}') from None
        written.append(png[0])
    doc['files'] = [str(p) for p in written + [f for r in done for f in set_files(out, r.spec)]]
    _write_text(json_path, json.dumps(doc, indent=2) + '\n', force)
    return written


def summary_text(doc: dict) -> str:
    """Readable table of the region shares and boundaries."""
    rows = [f'{"scenario":12s} {"depth":>7s} {"I":>6s} {"II":>6s} {"III":>6s}  boundaries'
            f'{"":12s} equilibria  time']
    for r in doc['results']:
        f = r['fractions']
        kinds = [b['kind'] for b in r['boundaries']]
        curves = ', '.join(f'{kinds.count(k)} {k}' for k in ('static', 'dynamic')
                           if k in kinds) or 'none'
        depth = '-' if r['depth'] is None else f'{r["depth"]:g} m'
        rows.append(f'{r["scenario"]:12s} {depth:>7s} {f.get("I", 0):6.3f} {f.get("II", 0):6.3f} '
                    f'{f.get("III", 0):6.3f}  {curves:22s} {r["evaluations"]:10d}  '
                    f'{r["compute_s"]:.0f} s')
    return '\n'.join(rows)


@dataclass(frozen=True)
class CatastropheRun:
    """What a `moor catastrophe` run did.

    Attributes:
        doc: the JSON document (also written to ``catastrophe.json``).
        sets: how many sets were asked for (``doc['results']`` holds the finished ones).
        out: the output folder.
    """

    doc: dict
    sets: int
    out: Path


def run_catastrophe(args, workers, scheduler, stream=sys.stderr) -> CatastropheRun:
    """Compute and write the sets of the `moor catastrophe` options ``args`` on Dask.

    On a local cluster of ``workers`` processes, or the one at ``scheduler`` (see
    :func:`moor_ros.tools.sweep.choose_cluster`); the progress bar on ``stream``.

    Everything is checked, and the output folder prepared, before the cluster starts; Ctrl-C
    keeps the finished sets (``doc['interrupted']``).
    """
    specs = build_specs(args)
    out = Path(args.out)
    plot = not args.no_plot
    prepare_output(out, [f for spec in specs for f in set_files(out, spec)]
                   + list(summary_files(out, plot)), args.force)
    started = time.monotonic()
    with sweep_client(workers, scheduler) as client:
        running = len(client.nthreads())  # worker processes (a cluster's own count)
        progress = Progress(stream, len(specs))
        results, interrupted = run_sets(specs, client,
                                        lambda k, r: write_set(out, r, args.force), progress)
        progress.close()
    doc = {'x': axis_dict(specs[0].x), 'y': axis_dict(specs[0].y),
           'results': [set_dict(r) for r in results if r is not None],
           'interrupted': interrupted, 'workers': running,
           'scheduler': 'local' if scheduler is None else scheduler,
           'wall_s': round(time.monotonic() - started, 1)}
    write_summary(out, specs, results, doc, plot, args.force)
    return CatastropheRun(doc, len(specs), out)

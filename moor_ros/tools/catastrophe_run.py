# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Run `moor catastrophe`: catastrophe sets over two design parameters.

Like the paper's Figure 4 (the options: :mod:`moor_ros.cli.catastrophe`).

The sets (one per scenario and depth) are computed by :mod:`moor_ros.model.catastrophe.plan`
(imported when the command runs, so `moor --help` stays fast), their tasks run on a Dask
cluster (:mod:`moor_ros.tools.sweep`: a local one, or ``--scheduler``). Everything is checked
before the cluster starts. Each set's CSV files are written here, as soon as it is finished, so
an interrupted run (Ctrl-C) keeps every finished set; the summary (fractions, JSON, figure)
covers the finished sets. A grid point where the model fails (no line solution, a scenario
the values make invalid, no convergence) is that point's result: region ``none`` with the
reason (the grid CSV's ``reason`` column, the JSON's ``failures``, a grey x in the figure), and
the set goes on.
"""

from dataclasses import dataclass
import json
from pathlib import Path
import sys
import time

from moor_ros.model.scenario import apply_overrides, load_raw, parse
from moor_ros.tools.outputs import check_writable, OutputError, write_atomic, write_text
from moor_ros.tools.sweep import run_planners, sweep_client

DEFAULT_X = ('buoy_diameter', 5.0, 7.0)
"""The horizontal axis of the design square: (parameter, minimum, maximum)."""
DEFAULT_Y = ('suspended_length', 600.0, 750.0)
"""The vertical axis of the design square: (parameter, minimum, maximum)."""
DEFAULT_RESOLUTION = (21, 16)
"""Grid nodes along x and y."""


# --- the sets -------------------------------------------------------------------------------

def default_axes(resolution=DEFAULT_RESOLUTION) -> tuple:
    """Return the :class:`~.catastrophe.plane.Axis` pair of the design square.

    Args:
        resolution: ``(nx, ny)``, the grid nodes along x and y.
    """
    from moor_ros.model.catastrophe.plane import Axis
    nx, ny = resolution
    return Axis(*DEFAULT_X, nx), Axis(*DEFAULT_Y, ny)


def build_specs(scenarios, x, y, depths=None, overrides=None) -> list:
    """Every set to compute, as :class:`~.catastrophe.plane.PlaneSpec` s, in order.

    Each scenario's scenario files are read and every depth is checked here, before any output
    is created.

    Args:
        scenarios: built-in scenario names or YAML files, one chart.
        x: the horizontal :class:`~.catastrophe.plane.Axis`.
        y: the vertical axis.
        depths: water depths [m], one set per scenario and depth (None: the scenario's own;
            none at all when water_depth is an axis).
        overrides: ``{canonical name: value}`` for every scenario.
    """
    from moor_ros.model.catastrophe.plane import PlaneSpec
    overrides = overrides or {}
    on_axis = 'water_depth' in (x.name, y.name)
    specs = []
    for name in scenarios:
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


def write_set(out: Path, result, force: bool):
    """Write one finished set's boundary and grid CSVs."""
    spec = result.spec
    bounds, grid = set_files(out, spec)
    lines = [f'kind,curve,{spec.x.name},{spec.y.name}']
    for k, curve in enumerate(result.curves):
        lines += [f'{curve.kind},{k},{x:.10g},{y:.10g}' for x, y in curve.points]
    write_text(bounds, '\n'.join(lines) + '\n', force)
    lines = [f'{spec.x.name},{spec.y.name},region,margin,static_margin,dynamic_margin,'
             f'static_test,hopf_test,unstable_real,unstable_pairs,converged,restarted,reason']
    for row in result.grid:
        for p in row:
            x, y = spec.values(p.s, p.t)
            lines.append(f'{x:.10g},{y:.10g},{p.region},{p.margin:.6g},{p.static_margin:.6g},'
                         f'{p.dynamic_margin:.6g},{p.static_test:.6g},{p.hopf_test:.6g},'
                         f'{p.unstable_real},{p.unstable_pairs},{int(p.converged)},'
                         f'{int(p.restarted)},{csv_field(p.reason)}')
    write_text(grid, '\n'.join(lines) + '\n', force)


def csv_field(text: str) -> str:
    """Return a text as one CSV field: quoted when it holds a comma, a quote or a newline."""
    if any(c in text for c in ',"\n\r'):
        return '"' + text.replace('"', '""') + '"'
    return text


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
            'failures': [{spec.x.name: float(x), spec.y.name: float(y), 'region': 'none',
                          'reason': reason} for x, y, reason in result.failures()],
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
    write_text(fractions, '\n'.join(lines) + '\n', force)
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
    write_text(json_path, json.dumps(doc, indent=2) + '\n', force)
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
    for r in doc['results']:
        failures = r.get('failures') or []
        if failures:
            depth = '' if r['depth'] is None else f' {r["depth"]:g} m'
            first = failures[0]
            at = ', '.join(f'{k} = {v:.6g}' for k, v in first.items()
                           if k not in ('region', 'reason'))
            rows.append(f'{r["scenario"]}{depth}: {len(failures)} grid point(s) without an '
                        f'equilibrium (region none), the first at {at}: {first["reason"]}')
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


def run_catastrophe(specs, out: Path, workers, scheduler, plot: bool = True,
                    force: bool = False, stream=sys.stderr) -> CatastropheRun:
    """Compute the sets ``specs`` on Dask and write them and their summary in ``out``.

    On a local cluster of ``workers`` processes, or the one at ``scheduler`` (see
    :func:`moor_ros.tools.sweep.choose_cluster`); the progress bar on ``stream``.

    The output folder is prepared (nothing is overwritten without ``force``) before the cluster
    starts; Ctrl-C keeps the finished sets (``doc['interrupted']``).

    Args:
        specs: the planes (see :func:`build_specs`).
        out: the output folder (created if missing).
        workers: worker processes of a local cluster (when ``scheduler`` is None).
        scheduler: address of an existing cluster, or None.
        plot: also write ``catastrophe.png``.
        force: overwrite existing output files.
        stream: where the progress bar goes (only when it is a terminal).
    """
    out = Path(out)
    prepare_output(out, [f for spec in specs for f in set_files(out, spec)]
                   + list(summary_files(out, plot)), force)
    started = time.monotonic()
    with sweep_client(workers, scheduler) as client:
        running = len(client.nthreads())  # worker processes (a cluster's own count)
        progress = Progress(stream, len(specs))
        results, interrupted = run_sets(specs, client,
                                        lambda k, r: write_set(out, r, force), progress)
        progress.close()
    doc = {'x': axis_dict(specs[0].x), 'y': axis_dict(specs[0].y),
           'results': [set_dict(r) for r in results if r is not None],
           'interrupted': interrupted, 'workers': running,
           'scheduler': 'local' if scheduler is None else scheduler,
           'wall_s': round(time.monotonic() - started, 1)}
    write_summary(out, specs, results, doc, plot, force)
    return CatastropheRun(doc, len(specs), out)

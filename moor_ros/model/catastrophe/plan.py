# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The work plan of a catastrophe set: tasks, their order, and the assembled result.

A set is computed in phases: grid column 0 from the default start, every grid row continued
from its column-0 point, the crossings on the grid edges where a test function changes sign,
then each boundary curve traced both ways from the first crossing not yet on a curve. The
phases are small picklable :class:`Task` objects released by :class:`SetPlanner` as their
inputs arrive, so a caller may run them in parallel (`moor catastrophe` does, on Dask: see
:mod:`moor_ros.tools.sweep`) or in order (:func:`compute_set`). The assembled set does not depend
on the order in which the results arrive: every task is a pure function of its inputs, the seeds
are sorted, and a speculative trace counts only where it is used. The share of the plane in each
region comes from the boundary crossings along every grid row
(:func:`moor_ros.model.catastrophe.shares.fractions`).
"""

from dataclasses import dataclass
import math
import time

from moor_ros.model.catastrophe.plane import (BoundaryCurve, BoundaryPoint, KINDS, PlaneSolver,
                                              PlaneSpec, segment_distance)
from moor_ros.model.catastrophe.shares import fractions
from moor_ros.model.errors import CatastropheError, one_line, TaskError
import numpy as np

BOUNDARY_MODES = ('curves', 'crossings', 'none')


@dataclass(frozen=True, eq=False)
class CatastropheSet:
    """A computed catastrophe set.

    Attributes:
        spec: what was computed.
        grid: the grid's :class:`PlanePoint` s, indexed ``grid[j][i]`` (row j along y).
        seeds: boundary points located on grid lines.
        curves: the traced boundary curves.
        fractions: share of the plane in each region ('I', 'II', 'III'; 'none' if any point
            has no equilibrium).
        evaluations: equilibria solved and classified.
        restarts: continuation steps that fell back to the default start.
        compute_s: summed compute time of the tasks [s].
    """

    spec: PlaneSpec
    grid: tuple
    seeds: tuple
    curves: tuple
    fractions: dict
    evaluations: int
    restarts: int
    compute_s: float

    def regions(self) -> np.ndarray:
        """Region labels on the grid, shape (ny, nx)."""
        return np.array([[p.region for p in row] for row in self.grid])

    def failures(self) -> list:
        """Return the grid points without an equilibrium, ``(x, y, reason)``, row by row."""
        return [(*(float(v) for v in self.spec.values(p.s, p.t)), p.reason)
                for row in self.grid for p in row if not p.converged]


@dataclass(frozen=True, eq=False)
class Task:
    """One unit of work of a set, runnable anywhere by :func:`run_task`.

    Attributes:
        set_index: which planner it belongs to (for the caller's bookkeeping).
        spec: the plane.
        kind: 'column' (grid column 0 from the default start), 'row' (one grid row continued
            from its column-0 point), 'edges' (locate crossings on grid edges) or 'trace'.
        payload: the kind's arguments: () for 'column'; (row index, column-0 point) for 'row';
            ((kind, point, point, edge), ...) for 'edges'; (seed, direction, step, curve
            number) for 'trace'.
    """

    set_index: int
    spec: PlaneSpec
    kind: str
    payload: tuple


def describe(task: Task) -> str:
    """Say which set and which part of its grid a task covers.

    E.g. ``paper-g1 750 m, grid row 3 (suspended_length = 650 m)``.
    """
    spec = task.spec
    where = spec.label if spec.depth is None else f'{spec.label} {spec.depth:g} m'
    if task.kind == 'row':
        y = spec.y.value(spec.y.grid()[task.payload[0]])
        return f'{where}, grid row {task.payload[0]} ({spec.y.name} = {y:g} {spec.y.unit})'
    if task.kind == 'trace':
        seed = task.payload[0]
        return (f'{where}, {seed.kind} boundary trace from {_at(spec, seed.s, seed.t)} '
                f'({"forward" if task.payload[1] == 1 else "backward"})')
    names = {'column': 'grid column 0', 'edges': 'crossings on grid edges'}
    return f'{where}, {names.get(task.kind, task.kind)}'


def _at(spec: PlaneSpec, s: float, t: float) -> str:
    x, y = spec.values(s, t)
    return f'{spec.x.name} = {x:.6g} {spec.x.unit}, {spec.y.name} = {y:.6g} {spec.y.unit}'


def run_task(task: Task):
    """Run a task; returns ``(task, result, evaluations, restarts, seconds)``.

    Raises:
        TaskError: anything the task raised, in one line naming the task and the grid point.
    """
    solver = PlaneSolver(task.spec)
    try:
        return _run(task, solver)
    except Exception as err:  # noqa: B902 - reported, with where it happened, to the client
        at = '' if solver.at is None else f' at {_at(task.spec, *solver.at)}'
        raise TaskError(f'{describe(task)}: failed{at}: {one_line(err, named=True)}') from None


def _run(task: Task, solver: PlaneSolver):
    started = time.perf_counter()
    ts = task.spec.y.grid()
    if task.kind == 'column':
        points, start = [], None
        for t in ts:
            start = solver.point(0.0, t, start)
            points.append(start)
        result = tuple(points)
    elif task.kind == 'row':
        j, start = task.payload
        points = [start]
        for s in task.spec.x.grid()[1:]:
            points.append(solver.point(s, ts[j], points[-1]))
        result = tuple(points)
    elif task.kind == 'edges':
        found = []
        for kind, a, b, edge in task.payload:
            point = solver.locate(a, b, kind, edge)
            if point is not None:
                found.append(point)
        result = tuple(found)
    elif task.kind == 'trace':
        seed, direction, step, _ = task.payload
        result = solver.trace(seed, direction, step)
    else:
        raise CatastropheError(f'task kind {task.kind!r}: unknown')
    return task, result, solver.evaluations, solver.restarts, time.perf_counter() - started


class SetPlanner:
    """The tasks of one catastrophe set, released as their inputs become available.

    Phases: grid column 0 (one task, from the default start), the grid rows (one task each,
    continued from column 0), the crossings on grid edges (one task per row of edges), then the
    boundary curves, seeded by the first crossing not yet on a traced curve: the forward trace
    is a task, the backward one is *speculative* (:meth:`speculative`): a caller with an idle
    worker may start it at once; otherwise it is released only if the forward trace does not
    close on itself (a closed curve needs one trace, an open one both).

    Args:
        spec: the plane.
        set_index: the index copied into every task.
        boundaries: 'curves' (locate crossings and trace the curves), 'crossings' (locate
            the crossings on grid edges only) or 'none' (grid only).
    """

    def __init__(self, spec: PlaneSpec, set_index: int = 0, boundaries: str = 'curves'):
        if boundaries not in BOUNDARY_MODES:
            raise CatastropheError(f'boundaries = {boundaries!r}: must be one of '
                                   f'{", ".join(BOUNDARY_MODES)}')
        self.spec = spec
        self.set_index = set_index
        self.boundaries = boundaries
        self.grid = [[None] * spec.x.count for _ in range(spec.y.count)]
        self.phase = 'column'
        self.queue = [self._task('column', ())]
        self.in_flight = 0
        self.rows_left = spec.y.count
        self.edges_left = 0
        self.seeds = []
        self.uncovered = []
        self.curves = []
        self.tracing = None  # [seed, forward result, backward result, backward task]
        self.evaluations = 0
        self.restarts = 0
        self.compute_s = 0.0
        self.step = 0.6 * min(1.0 / (spec.x.count - 1), 1.0 / (spec.y.count - 1))

    @property
    def done(self) -> bool:
        """All tasks have run and nothing more is to come."""
        return self.phase == 'done'

    @property
    def progress(self) -> float:
        """Rough share of the work done, 0..1."""
        if self.phase == 'done':
            return 1.0
        ny = self.spec.y.count
        grid = (0.0 if self.phase == 'column' else 0.05 + 0.95 * (ny - self.rows_left) / ny)
        if self.boundaries == 'none':
            return 0.99 * grid
        edges = 1.0 if self.phase == 'trace' else (
            0.0 if self.phase != 'edges' else 1.0 - self.edges_left / ny)
        curves = (1.0 - len(self.uncovered) / len(self.seeds)) if self.seeds else 0.0
        return 0.7 * grid + 0.1 * edges + 0.2 * (curves if self.phase == 'trace' else 0.0)

    def pending(self) -> list:
        """Tasks that can run now (each is handed out once)."""
        tasks, self.queue = self.queue, []
        self.in_flight += len(tasks)
        return tasks

    def speculative(self) -> list:
        """Return a task that may turn out not to be needed (the backward trace), once."""
        if self.tracing is None or self.tracing[3] is None:
            return []
        task, self.tracing[3] = self.tracing[3], None
        self.in_flight += 1
        return [task]

    def _task(self, kind, payload):
        return Task(self.set_index, self.spec, kind, payload)

    def stale(self, task: Task) -> bool:
        """Tell whether a task handed out earlier is no longer needed.

        E.g. a backward trace of a curve that closed without it; its result would be ignored.
        """
        return task.kind == 'trace' and (self.tracing is None
                                         or task.payload[3] != len(self.curves))

    def accept(self, task: Task, result, evaluations: int, restarts: int, seconds: float):
        """Take the result of a task handed out by :meth:`pending` or :meth:`speculative`."""
        self.in_flight -= 1
        if self.stale(task):
            return
        if task.kind == 'trace':
            self._accept_trace(task, result, (evaluations, restarts, seconds))
            return
        self._count(evaluations, restarts, seconds)
        if task.kind == 'column':
            for j, point in enumerate(result):
                self.grid[j][0] = point
            self.phase = 'rows'
            self.queue += [self._task('row', (j, p)) for j, p in enumerate(result)]
        elif task.kind == 'row':
            self.grid[task.payload[0]] = list(result)
            self.rows_left -= 1
            if self.rows_left == 0:
                groups = list(self._edge_groups()) if self.boundaries != 'none' else []
                self.edges_left = len(groups)
                self.queue += [self._task('edges', tuple(g)) for g in groups]
                self.phase = 'edges' if groups else 'done'
        elif task.kind == 'edges':
            self.edges_left -= 1
            self.seeds.extend(result)
            if self.edges_left == 0:
                self.seeds.sort(key=lambda p: (KINDS.index(p.kind), p.t, p.s, p.edge))
                self.uncovered = list(self.seeds)
                self.phase = 'trace'
                if self.boundaries == 'crossings':
                    self.uncovered = []
                self._next_curve()

    def _count(self, evaluations, restarts, seconds):
        self.evaluations += evaluations
        self.restarts += restarts
        self.compute_s += seconds

    def _accept_trace(self, task, result, counts):
        """Accept a trace's result when the curve needs it.

        A backward trace counts only if the curve needs it (so the counts do not depend on
        whether it was started speculatively).
        """
        forward = task.payload[1] == 1
        self.tracing[1 if forward else 2] = (result, counts)
        if forward and result[1] == 'closed':
            self.tracing[2], self.tracing[3] = (result, (0, 0, 0.0)), None  # one trace is all
        elif forward and self.tracing[3] is not None:
            self.queue.append(self.tracing[3])  # open: now the backward trace is needed
            self.tracing[3] = None
        if self.tracing[1] is None or self.tracing[2] is None:
            return
        seed, (ahead, ahead_counts), (behind, behind_counts) = self.tracing[:3]
        self._count(*ahead_counts)
        self._count(*behind_counts)
        curve = _join(self.spec, seed, ahead, behind)
        self.curves.append(curve)
        self.uncovered = [p for p in self.uncovered
                          if p is not seed and not _covers(curve, p, self.spec)]
        self._next_curve()

    def _next_curve(self):
        if not self.uncovered:
            self.tracing = None
            self.phase = 'done'
            return
        seed = self.uncovered.pop(0)
        number = len(self.curves)  # tells a late result of an earlier curve's trace apart
        self.tracing = [seed, None, None, self._task('trace', (seed, -1, self.step, number))]
        self.queue.append(self._task('trace', (seed, 1, self.step, number)))

    def _edge_groups(self):
        nx, ny = self.spec.x.count, self.spec.y.count
        for j in range(ny):
            edges = [((i, j), (i + 1, j)) for i in range(nx - 1)]
            if j + 1 < ny:
                edges += [((i, j), (i, j + 1)) for i in range(nx)]
            group = []
            for (i0, j0), (i1, j1) in edges:
                a, b = self.grid[j0][i0], self.grid[j1][i1]
                for kind in _edge_kinds(a, b):
                    group.append((kind, a, b, ((i0, j0), (i1, j1))))
            if group:
                yield group

    def result(self) -> CatastropheSet:
        """Return the set as computed so far (complete once :attr:`done`)."""
        grid = tuple(tuple(row) for row in self.grid)
        complete = all(p is not None for row in grid for p in row)
        return CatastropheSet(self.spec, grid, tuple(self.seeds), tuple(self.curves),
                              fractions(self.spec, grid, self.seeds, self.curves)
                              if complete else {}, self.evaluations, self.restarts,
                              self.compute_s)


def compute_set(spec: PlaneSpec, boundaries: str = 'curves') -> CatastropheSet:
    """Compute one catastrophe set in this process, task after task (see :class:`SetPlanner`)."""
    planner = SetPlanner(spec, boundaries=boundaries)
    while not planner.done:
        tasks = planner.pending()
        if not tasks:
            raise CatastropheError('planner stalled with nothing to run')  # a bug, not input
        for task in tasks:
            planner.accept(*run_task(task))
    return planner.result()


def _edge_kinds(a, b):
    """Boundary kinds whose test function changes sign between two grid nodes."""
    if a is None or b is None or not (a.converged and b.converged):
        return ()
    kinds = []
    if a.static_test * b.static_test < 0.0:
        kinds.append('static')
    if a.dynamic_margin * b.dynamic_margin < 0.0:  # PlanePoint.test('dynamic')
        kinds.append('dynamic')
    return tuple(kinds)


def _join(spec, seed, forward, backward) -> BoundaryCurve:
    """One curve from the two traces through a seed."""
    (ahead, end_ahead), (behind, end_behind) = forward, backward
    if end_ahead == 'closed':
        points, closed, ends = list(ahead), True, ('closed', 'closed')
    else:
        points = list(reversed(behind[1:])) + list(ahead)
        closed, ends = False, (end_behind, end_ahead)
    kept = [points[0]]
    for p in points[1:]:
        if math.hypot(p.s - kept[-1].s, p.t - kept[-1].t) > 2.0 * spec.tolerance:
            kept.append(p)
    points = kept
    scaled = np.array([(p.s, p.t) for p in points])
    values = np.array([spec.values(p.s, p.t) for p in points])
    return BoundaryCurve(seed.kind, values, scaled, closed, ends)


def _segments_cross(p1, p2, q1, q2) -> bool:
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    return d1 * d2 <= 0.0 and d3 * d4 <= 0.0


def _covers(curve: BoundaryCurve, seed: BoundaryPoint, spec: PlaneSpec) -> bool:
    """Whether a traced curve passes through a seed's grid edge (or very near the seed)."""
    if curve.kind != seed.kind:
        return False
    pts = curve.scaled
    spacing = min(1.0 / (spec.x.count - 1), 1.0 / (spec.y.count - 1))
    if len(pts) == 1:
        return bool(np.hypot(*(pts[0] - (seed.s, seed.t))) < 0.15 * spacing)
    nearest = min(segment_distance(seed, pts[k], pts[k + 1]) for k in range(len(pts) - 1))
    if nearest < 0.15 * spacing:
        return True
    if seed.edge is None:
        return False
    (i0, j0), (i1, j1) = seed.edge
    xs, ys = spec.x.grid(), spec.y.grid()
    q1, q2 = (xs[i0], ys[j0]), (xs[i1], ys[j1])
    return any(_segments_cross(pts[k], pts[k + 1], q1, q2) for k in range(len(pts) - 1))

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor bench`'s ``sweep`` entry: catastrophe-sweep throughput on Dask and the Dask path's cost.

The sets are Figure 4's six (``paper-g1`` and ``paper-g2`` at 700, 750 and 800 m over the
default axes) on an 11 x 8 grid (``--quick``: the two scenarios at 750 m on 5 x 4). They are
computed three ways, each timed on the wall clock, the median of 3 runs (``--quick``: 1), the
three ways taking turns (so that a change in the machine's load hits them alike), after a
warm-up sweep of one small set (paper-g2 at 750 m on 3 x 3) each:

``in_process_s``
    :func:`~moor_ros.model.catastrophe.plan.compute_set`, set after set, in this process: the
    plain loop, no Dask.
``workers``
    for 1 and 2 local workers: ``start_s`` (starting the :class:`distributed.LocalCluster` and
    its worker processes), ``sweep_s`` (the sets by
    :func:`moor_ros.tools.catastrophe_run.run_sets`, the path of `moor catastrophe`) and
    ``evaluations_per_s``: equilibria solved and classified (one eigen-analysis each) per
    second of ``sweep_s``.
``overhead``
    ``overhead_s`` = ``sweep_s`` on one worker - ``in_process_s``, and ``overhead_pct`` its share
    of ``in_process_s``: what submitting, pickling and collecting the tasks costs, start-up
    excluded (it is ``start_s``).

``identical`` says whether the three runs gave the same sets (regions, margins, boundary points,
counts; the tests check every bit). Runs in a child process with one BLAS thread, like the
workers (see :mod:`moor_ros.bench`).
"""

import contextlib
import statistics
import time

from moor_ros.bench.harness import grid_text
import numpy as np

SCENARIOS = ('paper-g1', 'paper-g2')
DEPTHS = (700.0, 750.0, 800.0)
RESOLUTION = (11, 8)  # grid nodes along x and y
QUICK_DEPTHS = (750.0,)
QUICK_RESOLUTION = (5, 4)
WORKER_COUNTS = (1, 2)
RUNS = 3
QUICK_RUNS = 1


def sweep_specs(scenarios, depths, resolution: tuple) -> list:
    """Return the planes over the default axes on a grid of ``resolution`` = (nx, ny)."""
    from moor_ros.tools.catastrophe_run import build_specs, default_axes
    return build_specs(scenarios, *default_axes(resolution), depths=tuple(depths))


def _same(a, b) -> bool:
    if (a.evaluations, a.restarts, a.fractions) != (b.evaluations, b.restarts, b.fractions):
        return False
    if len(a.curves) != len(b.curves) or not np.array_equal(a.regions(), b.regions()):
        return False
    margins = [[[p.margin for p in row] for row in r.grid] for r in (a, b)]
    return (np.array_equal(*margins, equal_nan=True)
            and all(np.array_equal(c.points, d.points) for c, d in zip(a.curves, b.curves)))


def bench_sweep(quick: bool, progress) -> dict:
    """Return the ``sweep`` entry (see the module docstring)."""
    from moor_ros.model.catastrophe.plan import compute_set
    from moor_ros.tools.catastrophe_run import run_sets
    from moor_ros.tools.sweep import sweep_client
    grid, runs = (QUICK_RESOLUTION, QUICK_RUNS) if quick else (RESOLUTION, RUNS)
    resolution = grid_text(grid)
    specs = sweep_specs(SCENARIOS, QUICK_DEPTHS if quick else DEPTHS, grid)
    warm_up = sweep_specs(SCENARIOS[1:], QUICK_DEPTHS, (3, 3))

    def in_process(planes):
        return [compute_set(spec) for spec in planes]

    def on(client):
        def sweep(planes):
            results, interrupted = run_sets(planes, client, lambda k, r: None)
            if interrupted:
                raise KeyboardInterrupt
            return results
        return sweep

    with contextlib.ExitStack() as stack:
        ways, starts = [in_process], []
        for count in WORKER_COUNTS:
            begin = time.perf_counter()
            ways.append(on(stack.enter_context(sweep_client(count))))
            starts.append(time.perf_counter() - begin)
        progress(f'sweep: {len(specs)} sets at {resolution}, {runs} run(s) each in process and '
                 f'on local clusters of {", ".join(map(str, WORKER_COUNTS))} workers')
        times = [[] for _ in ways]
        for way in ways:
            way(warm_up)
        for _ in range(runs):  # interleaved, so a change in the machine's load hits all alike
            results = []
            for k, way in enumerate(ways):
                begin = time.perf_counter()
                results.append(way(specs))
                times[k].append(time.perf_counter() - begin)
    reference = results[0]
    identical = all(_same(a, b) for other in results[1:] for a, b in zip(other, reference))
    evaluations = sum(r.evaluations for r in reference)
    walls = [statistics.median(t) for t in times]
    entries = [{'workers': count, 'start_s': start, 'sweep_s': wall,
                'evaluations_per_s': evaluations / wall}
               for count, start, wall in zip(WORKER_COUNTS, starts, walls[1:])]
    overhead = walls[1] - walls[0]
    out = {'sets': len(specs), 'resolution': resolution, 'evaluations': evaluations,
           'in_process_s': walls[0], 'in_process_per_s': evaluations / walls[0],
           'workers': entries, 'runs': runs, 'overhead_s': overhead,
           'overhead_pct': 100.0 * overhead / walls[0], 'identical': identical}
    if quick:
        out['note'] = (f'quick: sweep over {len(specs)} sets at {resolution} instead of '
                       f'{len(SCENARIOS) * len(DEPTHS)} at {grid_text(RESOLUTION)}')
    return out

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor bench`'s ``simulation`` and ``catastrophe`` (Figure 4) entries."""

import statistics
import time

from moor_ros.bench.harness import (CATASTROPHE_WORKERS, FIGURE4_DEPTHS, FIGURE4_SCENARIOS,
                                    grid_text, QUICK_RESOLUTION, QUICK_SIMULATION_S, SCENARIO,
                                    SIMULATION_PERTURBATION_Y, SIMULATION_S, TARGETS)


# --- simulation -----------------------------------------------------------------------------

def bench_simulation(quick: bool, progress) -> dict:
    """Measure the ``simulation`` entry."""
    from moor_ros.model.equilibrium import find_equilibrium
    from moor_ros.model.integrate import simulate
    from moor_ros.model.scenario import load
    from moor_ros.model.system import MooringSystem
    duration = QUICK_SIMULATION_S if quick else SIMULATION_S
    runs = 1 if quick else 3
    system = MooringSystem(load(SCENARIO))
    sc = system.scenario
    start = find_equilibrium(system).state.copy()
    start[4] += SIMULATION_PERTURBATION_Y
    progress(f'simulation: {SCENARIO}, {duration:g} s simulated, {runs} run(s) after a '
             'warm-up')
    simulate(system, start, 60.0, 1.0)  # warm-up
    walls = []
    result = None
    for _ in range(runs):
        begin = time.perf_counter()
        result = simulate(system, start, duration, 1.0)
        walls.append(time.perf_counter() - begin)
    wall = statistics.median(walls)
    out = {'real_time_factor': duration / wall, 'simulated_s': duration, 'wall_s': wall,
           'runs': runs, 'success': bool(result.success), 'steps': int(result.n_steps),
           'scenario': SCENARIO, 'drag': {'buoys': sc.buoy_drag, 'lines': sc.line_drag},
           'start': f'equilibrium, vessel.y + {SIMULATION_PERTURBATION_Y:g} m',
           'target': TARGETS['real_time_factor']}
    if quick:
        out['note'] = f'quick: {duration:g} s simulated instead of 3 h'
    return out


# --- catastrophe (Figure 4) -----------------------------------------------------------------

def bench_catastrophe(quick: bool, progress) -> dict:
    """Measure the ``catastrophe`` entry."""
    from moor_ros.tools.catastrophe_run import (build_specs, default_axes, DEFAULT_RESOLUTION,
                                                run_sets)
    from moor_ros.tools.sweep import sweep_client
    grid = QUICK_RESOLUTION if quick else DEFAULT_RESOLUTION
    resolution = grid_text(grid)
    specs = build_specs(FIGURE4_SCENARIOS, *default_axes(grid), depths=FIGURE4_DEPTHS)
    progress(f'catastrophe: {len(specs)} sets at {resolution} on {CATASTROPHE_WORKERS} '
             'workers')
    begin = time.perf_counter()

    def done(k, _result):
        progress(f'catastrophe: set {k + 1}/{len(specs)} done after '
                 f'{time.perf_counter() - begin:.1f} s')

    with sweep_client(CATASTROPHE_WORKERS) as client:
        started = time.perf_counter() - begin
        results, interrupted = run_sets(specs, client, done)
        wall = time.perf_counter() - begin
    if interrupted:
        raise KeyboardInterrupt
    out = {'figure4_s': wall, 'start_s': started, 'sets': sum(r is not None for r in results),
           'scenarios': list(FIGURE4_SCENARIOS), 'depths': list(FIGURE4_DEPTHS),
           'resolution': resolution, 'workers': CATASTROPHE_WORKERS, 'runs': 1,
           'target_s': TARGETS['figure4_s']}
    if quick:
        out['note'] = f'quick: coarse {resolution} grid instead of {grid_text(DEFAULT_RESOLUTION)}'
    return out

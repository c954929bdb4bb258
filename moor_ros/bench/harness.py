# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Hold what every `moor bench` step shares.

The cases' constants, the targets, progress lines, timing, perturbed states and stopping a child
process.
"""

import math
import os
import statistics
import subprocess
import sys
import time

SCENARIO = 'paper-g1'
SCALING_SCENARIO = 'paper-g2'
SCALING_LINES = (4, 8, 16, 32)
TWO_BUOYS = ((450.0, 6.0), (950.0, 6.0))  # (distance from fairlead [m], diameter [m])
FAIRLEAD_ELLIPSE = 0.45  # fairlead ellipse semi-axes as fractions of the hull length / beam
PERTURBATION = {'vessel_m': 3.0, 'yaw_deg': 2.0, 'buoy_m': 0.5}
SEED = 5
SIMULATION_S = 3 * 3600.0
QUICK_SIMULATION_S = 600.0
SIMULATION_PERTURBATION_Y = 5.0  # [m] the sideways start offset (as `moor demo`'s default)
FIGURE4_SCENARIOS = ('paper-g1', 'paper-g2')
FIGURE4_DEPTHS = (700.0, 750.0, 800.0)
QUICK_RESOLUTION = (5, 4)  # grid nodes along x and y
CATASTROPHE_WORKERS = 2
DEMO_DURATION_S = 120.0

TARGETS = {
    'monitor_ms': 2.0,  # monitor update <= 2 ms median
    'moorpy_ratio': 10.0,  # and >= 10x faster than MoorPy's re-equilibrate + stiffness
    'real_time_factor': 1000.0,
    'figure4_s': 60.0,
    'msgs_per_s': 20000.0,
}


def moorpy_version():
    """Return the installed MoorPy version, or None."""
    try:
        from importlib.metadata import version
        return version('moorpy')
    except Exception:  # noqa: B902 - not installed (any metadata error)
        return None


class Progress:
    """Progress lines on stderr."""

    def __init__(self, stream=sys.stderr, elapsed: float = 0.0):
        self.stream = stream
        self.started = time.monotonic() - elapsed

    def __call__(self, text: str) -> None:
        elapsed = time.monotonic() - self.started
        self.stream.write(f'moor bench [{elapsed:5.0f} s] {text}\n')
        self.stream.flush()


def grid_text(resolution) -> str:
    """Return ``NXxNY`` of a grid's ``(nx, ny)``, as the results show it."""
    return 'x'.join(str(count) for count in resolution)


def median_ms(seconds) -> float:
    """Return the median of wall times [s], in milliseconds."""
    return 1e3 * statistics.median(seconds)


def time_calls(function, inputs, warm_up: int):
    """Call ``function`` on each input; return the wall times [s] after the first ``warm_up``."""
    times = []
    results = []
    for k, item in enumerate(inputs):
        start = time.perf_counter()
        result = function(item)
        elapsed = time.perf_counter() - start
        if k >= warm_up:
            times.append(elapsed)
            results.append(result)
    return times, results


def perturbed_states(system, base, count: int, seed: int = SEED):
    """Return ``count`` states near ``base``, vessel and buoys moved at random.

    :mod:`moor_ros.bench` says by how much.
    """
    import numpy as np
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(count):
        x = np.array(base, dtype=float)
        x[3:5] += rng.uniform(-1.0, 1.0, 2) * PERTURBATION['vessel_m']
        x[5] += math.radians(rng.uniform(-1.0, 1.0) * PERTURBATION['yaw_deg'])
        for j in range(system.n_buoys):
            columns = system.buoy_columns(j)
            x[columns] += rng.uniform(-1.0, 1.0, 3) * PERTURBATION['buoy_m']
        states.append(x)
    return states


def monitor_times(system, states, warm_up):
    """Wall times of :func:`assess_near` on each state (after ``warm_up``) and how many were ok."""
    from moor_ros.ros.monitor_node import assess_near
    times, results = time_calls(lambda x: assess_near(system, x), states, warm_up)
    return times, sum(1 for r in results if r.ok), results


def stop_process(proc, timeout: float = 20.0) -> None:
    """Stop a child by PID: SIGINT, then SIGKILL after ``timeout`` [s]; reap it."""
    import signal
    if proc.poll() is not None:
        return
    try:
        os.kill(proc.pid, signal.SIGINT)
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10.0)
    except ProcessLookupError:
        pass

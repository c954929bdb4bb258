# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The benchmark harness of `moor bench`: the performance table, with MoorPy side by side.

Its modules: :mod:`.harness` (shared cases, timing, child processes), :mod:`.monitor` (monitor
update vs MoorPy, scaling), :mod:`.simulation` (simulation, Figure 4), :mod:`.sweep` (Dask
sweeps), :mod:`.recorder` and :mod:`.publisher` (recorder throughput), :mod:`.machine` (memory,
machine), :mod:`.moorpy_case` (the same mooring in MoorPy), :mod:`.run` (every step, the
BLAS-limited child) and :mod:`.table` (the readable table).

Everything is measured in one run on this machine; a number is the median over repeated runs
after warm-up runs (the counts are in the output). ``--quick`` shortens every step (for CI)
and says so next to each number it changed.

``monitor_update``
    ``ours_ms``: one live-monitor update for ``paper-g1``, i.e.
    :func:`moor_ros.ros.monitor_node.assess_near` (Newton from the live state to the
    equilibrium it is near, the 30x30 Jacobian there, its eigenvalues, the region) from a
    perturbed state: the principal equilibrium with the vessel moved by up to +-3 m in x and
    y and +-2 deg in yaw and every buoy by up to +-0.5 m in x, y and z (uniform, seeded; a new
    state for every run, so no cache inside the model answers twice). ``moorpy_ms``: MoorPy's
    ``solveEquilibrium`` from the same perturbed states plus ``getSystemStiffnessA`` on the same
    anchors, chain and buoys (:mod:`moor_ros.bench.moorpy_case`): its buoys are free and its
    fairleads are held where the perturbed vessel puts them, since MoorPy has no current load
    model for the hull -- a smaller problem (12 unknowns, no dynamics, no eigenvalues) than
    ours. Building the MoorPy system is not timed. ``null`` with the reason when MoorPy is not
    installed.
``simulation``
    ``real_time_factor``: simulated / wall seconds of a 3-hour run of ``paper-g1`` with its
    drag on (buoy sphere drag and line motion drag, as the scenario sets them) from the
    equilibrium with the vessel moved 5 m sideways, sampled every second
    (:func:`moor_ros.model.integrate.simulate`; the work of ``moor simulate``).
``catastrophe``
    ``figure4_s``: wall seconds for the six sets of Figure 4 -- ``paper-g1`` and ``paper-g2``
    at 700, 750 and 800 m over the default axes and resolution, on 2 worker processes (the
    work of ``moor catastrophe --scenario paper-g1,paper-g2 --depths 700,750,800``, without
    writing files), on a local Dask cluster of 2 worker processes whose start-up is included
    (``start_s`` says how much of it that was).
``sweep``
    sweep throughput (equilibria + eigen-analyses per second) on 1 and 2 local Dask workers and
    the overhead of the Dask path against a plain in-process loop on the same small grid
    (:mod:`moor_ros.bench.sweep`).
``recorder``
    ``msgs_per_s`` and ``lost``: ``moor_recorder`` (a process of its own) records a topic fed
    by :mod:`moor_ros.bench.publisher` (another process) over loopback DDS;
    ``lost`` = published - recorded, counted from the finished bag (distinct sequence
    numbers). See :mod:`moor_ros.bench.recorder` for the trials.
``scaling``
    the monitor update time (as ``ours_ms``) for systems generated from ``paper-g2``: its
    first line (chain, length, anchor pretension, buoy) copied N = 4, 8, 16, 32 times with
    orientation ``360 * (k + 0.5) / N`` deg and the fairlead at
    ``(0.45 L cos(theta), 0.45 B sin(theta), z)`` on an ellipse inside the hull, L the
    scenario's vessel length and B its beam, theta the orientation and z the template's
    fairlead height; and the 8-line system with two buoys per line of diameter 6 m at 450 m and
    950 m from the fairlead (the rest of each buoy as the template's). ``segments`` (lines x
    (buoys per line + 1)) and ``ms_per_segment`` show how the cost grows.
``memory``
    peak resident memory (``ru_maxrss``, MiB) of a ``moor demo --duration 120`` process run
    into a temporary directory.
``machine``
    CPU count, Python, numpy, scipy and MoorPy versions, load average at the start, UTC date,
    ``mode`` (``full`` or ``quick``).

The monitor, simulation, sweep and scaling steps run in a child process with one BLAS thread
(``OPENBLAS_NUM_THREADS=1``, as the catastrophe workers): the matrices are small, and on a
busy 2-core machine a second BLAS thread made the 100x100 and 200x200 systems' updates 30x
slower, at random. ``blas_threads`` in their entries says so.

Child processes (recorder, publisher, demo, catastrophe workers) run on loopback DDS
(:mod:`moor_ros.ros.dds`) with a random ``ROS_DOMAIN_ID`` of their own, and are stopped (by
PID) when a step ends or Ctrl-C interrupts the run.
"""

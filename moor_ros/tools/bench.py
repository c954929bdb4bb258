# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor bench`: the performance table, with MoorPy side by side (issue 5).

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
    anchors, chain and buoys (:mod:`moor_ros.tools.moorpy_case`): its buoys are free and its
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
    (:mod:`moor_ros.tools.bench_sweep`).
``recorder``
    ``msgs_per_s`` and ``lost``: ``moor_recorder`` (a process of its own) records a topic fed
    by :mod:`moor_ros.tools.bench_publisher` (another process) over loopback DDS;
    ``lost`` = published - recorded, counted from the finished bag (distinct sequence
    numbers). See :mod:`moor_ros.tools.bench_recorder` for the trials.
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

import argparse
import copy
import functools
from datetime import datetime, timezone
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

from moor_ros.ros.dds import child_environment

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
QUICK_RESOLUTION = '5x4'
CATASTROPHE_WORKERS = 2
DEMO_DURATION_S = 120.0

TARGETS = {
    'monitor_ms': 2.0,  # monitor update <= 2 ms median
    'moorpy_ratio': 10.0,  # and >= 10x faster than MoorPy's re-equilibrate + stiffness
    'real_time_factor': 1000.0,
    'figure4_s': 60.0,
    'msgs_per_s': 20000.0,
}

KEYS = ('monitor_update', 'simulation', 'catastrophe', 'sweep', 'recorder', 'scaling',
        'memory', 'machine')


def add_parser(sub):
    """Add the ``bench`` subcommand to the `moor` subparsers."""
    p = sub.add_parser(
        'bench', help='performance table (monitor update vs MoorPy, simulation, Figure 4, '
                      'recorder, scaling, memory)',
        description="Measure, on this machine, the live monitor update against MoorPy's "
                    're-equilibrate + stiffness, the simulation speed, the Figure 4 '
                    "catastrophe sets, the recorder's throughput, how the monitor scales "
                    "with system size and the demo's memory; medians after warm-up. Takes a "
                    'few minutes (--quick: about a minute).')
    p.add_argument('--json', action='store_true', help='print results as JSON')
    p.add_argument('--quick', action='store_true',
                   help='shorter runs and a coarse catastrophe grid (labelled as such)')


# --- helpers --------------------------------------------------------------------------------

class _Progress:
    """Progress lines on stderr."""

    def __init__(self, stream=sys.stderr, elapsed: float = 0.0):
        self.stream = stream
        self.started = time.monotonic() - elapsed

    def __call__(self, text: str) -> None:
        elapsed = time.monotonic() - self.started
        self.stream.write(f'moor bench [{elapsed:5.0f} s] {text}\n')
        self.stream.flush()


def _median_ms(seconds) -> float:
    return 1e3 * statistics.median(seconds)


def _time_calls(function, inputs, warm_up: int):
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
    """``count`` states near ``base``: vessel and buoys moved at random (see the docstring)."""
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


def _monitor_times(system, states, warm_up):
    """Wall times of :func:`assess_near` on each state (after ``warm_up``) and how many were ok."""
    from moor_ros.ros.monitor_node import assess_near
    times, results = _time_calls(lambda x: assess_near(system, x), states, warm_up)
    return times, sum(1 for r in results if r.ok), results


# --- monitor update vs MoorPy ---------------------------------------------------------------

def _moorpy_version():
    try:
        from importlib.metadata import version
        return version('moorpy')
    except Exception:  # noqa: B902 - not installed (any metadata error)
        return None


def _moorpy_case(doc, system, state):
    """Return the MoorPy case at ``state``: fairleads at the vessel pose, buoys where they are."""
    fair = system.fairlead_positions(state)
    attach = system.attachments(state)
    lines = []
    for i, line in enumerate(doc['lines']):
        lines.append({'name': line['name'], 'anchor': line['anchor'],
                      'fairlead': [float(c) for c in fair[i]],
                      'length_ac': line['length_ac'], 'length_sc': line['length_sc'],
                      'weight_per_length': line['weight_per_length']})
    buoys = [{'diameter': b['diameter'], 'net_buoyancy': b['net_buoyancy'],
              'position': [float(c) for c in attach[j]]} for j, b in enumerate(doc['buoys'])]
    return {'water_depth': doc['water_depth'], 'g': doc['g'], 'rho': doc['rho'],
            'lines': lines, 'buoys': buoys}


def _moorpy_times(doc, system, states, warm_up):
    """Time MoorPy solveEquilibrium + getSystemStiffnessA per state: (times [s], converged)."""
    import numpy as np

    from moor_ros.tools import moorpy_case as mc
    times = []
    converged = 0
    breakpoints = [0]
    for k, state in enumerate(states):
        with mc.moorpy_guard(breakpoints):
            ms, buoy_pts, _, _, load_scale = mc.build_moorpy(_moorpy_case(doc, system, state))
            start = time.perf_counter()
            ok = ms.solveEquilibrium(tol=mc.POSITION_TOL, maxIter=mc.MAX_ITER, no_fail=True)
            stiffness = ms.getSystemStiffnessA(DOFtype='free', rho=doc['rho'], g=doc['g'])
            elapsed = time.perf_counter() - start
        residual = max(float(np.max(np.abs(p.getForces()))) for p in buoy_pts)
        if k >= warm_up:
            times.append(elapsed)
            converged += int(bool(ok) and residual <= mc.RESIDUAL_TOL_REL * load_scale
                             and np.all(np.isfinite(stiffness)))
    return times, converged


def bench_monitor(quick: bool, progress) -> dict:
    """Return the ``monitor_update`` entry."""
    from moor_ros.model.equilibrium import find_equilibrium
    from moor_ros.model.scenario import load
    from moor_ros.model.system import MooringSystem
    from moor_ros.tools.results import equilibrium_dict
    warm_up, runs = (3, 15) if quick else (5, 40)
    system = MooringSystem(load(SCENARIO))
    eq = find_equilibrium(system)
    if not eq.converged:
        raise RuntimeError(f'{SCENARIO}: no principal equilibrium ({eq.message})')
    states = perturbed_states(system, eq.state, warm_up + runs)
    progress(f'monitor update: {SCENARIO}, {runs} perturbed states after {warm_up} warm-up')
    times, ok, results = _monitor_times(system, states, warm_up)
    out = {'ours_ms': _median_ms(times), 'moorpy_ms': None, 'ratio': None,
           'scenario': SCENARIO, 'runs': runs, 'warm_up': warm_up, 'converged': ok,
           'region': results[-1].stability.region if results[-1].ok else None,
           'perturbation': dict(PERTURBATION), 'target_ms': TARGETS['monitor_ms'],
           'target_ratio': TARGETS['moorpy_ratio']}
    version = _moorpy_version()
    if version is None:
        out['moorpy'] = 'not installed'
        return out
    from moor_ros.tools.moorpy_case import moorpy_guard
    try:
        os.environ.setdefault('MPLBACKEND', 'Agg')
        with moorpy_guard([0]):
            import moorpy  # noqa: F401 - import cost paid before timing
    except Exception as err:  # noqa: B902 - a broken install counts as not installed
        out['moorpy'] = f'not installed ({type(err).__name__}: {err})'
        return out
    m_warm, m_runs = (1, 5) if quick else (2, 15)
    progress(f'monitor update: MoorPy {version}, {m_runs} of the same states after {m_warm} '
             'warm-up')
    doc = equilibrium_dict(system, eq)
    m_times, m_ok = _moorpy_times(doc, system, states[warm_up - m_warm:warm_up + m_runs],
                                  m_warm)
    out.update({'moorpy_ms': _median_ms(m_times), 'moorpy': f'MoorPy {version}',
                'moorpy_runs': m_runs, 'moorpy_converged': m_ok})
    out['ratio'] = out['moorpy_ms'] / out['ours_ms'] if out['ours_ms'] > 0 else None
    out['moorpy_problem'] = ('buoys free, fairleads fixed at the perturbed vessel pose '
                             '(no hull load model in MoorPy), tol 1e-5 m, plus the analytic '
                             'stiffness of the free DOFs')
    return out


# --- simulation -----------------------------------------------------------------------------

def bench_simulation(quick: bool, progress) -> dict:
    """Return the ``simulation`` entry."""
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
    """Return the ``catastrophe`` entry."""
    from moor_ros.tools.catastrophe_cli import (build_specs, DEFAULT_RESOLUTION, DEFAULT_X,
                                                DEFAULT_Y, run_sets)
    from moor_ros.tools.sweep import sweep_client
    resolution = QUICK_RESOLUTION if quick else DEFAULT_RESOLUTION
    args = argparse.Namespace(resolution=resolution, x=DEFAULT_X, y=DEFAULT_Y,
                              depths=','.join(f'{d:g}' for d in FIGURE4_DEPTHS), set=[],
                              scenario=list(FIGURE4_SCENARIOS))
    specs = build_specs(args)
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
        out['note'] = f'quick: coarse {resolution} grid instead of {DEFAULT_RESOLUTION}'
    return out


# --- scaling --------------------------------------------------------------------------------

def scaled_raw(template_raw: dict, n_lines: int, buoys=None) -> dict:
    """Return a scenario of ``n_lines`` copies of the template's first line (see the docstring).

    Args:
        template_raw: The template scenario (``load_raw`` output); not modified.
        n_lines: Number of lines.
        buoys: ``((distance_from_fairlead, diameter), ...)`` per line; the template line's
            buoys when None.

    Returns:
        The new raw scenario.
    """
    raw = copy.deepcopy(template_raw)
    template = raw['lines'][0]
    length = float(raw['vessel']['length'])
    beam = float(raw['vessel']['beam'])
    z = float(template['fairlead'][2])
    if buoys is not None:
        shape = template['buoys'][0]
        template['buoys'] = [dict(shape, distance_from_fairlead=d, diameter=dia)
                             for d, dia in buoys]
        template['anchor'].pop('reference_buoys', None)
    lines = []
    for k in range(n_lines):
        theta = 360.0 * (k + 0.5) / n_lines
        line = copy.deepcopy(template)
        line['name'] = f'line{k + 1}'
        line['orientation'] = theta
        line['fairlead'] = [FAIRLEAD_ELLIPSE * length * math.cos(math.radians(theta)),
                            FAIRLEAD_ELLIPSE * beam * math.sin(math.radians(theta)), z]
        lines.append(line)
    raw['lines'] = lines
    raw['name'] = f'{template_raw.get("name", "scenario")}-{n_lines}x' \
                  f'{len(template["buoys"])}'
    return raw


def scaling_cases():
    """``(label, lines, buoys per line, raw scenario)`` of the scaling study."""
    from moor_ros.model.scenario import load_raw
    base = load_raw(SCALING_SCENARIO)
    cases = [(f'{n} lines x 1 buoy', n, 1, scaled_raw(base, n)) for n in SCALING_LINES]
    cases.append((f'8 lines x {len(TWO_BUOYS)} buoys', 8, len(TWO_BUOYS),
                  scaled_raw(base, 8, TWO_BUOYS)))
    return cases


def bench_scaling(quick: bool, progress) -> list:
    """Return the ``scaling`` entries."""
    from moor_ros.model.equilibrium import find_equilibrium
    from moor_ros.model.scenario import parse
    from moor_ros.model.system import MooringSystem
    warm_up, runs = (1, 4) if quick else (3, 15)
    out = []
    for label, n_lines, per_line, raw in scaling_cases():
        progress(f'scaling: {label}, {runs} perturbed states after {warm_up} warm-up')
        entry = {'case': label, 'lines': n_lines, 'buoys_per_line': per_line,
                 'segments': n_lines * (per_line + 1), 'ms': None, 'ms_per_segment': None}
        try:
            system = MooringSystem(parse(raw))
            entry['dimension'] = system.dimension
            eq = find_equilibrium(system)
            if not eq.converged:
                entry['error'] = f'no principal equilibrium ({eq.message})'
                out.append(entry)
                continue
            states = perturbed_states(system, eq.state, warm_up + runs)
            times, ok, _ = _monitor_times(system, states, warm_up)
            entry.update({'ms': _median_ms(times), 'runs': runs, 'converged': ok})
            entry['ms_per_segment'] = entry['ms'] / entry['segments']
        except Exception as err:  # noqa: B902 - report the case, go on with the others
            entry['error'] = f'{type(err).__name__}: {err}'
        out.append(entry)
    return out


# --- memory ---------------------------------------------------------------------------------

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


def bench_memory(quick: bool, progress) -> dict:
    """Return the ``memory`` entry: peak RSS of a `moor demo` process."""
    duration = DEMO_DURATION_S
    with tempfile.TemporaryDirectory(prefix='moor_bench_') as folder:
        bag = os.path.join(folder, 'demo_bag')
        cmd = [sys.executable, '-m', 'moor_ros.tools.cli', 'demo', '--duration',
               f'{duration:g}', '--output', bag, '--force', '--json']
        progress(f'memory: moor demo --duration {duration:g} (paper-g2, default time scale)')
        begin = time.monotonic()
        proc = subprocess.Popen(cmd, env=child_environment(), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        try:
            # wait4 reports this child's own peak RSS (RUSAGE_CHILDREN would be the largest
            # of every child this process ever waited for)
            deadline = time.monotonic() + 600.0
            while True:
                pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
                if pid:
                    break
                if time.monotonic() > deadline:
                    raise RuntimeError('moor demo did not finish in 600 s')
                time.sleep(0.1)
            proc.returncode = os.waitstatus_to_exitcode(status)
            output, errors = proc.communicate(timeout=10.0)
        finally:
            stop_process(proc)
        wall = time.monotonic() - begin
    if proc.returncode != 0:
        last = (errors or '').strip().splitlines()[-1:] or ['']
        raise RuntimeError(f'moor demo exited with {proc.returncode}: {last[0]}')
    try:
        simulated = json.loads(output).get('simulated_s')
    except ValueError:
        simulated = None
    return {'demo_peak_rss_mib': usage.ru_maxrss / 1024.0, 'demo_duration_s': duration,
            'simulated_s': simulated, 'wall_s': wall, 'scenario': 'paper-g2',
            'measured': 'ru_maxrss of the moor demo process (wait4)'}


# --- machine --------------------------------------------------------------------------------

def machine() -> dict:
    """Return the ``machine`` entry."""
    import numpy
    import scipy
    cpu = None
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as stream:
            for line in stream:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    try:
        load = [round(v, 2) for v in os.getloadavg()]
    except OSError:
        load = None
    return {'cpu_count': os.cpu_count(), 'usable_cpus': usable, 'cpu': cpu,
            'python': platform.python_version(), 'numpy': numpy.__version__,
            'scipy': scipy.__version__, 'moorpy': _moorpy_version(),
            'platform': platform.platform(), 'load_average_at_start': load,
            'date': datetime.now(timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')}


# --- the command ----------------------------------------------------------------------------

BLAS_THREADS = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')
# Steps timed in a child process whose BLAS runs one thread: its matrices are small, and on a
# busy 2-core machine a second BLAS thread stalls every call of the 100x100 and 200x200
# systems of the scaling study (seen: 16 lines 11 ms -> 340 ms, 32 lines 31 ms -> 1.1 s).
# numpy is already loaded here, and its thread count is fixed when it loads.
_CHILD_STEPS = ('monitor_update', 'simulation', 'sweep', 'scaling')


def _step_in_child(key: str, quick: bool, progress):
    """Run one step in ``python -m moor_ros.tools.bench --step KEY`` with BLAS threads = 1."""
    env = dict(os.environ)
    env.update(dict.fromkeys(BLAS_THREADS, '1'))
    cmd = [sys.executable, '-m', 'moor_ros.tools.bench', '--step', key,
           '--elapsed', f'{time.monotonic() - progress.started:.3f}']
    proc = subprocess.Popen(cmd + (['--quick'] if quick else []), stdout=subprocess.PIPE,
                            text=True, env=env)  # its progress goes straight to our stderr
    try:
        output, _ = proc.communicate(timeout=1800.0)
    finally:
        stop_process(proc)
    if proc.returncode != 0:
        raise RuntimeError(f'the {key} step exited with {proc.returncode}')
    result = json.loads(output)
    if isinstance(result, dict) and set(result) == {'error'}:
        raise RuntimeError(result['error'])
    for entry in (result if isinstance(result, list) else [result]):
        entry['blas_threads'] = 1
    return result


def run_bench(quick: bool, progress) -> dict:
    """Run every step; returns the document of ``moor bench --json``."""
    from moor_ros.tools.bench_recorder import bench_recorder
    doc = {'machine': dict(machine(), mode='quick' if quick else 'full')}
    steps = (('monitor_update', bench_monitor), ('simulation', bench_simulation),
             ('catastrophe', bench_catastrophe), ('sweep', None), ('recorder', bench_recorder),
             ('scaling', bench_scaling), ('memory', bench_memory))
    for key, step in steps:
        if key in _CHILD_STEPS:
            step = functools.partial(_step_in_child, key)
        try:
            doc[key] = step(quick, progress)
        except (KeyboardInterrupt, SystemExit):
            raise
        except Exception as err:  # noqa: B902 - one failed step must not hide the others
            progress(f'{key}: failed: {type(err).__name__}: {err}')
            doc[key] = {'error': f'{type(err).__name__}: {" ".join(str(err).split())}'}
    return {key: doc[key] for key in KEYS}


def _fmt(value, spec='.3g', none='-'):
    if value is None:
        return none
    return format(value, spec)


def bench_text(doc: dict) -> str:
    """Return the readable table."""
    m = doc['machine']
    rows = [('measure', 'ours', 'MoorPy', 'ratio', 'target')]
    mon = doc['monitor_update']
    if 'error' in mon:
        rows.append(('monitor update [ms]', 'error', '-', '-', mon['error']))
    else:
        moorpy = _fmt(mon['moorpy_ms'], '.2f') if mon['moorpy_ms'] is not None else \
            mon.get('moorpy', 'not installed')
        rows.append((f'monitor update, {mon["scenario"]} [ms, median]',
                     _fmt(mon['ours_ms'], '.2f'), moorpy,
                     f'{mon["ratio"]:.1f}x' if mon['ratio'] else '-',
                     f'<= {mon["target_ms"]:g} ms, >= {mon["target_ratio"]:g}x MoorPy'))
    sim = doc['simulation']
    if 'error' in sim:
        rows.append(('simulation', 'error', '-', '-', sim['error']))
    else:
        rows.append((f'simulation, {sim["simulated_s"] / 3600:.3g} h with drag '
                     '[x real time]', _fmt(sim['real_time_factor'], '.0f'), '-', '-',
                     f'>= {sim["target"]:g}x'))
    cat = doc['catastrophe']
    if 'error' in cat:
        rows.append(('Figure 4', 'error', '-', '-', cat['error']))
    else:
        rows.append((f'Figure 4, {cat["sets"]} sets at {cat["resolution"]} [s]',
                     _fmt(cat['figure4_s'], '.1f'), '-', '-',
                     f'<= {cat["target_s"]:g} s ({cat["workers"]} workers)'))
    rows += _sweep_rows(doc['sweep'])
    rec = doc['recorder']
    if 'error' in rec:
        rows.append(('recorder', 'error', '-', '-', rec['error']))
    else:
        rows.append((f'recorder [msg/s recorded, lost] over {rec["duration_s"]:g} s',
                     f'{rec["msgs_per_s"]:.0f}, {rec["lost"]} lost', '-', '-',
                     f'>= {rec["target_msgs_per_s"]:,.0f} msg/s, 0 lost'))
    mem = doc['memory']
    if 'error' in mem:
        rows.append(('demo peak RSS', 'error', '-', '-', mem['error']))
    else:
        rows.append((f'moor demo peak RSS, {mem["demo_duration_s"]:g} s [MiB]',
                     _fmt(mem['demo_peak_rss_mib'], '.0f'), '-', '-', '-'))
    widths = [max(len(str(r[i])) for r in rows) for i in range(4)]
    lines = [f'moor bench{" --quick" if m.get("mode") == "quick" else ""}: {m["date"]}, '
             f'{m["cpu_count"]} CPUs ({m["cpu"] or "?"}), Python {m["python"]}, '
             f'numpy {m["numpy"]}, load average at start {m["load_average_at_start"]}', '']
    for r in rows:
        lines.append(f'{r[0]:<{widths[0]}}  {r[1]:>{widths[1]}}  {r[2]:>{widths[2]}}  '
                     f'{r[3]:>{widths[3]}}  {r[4]}')
    lines += ['', 'scaling (monitor update, systems generated from paper-g2):',
              f'{"case":<20} {"segments":>8} {"dim":>5} {"ms":>8} {"ms/segment":>10}']
    for s in doc['scaling']:
        lines.append(f'{s["case"]:<20} {s["segments"]:>8} {s.get("dimension", "-"):>5} '
                     f'{_fmt(s["ms"], ".2f"):>8} {_fmt(s["ms_per_segment"], ".3f"):>10}'
                     + (f'  {s["error"]}' if 'error' in s else ''))
    lines.append('target: cost no worse than linear in the segments up to 32 lines')
    notes = [d['note'] for d in (sim, cat, doc['sweep'], rec)
             if isinstance(d, dict) and d.get('note')]
    if 'measured' in rec:
        notes.append(f'recorder: {rec["measured"]}')
    if mon.get('blas_threads') == 1:
        notes.append('monitor update, simulation and scaling timed in a child process with '
                     'one BLAS thread (moor_ros/tools/bench.py says why)')
    if mon.get('moorpy_problem'):
        notes.append(f'MoorPy: {mon["moorpy_problem"]}')
    if notes:
        lines += [''] + [f'note: {n}' for n in notes]
    return '\n'.join(lines)


def _sweep_rows(sweep) -> list:
    if 'error' in sweep:
        return [('sweep', 'error', '-', '-', sweep['error'])]
    rates = ', '.join(f'{r["evaluations_per_s"]:.0f} ({r["workers"]} w)'
                      for r in sweep['workers'])
    starts = ', '.join(f'{r["start_s"]:.1f} s ({r["workers"]} w)' for r in sweep['workers'])
    same = 'identical results' if sweep['identical'] else 'RESULTS DIFFER'
    return [(f'sweep, {sweep["sets"]} sets at {sweep["resolution"]} [equilibria + '
             f'eigen-analyses / s]', rates, '-', '-',
             f'in process {sweep["in_process_per_s"]:.0f}; {same}'),
            ('Dask path vs in-process loop, 1 worker [s]',
             f'{sweep["overhead_s"]:+.2f} ({sweep["overhead_pct"]:+.0f} %)', '-', '-',
             f'cluster start-up {starts}')]


def cmd_bench(args) -> int:
    """Run `moor bench`; returns the exit status."""
    doc = run_bench(args.quick, _Progress())
    print(json.dumps(doc, indent=2) if args.json else bench_text(doc))
    failed = [key for key in KEYS if isinstance(doc[key], dict) and 'error' in doc[key]]
    if failed:
        print(f'moor bench: failed steps: {", ".join(failed)}', file=sys.stderr)
        return 1
    return 0


def _child_main(argv=None) -> int:
    """``python -m moor_ros.tools.bench --step KEY [--quick]``: one step, JSON on stdout."""
    parser = argparse.ArgumentParser(prog='moor_ros.tools.bench')
    parser.add_argument('--step', required=True, choices=_CHILD_STEPS)
    parser.add_argument('--quick', action='store_true')
    parser.add_argument('--elapsed', type=float, default=0.0)
    args = parser.parse_args(argv)
    from moor_ros.tools.bench_sweep import bench_sweep
    step = {'monitor_update': bench_monitor, 'simulation': bench_simulation,
            'sweep': bench_sweep, 'scaling': bench_scaling}[args.step]
    try:
        result = step(args.quick, _Progress(elapsed=args.elapsed))
    except KeyboardInterrupt:
        return 130
    except Exception as err:  # noqa: B902 - reported by the parent as the step's error
        result = {'error': f'{type(err).__name__}: {" ".join(str(err).split())}'}
    print(json.dumps(result))
    return 0


if __name__ == '__main__':
    sys.exit(_child_main())

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor bench`'s ``monitor_update`` entry (against MoorPy) and its ``scaling`` entries."""

import copy
import math
import os
import time

from moor_ros.bench.harness import (FAIRLEAD_ELLIPSE, median_ms, monitor_times, moorpy_version,
                                    PERTURBATION, perturbed_states, SCALING_LINES,
                                    SCALING_SCENARIO, SCENARIO, TARGETS, TWO_BUOYS)


# --- monitor update vs MoorPy ---------------------------------------------------------------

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

    from moor_ros.bench import moorpy_case as mc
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
    """Measure the ``monitor_update`` entry."""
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
    times, ok, results = monitor_times(system, states, warm_up)
    out = {'ours_ms': median_ms(times), 'moorpy_ms': None, 'ratio': None,
           'scenario': SCENARIO, 'runs': runs, 'warm_up': warm_up, 'converged': ok,
           'region': results[-1].stability.region if results[-1].ok else None,
           'perturbation': dict(PERTURBATION), 'target_ms': TARGETS['monitor_ms'],
           'target_ratio': TARGETS['moorpy_ratio']}
    version = moorpy_version()
    if version is None:
        out['moorpy'] = 'not installed'
        return out
    from moor_ros.bench.moorpy_case import moorpy_guard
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
    out.update({'moorpy_ms': median_ms(m_times), 'moorpy': f'MoorPy {version}',
                'moorpy_runs': m_runs, 'moorpy_converged': m_ok})
    out['ratio'] = out['moorpy_ms'] / out['ours_ms'] if out['ours_ms'] > 0 else None
    out['moorpy_problem'] = ('buoys free, fairleads fixed at the perturbed vessel pose '
                             '(no hull load model in MoorPy), tol 1e-5 m, plus the analytic '
                             'stiffness of the free DOFs')
    return out


# --- scaling --------------------------------------------------------------------------------

def scaled_raw(template_raw: dict, n_lines: int, buoys=None) -> dict:
    """Return a scenario of ``n_lines`` copies of the template's first line.

    See :mod:`moor_ros.bench`.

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
    """Measure the ``scaling`` entries."""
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
            times, ok, _ = monitor_times(system, states, warm_up)
            entry.update({'ms': median_ms(times), 'runs': runs, 'converged': ok})
            entry['ms_per_segment'] = entry['ms'] / entry['segments']
        except Exception as err:  # noqa: B902 - report the case, go on with the others
            entry['error'] = f'{type(err).__name__}: {err}'
        out.append(entry)
    return out

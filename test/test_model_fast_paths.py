# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The fast model paths agree with the straightforward reference implementation.

`reference_model` (beside the tests) keeps the model as it was before the fast paths: one
numpy object per segment, the line-drag shape partials by central differences of the whole
system. Here both are
evaluated on the same states and compared within explicit tolerances. Physics and behaviour
only: nothing here measures time.
"""

import copy
from dataclasses import replace
import math
import random

from moor_ros.model import equilibrium, integrate, scenario
from moor_ros.model.errors import LineSolveError
from moor_ros.model.lines.catenary import solve_segment
from moor_ros.model.lines.drag.morison import segment_drag, segments_drag
from moor_ros.model.lines.line import Chain
from moor_ros.model.system import MooringSystem
import numpy as np
import pytest
from reference_model import ReferenceSystem, solve_segment_reference, stiffness_reference

pytestmark = pytest.mark.model

DEPTH = 750.0
W = 1563.0

# Segment solutions: same regime and iterations; H, V, grounded length to 1e-12 relative (the
# same iterations, only the 2x2/3x3 inverses are written out instead of LAPACK); partials and
# stiffness to 1e-11 of their largest entry.
VALUE_RTOL = 1e-12
MATRIX_RTOL = 1e-11
# System: forces [N] to 1e-9 N (rounding of sums of 1e5-1e6 N terms), the Jacobian row by row
# to 1e-9 of the row's largest entry (the analytic heading column of the line drag at rest
# differs from the reference's central differences by their O(step^2) error, ~1e-10).
FORCE_ATOL = 1e-9
JACOBIAN_ROW_RTOL = 1e-9


def _random_segments(count, seed):
    rng = random.Random(seed)
    for _ in range(count):
        length = rng.uniform(50.0, 2000.0)
        p_a = (0.0, 0.0, rng.choice([-DEPTH, rng.uniform(-DEPTH, 0.0)]))
        p_b = (rng.uniform(0.0, 2000.0), rng.uniform(-100.0, 100.0),
               rng.choice([0.0, rng.uniform(-DEPTH, 0.0), -DEPTH]))
        ea = rng.choice([math.inf, math.inf, 7.1e8, 1e6])
        yield p_a, p_b, length, ea


def _close(a, b, rtol):
    return abs(a - b) <= rtol * max(abs(b), 1.0)


def test_segment_kernel_matches_the_reference_in_every_regime():
    regimes = set()
    for p_a, p_b, length, ea in _random_segments(3000, 11):
        try:
            ref = solve_segment_reference(p_a, p_b, length, W, -DEPTH, ea)
        except LineSolveError as err:
            with pytest.raises(LineSolveError) as fast_err:
                solve_segment(p_a, p_b, length, W, -DEPTH, ea)
            assert str(fast_err.value) == str(err)
            continue
        fast = solve_segment(p_a, p_b, length, W, -DEPTH, ea)
        regimes.add((ref.regime, math.isinf(ea)))
        assert fast.regime == ref.regime and fast.iterations == ref.iterations
        assert fast.direction == pytest.approx(ref.direction, rel=1e-15, abs=1e-15)
        for name in ('horizontal_tension', 'vertical_a', 'vertical_b', 'grounded_length',
                     'span'):
            assert _close(getattr(fast, name), getattr(ref, name), VALUE_RTOL), name
        scale = max(np.abs(ref.partials).max(), 1e-300)
        assert np.abs(fast.partials - ref.partials).max() <= MATRIX_RTOL * scale
        k_ref = stiffness_reference(ref)
        assert np.abs(fast.stiffness() - k_ref).max() <= MATRIX_RTOL * max(
            np.abs(k_ref).max(), 1e-300)
    # every regime, rigid and elastic, was exercised
    assert regimes == {(r, rigid) for r in ('free', 'seabed', 'slack') for rigid in (True, False)}


def test_batched_line_drag_matches_the_per_segment_drag():
    rng = np.random.default_rng(5)
    chain = Chain(W, math.inf, 0.084, 2.6, 1.4)
    current = np.array([-1.0289, 0.0, 0.0])
    cases, inputs = [], []
    for p_a, p_b, length, _ in _random_segments(60, 12):
        try:
            seg = solve_segment(p_a, p_b, length, W, -DEPTH)
        except LineSolveError:
            continue
        v_a, v_b = rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3
        cases.append((seg, length, v_a, v_b))
        inputs.append((seg.regime == 'free', seg.horizontal_tension, seg.vertical_a,
                       seg.vertical_b, seg.direction[0], seg.direction[1], length, W,
                       0.5 * 1025.0 * 2.6 * 0.084, 0.5 * 1025.0 * 1.4 * 0.084,
                       tuple(v_a), tuple(v_b)))
    assert len({c[0].regime for c in cases}) == 3
    for mode in ('motion', 'current'):
        f_a, f_b, dd = segments_drag(inputs, current, mode == 'motion')
        for k, (seg, length, v_a, v_b) in enumerate(cases):
            ra, rb, rd = segment_drag(seg, length, chain, 1025.0, current, v_a, v_b, mode)
            scale = max(np.abs(ra).max(), np.abs(rb).max(), 1e-12)
            assert np.abs(f_a[k] - ra).max() <= 1e-12 * scale
            assert np.abs(f_b[k] - rb).max() <= 1e-12 * scale
            for block, ref in ((dd[k, 0], rd[0][0]), (dd[k, 1], rd[0][1]), (dd[k, 2], rd[1][1])):
                assert np.abs(block - ref).max() <= 1e-12 * max(np.abs(ref).max(), 1e-12)


def _elastic(name):
    raw = scenario.load_raw(name)
    for chain in raw['chains'].values():
        chain['axial_stiffness'] = 7.1e8
    return scenario.parse(raw)


def _many_lines(count):
    """paper-g1 with its four lines repeated ``count / 4`` times, fanned out slightly."""
    raw = scenario.load_raw('paper-g1')
    lines = []
    for k in range(count):
        spec = copy.deepcopy(raw['lines'][k % 4])
        spec['name'] = f'line{k + 1}'
        spec['orientation'] = float(spec['orientation']) + 2.0 * (k // 4) * (-1) ** k
        lines.append(spec)
    raw['lines'] = lines
    return scenario.parse(raw)


def _buoys_per_line(name, buoys):
    """Return the scenario with the same ``buoys`` on every line.

    ``buoys`` = ((distance from fairlead, diameter), ...); None: no buoy on the first two lines.
    """
    raw = scenario.load_raw(name)
    for k, line in enumerate(raw['lines']):
        if buoys is None and k >= 2:
            continue
        shape = line['buoys'][0]
        line['buoys'] = [dict(shape, distance_from_fairlead=d, diameter=dia)
                         for d, dia in (buoys or ())]
        line['anchor'].pop('reference_buoys', None)
    return scenario.parse(raw)


SYSTEMS = {
    'g2-two-buoys': lambda: _buoys_per_line('paper-g2', ((450.0, 6.0), (950.0, 6.0))),
    'g2-two-buoys-current': lambda: replace(
        _buoys_per_line('paper-g2', ((450.0, 6.0), (950.0, 6.0))), line_drag='current'),
    'g1-plain-lines': lambda: _buoys_per_line('paper-g1', None),
    'g1-motion': lambda: scenario.load('paper-g1'),
    'g1-current': lambda: replace(scenario.load('paper-g1'), line_drag='current'),
    'g1-off': lambda: replace(scenario.load('paper-g1'), line_drag='off'),
    'g2-motion': lambda: scenario.load('paper-g2'),
    'g2-current': lambda: replace(scenario.load('paper-g2'), line_drag='current'),
    'g1-elastic': lambda: _elastic('paper-g1'),
    'g1-8-lines': lambda: _many_lines(8),
}


def _states(ms, eq):
    rng = np.random.default_rng(3)
    small = np.tile([0.05, 0.05, 1e-4, 2.0, 2.0, 0.01], ms.dimension // 6)
    large = np.tile([0.5, 0.5, 1e-3, 30.0, 30.0, 0.08], ms.dimension // 6)
    moved = eq.copy()
    moved[3:6] += (2.0, 1.0, 0.01)
    return ([eq, moved] + [eq + rng.normal(size=eq.size) * small for _ in range(2)]
            + [eq + rng.normal(size=eq.size) * large])


def _force_scale(ms):
    return np.array([ms.mass_surge, ms.mass_sway, ms.inertia / 100.0, 1.0, 1.0, 1.0]
                    + [v for m in ms.buoy_mass for v in (m, m, m, 1.0, 1.0, 1.0)])


@pytest.mark.parametrize('name', sorted(SYSTEMS))
def test_system_rates_and_jacobians_match_the_reference(name):
    sc = SYSTEMS[name]()
    fast, ref = MooringSystem(sc), ReferenceSystem(sc)
    eq = equilibrium.find_equilibrium(ref)
    assert eq.converged
    scale = _force_scale(fast)
    for x in _states(fast, eq.state):
        for static in (False, True):
            try:
                want = ref.evaluate(x, static=static)
            except LineSolveError:
                with pytest.raises(LineSolveError):
                    fast.evaluate(x, static=static)
                continue
            for _ in range(2):  # the second time from the caches
                got = fast.evaluate(x, static=static)
                assert np.abs((got.rates - want.rates) * scale).max() <= FORCE_ATOL
                rows = np.abs(want.jacobian).max(axis=1)
                assert np.all(np.abs(got.jacobian - want.jacobian).max(axis=1)
                              <= JACOBIAN_ROW_RTOL * rows + 1e-300)
                assert np.array_equal(got.fairleads, want.fairleads)
            for a, b in zip(got.lines, want.lines):
                assert np.array_equal(a.nodes, b.nodes)
                for sa, sb in zip(a.segments, b.segments):
                    assert sa.regime == sb.regime
                    assert _close(sa.horizontal_tension, sb.horizontal_tension, VALUE_RTOL)
            assert np.array_equal(fast.rates(x), fast.evaluate(x, jacobian=False).rates)


def test_results_returned_from_the_caches_are_copies():
    ms = MooringSystem(scenario.load('paper-g1'))
    eq = equilibrium.find_equilibrium(ms)
    first = ms.evaluate(eq.state)
    keep_f, keep_j = first.rates.copy(), first.jacobian.copy()
    first.rates[:] = np.nan
    first.jacobian[:] = np.nan
    again = ms.evaluate(eq.state)
    assert np.array_equal(again.rates, keep_f) and np.array_equal(again.jacobian, keep_j)


@pytest.mark.parametrize('name', ['paper-g1', 'paper-g2'])
def test_equilibrium_and_stability_match_the_reference(name):
    sc = scenario.load(name)
    fast, ref = MooringSystem(sc), ReferenceSystem(sc)
    a, b = equilibrium.find_equilibrium(fast), equilibrium.find_equilibrium(ref)
    assert a.converged and b.converged and a.iterations == b.iterations
    assert np.abs(a.state - b.state).max() <= 1e-9 * np.abs(b.state).max()
    assert a.stability.region == b.stability.region
    ea, eb = a.stability.eigenvalues, b.stability.eigenvalues
    assert np.abs(ea - eb).max() <= 1e-9 * np.abs(eb).max()
    # Newton from a perturbed state, as the live monitor does
    start = b.state.copy()
    start[3:6] += (2.0, 1.0, 0.01)
    na, nb = equilibrium.newton(fast, start), equilibrium.newton(ref, start)
    assert na.iterations == nb.iterations
    assert np.abs(na.state - nb.state).max() <= 1e-9 * np.abs(nb.state).max()


def test_simulation_matches_the_reference():
    sc = scenario.load('paper-g1')
    fast, ref = MooringSystem(sc), ReferenceSystem(sc)
    eq = equilibrium.find_equilibrium(ref)
    x = eq.state.copy()
    x[3:6] += (2.0, 1.0, 0.01)
    a = integrate.simulate(fast, x, 120.0, output_interval=10.0)
    b = integrate.simulate(ref, x, 120.0, output_interval=10.0)
    assert a.success and b.success
    assert (a.n_steps, a.n_rhs, a.n_jac) == (b.n_steps, b.n_rhs, b.n_jac)
    scale = np.abs(b.states).max(axis=0) + np.tile([1e-3, 1e-3, 1e-6, 1.0, 1.0, 1e-3],
                                                   fast.dimension // 6)
    assert np.all(np.abs(a.states - b.states) <= 1e-8 * scale)


def test_line_solutions_match_the_reference():
    from moor_ros.model.lines.line import solve_line
    from reference_model import _node_stiffness, solve_line_reference
    for name in ('paper-g1', 'paper-g2'):
        ms = MooringSystem(_elastic(name)) if name == 'paper-g2' else MooringSystem(
            scenario.load(name))
        eq = equilibrium.find_equilibrium(ms)
        for x in _states(ms, eq.state)[:4]:
            att, fair = ms.attachments(x), ms.fairlead_positions(x)
            for i, line in enumerate(ms.lines):
                mine = att[ms.buoy_start[i]:ms.buoy_start[i] + len(line.buoys)]
                a = solve_line(line, mine, fair[i], ms.seabed_z)
                b = solve_line_reference(line, mine, fair[i], ms.seabed_z)
                forces = b.node_forces()
                assert np.abs(a.node_forces() - forces).max() <= 1e-12 * np.abs(forces).max()
                k = _node_stiffness(b)
                assert np.abs(a.node_stiffness() - k).max() <= MATRIX_RTOL * np.abs(k).max()

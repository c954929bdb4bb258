# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Catenary segment: the regimes of docs/model.md §2, their continuity, analytic stiffness."""

import math

from moor_ros.model.errors import LineSolveError
from moor_ros.model.lines.catenary import solve_segment
import numpy as np
import pytest
from scipy.integrate import quad

pytestmark = pytest.mark.model

W = 1563.0  # [N/m] the paper's chain
DEPTH = 750.0
EA = 7.1e8  # [N] the chain's axial stiffness (docs/model.md §8)


def reconstruct(sol, p_a, length, weight, ea=math.inf):
    """Integrate the segment shape from end a along its arc; returns end b (x, y, z)."""
    h = sol.horizontal_tension
    ex, ey = sol.direction
    c = 0.0 if math.isinf(ea) else 1.0 / ea

    def vertical(s):
        if sol.regime == 'free':
            return sol.vertical_a + weight * s
        s_a = -sol.vertical_a / weight
        s_b = sol.vertical_b / weight
        if s <= s_a:
            return -weight * (s_a - s)
        if s >= length - s_b:
            return weight * (s - (length - s_b))
        return 0.0

    def dx(s):
        v = vertical(s)
        t = math.hypot(h, v)
        return (h / t if t > 0 else 0.0) + h * c

    def dz(s):
        v = vertical(s)
        t = math.hypot(h, v)
        return (v / t if t > 0 else 0.0) + v * c

    points = None
    if sol.regime != 'free':
        points = [-sol.vertical_a / weight, length - sol.vertical_b / weight]
    x = quad(dx, 0.0, length, points=points, epsabs=1e-10, limit=200)[0]
    z = quad(dz, 0.0, length, points=points, epsabs=1e-10, limit=200)[0]
    return np.array([p_a[0] + x * ex, p_a[1] + x * ey, p_a[2] + z])


CASES = [
    # name, a, b, length, EA
    ('touchdown', (0.0, 0.0, -DEPTH), (300.0, 20.0, -150.0), 800.0, math.inf),
    ('uplift', (0.0, 0.0, -DEPTH), (530.0, 0.0, -200.0), 800.0, math.inf),
    ('sag', (0.0, 0.0, -100.0), (650.0, 0.0, 0.0), 700.0, math.inf),
    ('monotone', (0.0, 0.0, -400.0), (300.0, 10.0, 0.0), 520.0, math.inf),
    ('sc-on-seabed', (0.0, 0.0, -700.0), (560.0, 0.0, -650.0), 650.0, math.inf),
    ('touchdown-elastic', (0.0, 0.0, -DEPTH), (300.0, 20.0, -150.0), 800.0, EA),
    ('uplift-elastic', (0.0, 0.0, -DEPTH), (530.0, 0.0, -200.0), 800.0, EA),
    ('sag-elastic', (0.0, 0.0, -100.0), (650.0, 0.0, 0.0), 700.0, EA),
    ('sc-on-seabed-elastic', (0.0, 0.0, -700.0), (560.0, 0.0, -650.0), 650.0, EA),
    ('stretched-elastic', (0.0, 0.0, -DEPTH), (800.0, 0.0, -300.0), 900.0, 2e7),
]
EXPECTED_REGIME = {'touchdown': 'seabed', 'uplift': 'free', 'sag': 'free', 'monotone': 'free',
                   'sc-on-seabed': 'seabed'}


@pytest.mark.parametrize('name,p_a,p_b,length,ea', CASES, ids=[c[0] for c in CASES])
def test_solution_satisfies_catenary_geometry(name, p_a, p_b, length, ea):
    sol = solve_segment(p_a, p_b, length, W, -DEPTH, ea)
    expected = EXPECTED_REGIME.get(name.replace('-elastic', ''))
    if expected:
        assert sol.regime == expected
    end = reconstruct(sol, p_a, length, W, ea)
    np.testing.assert_allclose(end, p_b, atol=1e-5)
    # vertical balance of the whole segment: supports carry the suspended weight
    suspended = length - sol.grounded_length
    assert sol.vertical_b - max(sol.vertical_a, 0.0) - min(sol.vertical_a, 0.0) == \
        pytest.approx(W * suspended if sol.regime != 'free' else W * length, rel=1e-9)


def test_regime_features():
    sag = solve_segment(*CASES[2][1:4], W, -DEPTH)
    assert sag.vertical_a < 0.0 < sag.vertical_b  # a sag point inside the span
    mono = solve_segment(*CASES[3][1:4], W, -DEPTH)
    assert mono.vertical_a > 0.0  # rises monotonically from a
    uplift = solve_segment(*CASES[1][1:4], W, -DEPTH)
    assert uplift.vertical_a > 0.0 and uplift.grounded_length == 0.0
    down = solve_segment(*CASES[0][1:4], W, -DEPTH)
    assert down.vertical_a == 0.0 and down.grounded_length > 0.0
    on_bed = solve_segment(*CASES[4][1:4], W, -DEPTH)
    assert on_bed.grounded_length > 0.0 and on_bed.vertical_a < 0.0 < on_bed.vertical_b


def test_tension_grows_with_height_along_line():
    # T = H + w z along a catenary measured from the vertex (inextensible identity)
    sol = solve_segment((0.0, 0.0, -DEPTH), (450.0, 0.0, -150.0), 800.0, W, -DEPTH)
    assert sol.tension_b - sol.horizontal_tension == pytest.approx(W * 600.0, rel=1e-9)


def _forces(p_a, p_b, length, ea):
    sol = solve_segment(p_a, p_b, length, W, -DEPTH, ea)
    return np.concatenate((sol.force_a, sol.force_b))


@pytest.mark.parametrize('name,p_a,p_b,length,ea', CASES, ids=[c[0] for c in CASES])
def test_stiffness_matches_finite_differences(name, p_a, p_b, length, ea):
    sol = solve_segment(p_a, p_b, length, W, -DEPTH, ea)
    k = sol.stiffness()
    x0 = np.array(p_a + p_b, dtype=float)
    fd = np.zeros((6, 6))
    step = 1e-3
    for j in range(6):
        if j == 2 and p_a[2] <= -DEPTH:
            continue  # an anchor on the seabed is pinned: no vertical derivative
        xp, xm = x0.copy(), x0.copy()
        xp[j] += step
        xm[j] -= step
        fd[:, j] = (_forces(xp[:3], xp[3:], length, ea)
                    - _forces(xm[:3], xm[3:], length, ea)) / (2 * step)
    if p_a[2] <= -DEPTH:
        k[:, 2] = 0.0
    scale = np.abs(fd).max()
    assert np.abs(k - fd).max() <= 1e-6 * scale


def _sweep(p_a, z_b, length, spans, ea=math.inf):
    return [solve_segment(p_a, (x, 0.0, z_b), length, W, -DEPTH, ea) for x in spans]


def _assert_continuous_at(before, after, rel=1e-4):
    fa = np.concatenate((before.force_a, before.force_b))
    fb = np.concatenate((after.force_a, after.force_b))
    assert np.abs(fa - fb).max() <= rel * np.abs(fa).max() + 1e-6


@pytest.mark.parametrize('ea', [math.inf, EA], ids=['inextensible', 'elastic'])
def test_continuity_slack_to_touchdown(ea):
    # slack ends where the span equals the grounded length with H = 0: L - h
    p_a, z_b, length = (0.0, 0.0, -DEPTH), -300.0, 800.0
    limit = solve_segment(p_a, (0.0, 0.0, z_b), length, W, -DEPTH, ea).grounded_length
    before, after = _sweep(p_a, z_b, length, [limit - 1e-7, limit + 1e-7], ea)
    assert (before.regime, after.regime) == ('slack', 'seabed')
    _assert_continuous_at(before, after, rel=1e-3)
    assert before.horizontal_tension == 0.0
    assert before.vertical_b == pytest.approx(W * (z_b + DEPTH), rel=1e-3)


@pytest.mark.parametrize('ea', [math.inf, EA], ids=['inextensible', 'elastic'])
def test_continuity_touchdown_to_uplift(ea):
    p_a, z_b, length = (0.0, 0.0, -DEPTH), -200.0, 800.0
    spans = np.linspace(400.0, 580.0, 1801)
    sols = _sweep(p_a, z_b, length, spans, ea)
    regimes = [s.regime for s in sols]
    k = regimes.index('free')
    assert k > 0 and set(regimes[:k]) == {'seabed'} and set(regimes[k:]) == {'free'}
    _assert_continuous_at(sols[k - 1], sols[k], rel=2e-3)
    assert abs(sols[k].vertical_a) < 2e-3 * sols[k].vertical_b


@pytest.mark.parametrize('ea', [math.inf, EA], ids=['inextensible', 'elastic'])
def test_continuity_suspended_segment_touching_seabed(ea):
    p_a, z_b, length = (0.0, 0.0, -600.0), -550.0, 650.0
    spans = np.linspace(290.0, 560.0, 2701)
    sols = _sweep(p_a, z_b, length, spans, ea)
    regimes = [s.regime for s in sols]
    k = regimes.index('free')
    assert regimes[0] == 'slack' and 'seabed' in regimes[:k] and set(regimes[k:]) == {'free'}
    _assert_continuous_at(sols[k - 1], sols[k], rel=1e-3)
    j = regimes.index('seabed')
    _assert_continuous_at(sols[j - 1], sols[j], rel=1e-3)


def test_no_nan_over_a_dense_sweep_and_taut_is_an_error():
    p_a, z_b, length = (0.0, 0.0, -DEPTH), -100.0, 800.0
    chord_limit = math.sqrt(length ** 2 - (DEPTH - 100.0) ** 2)
    for x in np.linspace(0.0, chord_limit * (1 - 1e-9), 3001):
        sol = solve_segment(p_a, (x, 0.0, z_b), length, W, -DEPTH)
        values = [sol.horizontal_tension, sol.vertical_a, sol.vertical_b]
        assert all(math.isfinite(v) for v in values)
        assert np.all(np.isfinite(sol.stiffness()))
    with pytest.raises(LineSolveError, match='taut'):
        solve_segment(p_a, (chord_limit * 1.001, 0.0, z_b), length, W, -DEPTH)


def test_elastic_tends_to_inextensible():
    p_a, p_b, length = CASES[1][1:4]
    rigid = solve_segment(p_a, p_b, length, W, -DEPTH)
    soft = solve_segment(p_a, p_b, length, W, -DEPTH, 1e14)
    assert soft.horizontal_tension == pytest.approx(rigid.horizontal_tension, rel=1e-6)
    stretched = solve_segment(p_a, p_b, length, W, -DEPTH, EA)
    assert stretched.horizontal_tension < rigid.horizontal_tension  # stretch relaxes the line


def test_non_finite_end_is_an_error():
    with pytest.raises(LineSolveError, match='not finite'):
        solve_segment((0.0, 0.0, -DEPTH), (float('nan'), 0.0, 0.0), 800.0, W, -DEPTH)

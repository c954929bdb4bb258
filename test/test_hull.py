# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Tests of the manoeuvring hull model: cross-flow integrals, forces, Jacobian, signs."""

import dataclasses
import itertools
import math
import re

from moor_ros.model.hull.all_angle import AllAngleHull
from moor_ros.model.hull.all_angle import cross_flow_integrals
from moor_ros.model.hull.all_angle import HullCoefficients
import numpy as np
import pytest
from scipy import integrate

pytestmark = pytest.mark.model

# The tanker of this project.
TANKER = HullCoefficients(
    rho=1025.0, length=259.4, draft=16.15, x0=-0.030, xvr=0.02, yv=-0.350, yr=0.080,
    nv=-0.126, nr=-0.052, cross_flow_drag=0.62)
HULL = AllAngleHull(TANKER)  # the all-angle hull model of that tanker

# (v, c) grid [m/s]: both signs, v = 0, c = 0, both branches, and the branch boundary.
_GRID_VALUES = (-2.0, -0.5, -0.1, 0.0, 0.1, 0.5, 2.0)
_BOUNDARY_C = (-3.0, -1.0, -0.2, 0.2, 1.0, 3.0)
VC_GRID = sorted(set(itertools.product(_GRID_VALUES, _GRID_VALUES))
                 | {(sign * c / 2.0, c) for c in _BOUNDARY_C for sign in (-1.0, 1.0)})
VC_GRID_NONZERO = [vc for vc in VC_GRID if vc != (0.0, 0.0)]

# Central-difference relative step (~ cube root of the machine epsilon).
FD_STEP = 1e-5


def _quad_integrals(v, c):
    """I and J by adaptive quadrature, split at the zero of the local cross-flow."""
    points = None
    if c != 0.0 and -0.5 < -v / c < 0.5:
        points = [-v / c]
    options = {'points': points, 'epsabs': 1e-13, 'epsrel': 1e-12, 'limit': 200}
    i_ref, _ = integrate.quad(lambda xi: abs(v + c * xi) * (v + c * xi), -0.5, 0.5, **options)
    j_ref, _ = integrate.quad(
        lambda xi: xi * abs(v + c * xi) * (v + c * xi), -0.5, 0.5, **options)
    return i_ref, j_ref


@pytest.mark.parametrize('v, c', VC_GRID)
def test_cross_flow_integrals_match_quadrature(v, c):
    i_val, j_val = cross_flow_integrals(v, c)[:2]
    i_ref, j_ref = _quad_integrals(v, c)
    assert i_val == pytest.approx(i_ref, rel=1e-9, abs=1e-12)
    assert j_val == pytest.approx(j_ref, rel=1e-9, abs=1e-12)


def test_cross_flow_integrals_exact_special_values():
    assert cross_flow_integrals(0.0, 0.0) == (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    # c = 0: uniform cross-flow, I = v|v|, J = 0, dJ/dc = |v|/6.
    assert cross_flow_integrals(-0.7, 0.0) == pytest.approx(
        (-0.49, 0.0, 1.4, 0.0, 0.0, 0.7 / 6.0), rel=1e-15, abs=0.0)
    # v = 0: pure rotation, I = 0 by antisymmetry, J = sgn(c) c^2/32, dI/dv = |c|/2.
    assert cross_flow_integrals(0.0, -0.4) == pytest.approx(
        (0.0, -0.16 / 32.0, 0.2, 0.0, 0.0, 0.4 / 16.0), rel=1e-15, abs=0.0)
    # Extreme magnitudes stay finite (the sign-change branch works with v/c).
    for v, c in ((1e-300, 3e-300), (5e-324, 2e-323), (0.0, 1e-310)):
        assert all(math.isfinite(value) for value in cross_flow_integrals(v, c))


@pytest.mark.parametrize('c', _BOUNDARY_C)
@pytest.mark.parametrize('sign', (-1.0, 1.0))
def test_cross_flow_branches_meet_continuously(c, sign):
    v_edge = sign * abs(c) / 2.0
    inside = cross_flow_integrals(v_edge * (1.0 - 1e-12), c)
    outside = cross_flow_integrals(v_edge * (1.0 + 1e-12), c)
    assert inside == pytest.approx(outside, rel=1e-10, abs=1e-12 * c * c)


@pytest.mark.parametrize('v, c', VC_GRID_NONZERO)
def test_cross_flow_symmetries(v, c):
    i_val, j_val = cross_flow_integrals(v, c)[:2]
    assert cross_flow_integrals(-v, c)[0] == -i_val
    assert cross_flow_integrals(v, -c)[0] == i_val
    assert cross_flow_integrals(-v, c)[1] == j_val
    assert cross_flow_integrals(v, -c)[1] == -j_val


@pytest.mark.parametrize('v, c', VC_GRID_NONZERO)
def test_cross_flow_derivatives_match_finite_differences(v, c):
    # I, J are homogeneous of degree 2, their derivatives of degree 1 in (v, c): compare
    # relative to the derivative itself or, when it vanishes, to the scale max(|v|, |c|).
    scale = max(abs(v), abs(c))
    step = FD_STEP * scale
    _, _, di_dv, di_dc, dj_dv, dj_dc = cross_flow_integrals(v, c)

    def central(fun_index, dv, dc):
        plus = cross_flow_integrals(v + dv, c + dc)[fun_index]
        minus = cross_flow_integrals(v - dv, c - dc)[fun_index]
        return (plus - minus) / (2.0 * step)

    tolerance = {'rel': 1e-6, 'abs': 1e-6 * scale}
    assert central(0, step, 0.0) == pytest.approx(di_dv, **tolerance)
    assert central(0, 0.0, step) == pytest.approx(di_dc, **tolerance)
    assert central(1, step, 0.0) == pytest.approx(dj_dv, **tolerance)
    assert central(1, 0.0, step) == pytest.approx(dj_dc, **tolerance)
    assert di_dc == dj_dv


def _finite_difference_jacobian(u, v, r, model=HULL):
    """Central differences of ``model.forces``; steps scaled to the local speed scale."""
    length = model.coefficients.length
    speed_scale = max(abs(u), abs(v), abs(r) * length)
    steps = (FD_STEP * speed_scale, FD_STEP * speed_scale, FD_STEP * speed_scale / length)
    state = np.array([u, v, r])
    jacobian = np.empty((3, 3))
    for column, step in enumerate(steps):
        delta = np.zeros(3)
        delta[column] = step
        plus = np.array(model.forces(*(state + delta)))
        minus = np.array(model.forces(*(state - delta)))
        jacobian[:, column] = (plus - minus) / (2.0 * step)
    return jacobian


JACOBIAN_STATES = {
    'head_current': (1.0289, 0.05, 1e-3),
    'astern_current': (-1.0289, 0.05, 1e-3),
    'slow_yawing': (0.05, 0.01, 3e-3),
    'negative_u_negative_v': (-0.8, -0.1, -5e-4),
    'pure_sway': (0.0, 0.5, 0.0),
    'pure_sway_negative': (0.0, -0.3, 0.0),
    'speed_near_zero': (2e-3, -1e-3, 4e-6),
    'negative_u': (-0.8, 0.1, -5e-4),
    'sway_dominated_yawing': (0.3, -0.6, 2e-3),
}


@pytest.mark.parametrize('state', JACOBIAN_STATES.values(), ids=JACOBIAN_STATES.keys())
def test_jacobian_matches_finite_differences(state):
    analytic = HULL.jacobian(*state)
    numeric = _finite_difference_jacobian(*state)
    assert analytic.shape == (3, 3)
    assert np.all(np.isfinite(analytic))
    # Max-norm relative error of the whole matrix, and of every row on its own (the rows
    # differ by orders of magnitude, so the first check alone would not see the X row).
    assert np.max(np.abs(numeric - analytic)) <= 1e-6 * np.max(np.abs(analytic))
    for row in range(3):
        row_scale = np.max(np.abs(analytic[row]))
        assert np.max(np.abs(numeric[row] - analytic[row])) <= 1e-6 * row_scale, row


def test_jacobian_regular_at_zero_speed():
    # U = 0 with yaw: d(uU)/du and d(uU)/dv take their limit 0, nothing is NaN.
    r = 1e-3
    analytic = HULL.jacobian(0.0, 0.0, r)
    assert np.all(np.isfinite(analytic))
    assert analytic[0, 0] == 0.0
    numeric = _finite_difference_jacobian(0.0, 0.0, r)
    assert np.max(np.abs(numeric - analytic)) <= 1e-6 * np.max(np.abs(analytic))
    # At rest everything vanishes.
    assert HULL.forces(0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)
    assert np.all(HULL.jacobian(0.0, 0.0, 0.0) == 0.0)


@pytest.mark.parametrize('u', (-2.0, -1.0289, -0.5, 0.5, 1.0289, 2.0))
def test_surge_force_opposes_surge(u):
    x_h, y_h, n_h = HULL.forces(u, 0.0, 0.0)
    assert x_h * u < 0.0
    assert y_h == 0.0
    assert n_h == 0.0


@pytest.mark.parametrize('u', (-0.8, 0.0, 1.0289))
@pytest.mark.parametrize('v', (-0.5, -0.05, 0.05, 0.5))
def test_sway_force_opposes_sway(u, v):
    assert HULL.forces(u, v, 0.0)[1] * v < 0.0


@pytest.mark.parametrize('r', (-1e-2, -1e-3, 1e-3, 1e-2))
def test_yaw_damping_opposes_pure_rotation(r):
    x_h, y_h, n_h = HULL.forces(0.0, 0.0, r)
    assert n_h * r < 0.0
    # Pure rotation: the cross-flow moment is -1/2 rho L^2 T C_D sgn(r) (r L)^2 / 32.
    c = r * TANKER.length
    expected = -0.5 * TANKER.rho * TANKER.length ** 2 * TANKER.draft * (
        TANKER.cross_flow_drag * math.copysign(c * c, c) / 32.0)
    assert n_h == pytest.approx(expected, rel=1e-14)
    assert x_h == 0.0
    assert y_h == 0.0
    assert HULL.jacobian(0.0, 0.0, r)[2, 2] < 0.0


@pytest.mark.parametrize('state', JACOBIAN_STATES.values(), ids=JACOBIAN_STATES.keys())
def test_port_starboard_mirror_symmetry(state):
    u, v, r = state
    x_h, y_h, n_h = HULL.forces(u, v, r)
    x_m, y_m, n_m = HULL.forces(u, -v, -r)
    assert x_m == pytest.approx(x_h, rel=1e-14, abs=0.0)
    assert y_m == pytest.approx(-y_h, rel=1e-14, abs=0.0)
    assert n_m == pytest.approx(-n_h, rel=1e-14, abs=0.0)


@pytest.mark.parametrize('v', (-0.7, -0.05, 0.05, 0.3, 1.5))
def test_pure_sway_at_zero_surge_is_cross_flow_drag(v):
    x_h, y_h, n_h = HULL.forces(0.0, v, 0.0)
    half_rho_lt = 0.5 * TANKER.rho * TANKER.length * TANKER.draft
    assert y_h == pytest.approx(-half_rho_lt * TANKER.cross_flow_drag * v * abs(v), rel=1e-15)
    assert x_h == 0.0
    assert n_h == 0.0


@pytest.mark.parametrize('length', (0.0, -259.4))
def test_non_positive_length_is_rejected(length):
    with pytest.raises(ValueError, match=r'length.*' + re.escape(repr(length))):
        dataclasses.replace(TANKER, length=length)


@pytest.mark.parametrize('field, value', (
    ('rho', 0.0), ('draft', -1.0), ('cross_flow_drag', -0.1), ('x0', math.nan),
    ('nr', math.inf), ('yv', '0.3'),
))
def test_invalid_coefficients_are_rejected(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(TANKER, **{field: value})


def test_coefficients_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        TANKER.length = 300.0

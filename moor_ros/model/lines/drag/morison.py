# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Quadratic drag on buoys and on the suspended arcs of chain segments (docs/model.md §3)."""

from typing import NamedTuple

from moor_ros.model.lines.catenary import SegmentSolution
from moor_ros.model.lines.drag.base import (DERIVATIVES, F_A, F_B, FORCES_WIDTH, PACKED_AA,
                                            PACKED_AB, PACKED_BB, PACKED_WIDTH)
from moor_ros.model.lines.line import Chain
import numpy as np

_GAUSS_POINTS, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(8)


def quadratic_drag(coefficient: float, relative: np.ndarray):
    """Drag k |u| u [N] of a body with ``k = rho C_D A / 2`` [kg/m] and its d/du [kg/s].

    Args:
        coefficient: k [kg/m].
        relative: velocity of the water relative to the body u [m/s], shape (3,).
    """
    speed = float(np.linalg.norm(relative))
    force = coefficient * speed * relative
    if speed == 0.0:
        return force, np.zeros((3, 3))
    return force, coefficient * (speed * np.eye(3) + np.outer(relative, relative) / speed)


def _arc_samples(seg: SegmentSolution, length: float, weight: float):
    """Quadrature nodes over the suspended arc: (s [m], ds weights [m], V(s) [N])."""
    if seg.regime == 'free':
        pieces = [(0.0, length, seg.vertical_a)]
    else:  # parts rising from the seabed to each end; V = 0 at the touchdown points
        s_a = -seg.vertical_a / weight
        s_b = seg.vertical_b / weight
        pieces = [(0.0, s_a, seg.vertical_a), (length - s_b, length, 0.0)]
    s_all, w_all, v_all = [], [], []
    for start, stop, v_start in pieces:
        if stop <= start:
            continue
        half = 0.5 * (stop - start)
        s = start + half * (_GAUSS_POINTS + 1.0)
        s_all.append(s)
        w_all.append(half * _GAUSS_WEIGHTS)
        v_all.append(v_start + weight * (s - start))
    if not s_all:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    return np.concatenate(s_all), np.concatenate(w_all), np.concatenate(v_all)


def segment_drag(seg: SegmentSolution, length: float, chain: Chain, rho: float,
                 current: np.ndarray, v_a: np.ndarray, v_b: np.ndarray, mode: str,
                 derivative: bool = True):
    """Morison drag on a segment's suspended arc, lumped onto its two ends.

    The chain's velocity along the arc is interpolated linearly between the end velocities;
    normal and tangential drag use ``cd_normal``/``cd_tangential`` on the nominal diameter.

    Args:
        seg: the segment's static solution (gives the shape).
        length: unstretched length [m].
        chain: chain properties.
        rho: water density [kg/m^3].
        current: current velocity (3,) [m/s].
        v_a: velocity of end a (3,) [m/s].
        v_b: velocity of end b (3,) [m/s].
        mode: ``'current'`` (full relative velocity) or ``'motion'`` (only the change that the
            line's motion makes: F(U_c - v) - F(U_c)).
        derivative: also compute the velocity derivatives (else D is None).

    Returns:
        (F_a, F_b, D) with the lumped forces [N] and D[i][j] = dF_i/dv_j [kg/s], 3x3 blocks for
        ends i, j in (a, b).
    """
    s, ds, vert = _arc_samples(seg, length, chain.weight)
    zero = np.zeros(3)
    if s.size == 0:
        return zero, zero.copy(), ([[np.zeros((3, 3))] * 2] * 2 if derivative else None)
    ex, ey = seg.direction
    h = seg.horizontal_tension
    tangent = np.column_stack((np.full_like(vert, h * ex), np.full_like(vert, h * ey), vert))
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    sigma = s / length
    vel = (1.0 - sigma)[:, None] * v_a + sigma[:, None] * v_b
    rel = current - vel
    kn = 0.5 * rho * chain.cd_normal * chain.diameter
    kt = 0.5 * rho * chain.cd_tangential * chain.diameter
    force, dforce = _morison(rel, tangent, kn, kt, derivative)
    if mode == 'motion':
        still, _ = _morison(np.broadcast_to(current, rel.shape), tangent, kn, kt, False)
        force = force - still
    wa = ds * (1.0 - sigma)
    wb = ds * sigma
    f_a = wa @ force
    f_b = wb @ force
    if not derivative:
        return f_a, f_b, None
    # d(rel)/d(v_a) = -(1 - sigma) I, d(rel)/d(v_b) = -sigma I
    d_aa = -np.einsum('q,qij->ij', wa * (1.0 - sigma), dforce)
    d_ab = -np.einsum('q,qij->ij', wa * sigma, dforce)
    d_bb = -np.einsum('q,qij->ij', wb * sigma, dforce)
    return f_a, f_b, [[d_aa, d_ab], [d_ab, d_bb]]


def _morison(rel, tangent, kn, kt, derivative=True):
    """Per-unit-length drag at each node (q, 3) [N/m] and its d/d(rel) (q, 3, 3) [kg/(m s)]."""
    along = (rel * tangent) @ _ONES
    u_t = along[:, None] * tangent
    u_n = rel - u_t
    speed_n = np.linalg.norm(u_n, axis=1)
    speed_t = np.abs(along)
    force = kn * speed_n[:, None] * u_n + kt * speed_t[:, None] * u_t
    if not derivative:
        return force, None
    eye = np.eye(3)
    proj_t = np.einsum('qi,qj->qij', tangent, tangent)
    proj_n = eye - proj_t
    safe_n = np.where(speed_n > 0.0, speed_n, 1.0)
    d_n = kn * (speed_n[:, None, None] * eye
                + np.einsum('qi,qj->qij', u_n, u_n) / safe_n[:, None, None])
    d_n = np.einsum('qij,qjk->qik', d_n, proj_n)
    d_t = (2.0 * kt) * speed_t[:, None, None] * proj_t
    return force, d_n + d_t


class DragSegment(NamedTuple):
    """The layout of one segment's input to :func:`segments_drag`.

    The system's fast path passes plain tuples in this order (no object per segment and
    evaluation); the kernels unpack them in this order.
    """

    free: bool  # the segment is in the ``free`` regime (no seabed contact)
    h: float  # horizontal tension [N]
    v_a: float  # vertical tension at end a [N]
    v_b: float  # vertical tension at end b [N]
    ex: float  # horizontal unit vector from a to b
    ey: float
    length: float  # unstretched length [m]
    weight: float  # weight in water [N/m]
    kn: float  # rho C_D d / 2, normal [kg/m^2]
    kt: float  # rho C_D d / 2, tangential [kg/m^2]
    vel_a: tuple  # velocity of end a (3) [m/s]
    vel_b: tuple  # velocity of end b (3) [m/s]


class GeometricDragSegment(NamedTuple):
    """The layout of a :class:`DragSegment` with the geometry of the published formulation.

    The geometry :mod:`moor_ros.model.lines.drag.published` needs; plain tuples in this order, as
    for
    :class:`DragSegment`.
    """

    free: bool
    h: float
    v_a: float
    v_b: float
    ex: float
    ey: float
    length: float
    weight: float
    kn: float
    kt: float
    vel_a: tuple
    vel_b: tuple
    partials: tuple  # d(H, V_a, V_b)/d(X, z_a, z_b), 9 floats row by row [N/m]
    span: float  # horizontal span X [m]
    z_a: float  # height of end a [m]
    seabed_z: float  # height of the seabed [m]
    linear_profile: bool  # the current falls linearly to zero at the seabed


_SYM_I = np.array([0, 1, 2, 0, 0, 1])  # the 6 entries (xx, yy, zz, xy, xz, yz) of a symmetric 3x3
_SYM_J = np.array([0, 1, 2, 1, 2, 2])
_ONES = np.ones(3)


def segments_drag(segments, current, motion: bool, derivative: bool = True):
    """:func:`segment_drag` for many segments at once (one numpy pass over all their arcs).

    Args:
        segments: sequence of tuples in :class:`DragSegment` order ``(free, H, V_a, V_b,
            e_x, e_y, length, weight, k_n, k_t, v_a, v_b)``: whether the segment is in the
            ``free`` regime, its horizontal tension [N], end vertical tensions [N], horizontal
            direction,
            unstretched length [m], weight in water [N/m], ``rho C_D d / 2`` normal and
            tangential [kg/m^2], and the end velocities (3 floats each) [m/s].
        current: current velocity (3,) [m/s].
        motion: ``motion`` mode (only the change the motion makes) instead of ``current``.
        derivative: also compute the velocity derivatives.

    Returns:
        ``(F_a, F_b, D)``: the lumped forces, arrays (n, 3) [N], and None or an array
        (n, 3, 3, 3) of dF_a/dv_a, dF_a/dv_b (= dF_b/dv_a), dF_b/dv_b [kg/s].
    """
    rows = segments_drag_rows(segments, current, motion, derivative)
    n = len(segments)
    width = PACKED_WIDTH if derivative else FORCES_WIDTH
    out = np.array(rows).reshape(n, -1) if n else np.zeros((0, width))
    dd = None
    if derivative:
        sym = out[:, DERIVATIVES].reshape(n, 3, 6)  # PACKED_AA, PACKED_AB, PACKED_BB
        dd = sym[:, :, [0, 3, 4, 3, 1, 5, 4, 5, 2]].reshape(n, 3, 3, 3)
    return out[:, F_A], out[:, F_B], dd


def segments_drag_rows(segments, current, motion: bool, derivative: bool = True):
    """Return the sums of :func:`segments_drag` as a list per segment (the fast path's kernel).

    Returns:
        Per segment a row in the packed layout of :mod:`~moor_ros.model.lines.drag.base`:
        F_a (3), F_b (3) [N] and, with ``derivative``, the three symmetric blocks dF_a/dv_a,
        dF_a/dv_b, dF_b/dv_b [kg/s], each as (xx, yy, zz, xy, xz, yz).
    """
    width = PACKED_WIDTH if derivative else FORCES_WIDTH
    pieces, counts = [], []
    for free, h, v_a, v_b, ex, ey, length, weight, kn, kt, vel_a, vel_b in segments:
        common = (h * ex, h * ey, length, weight, kn, kt) + tuple(vel_a) + tuple(vel_b)
        count = 0
        if free:
            pieces.append((0.0, length, v_a) + common)
            count = 1
        else:  # parts rising from the seabed to each end; V = 0 at the touchdown points
            stop = -v_a / weight
            if stop > 0.0:
                pieces.append((0.0, stop, v_a) + common)
                count += 1
            start = length - v_b / weight
            if length > start:
                pieces.append((start, length, 0.0) + common)
                count += 1
        counts.append(count)
    if not pieces:
        return [[0.0] * width for _ in segments]
    npt = len(_GAUSS_POINTS)
    table = np.array(pieces)
    start = table[:, 0:1]
    half = 0.5 * (table[:, 1:2] - start)
    s = start + half * (_GAUSS_POINTS + 1.0)
    ds = (half * _GAUSS_WEIGHTS).ravel()
    vert = (table[:, 2:3] + table[:, 6:7] * (s - start)).ravel()
    s = s.ravel()
    point = np.repeat(table[:, 3:], npt, axis=0)  # hx, hy, length, weight, kn, kt, v_a, v_b
    tangent = np.column_stack((point[:, 0], point[:, 1], vert))
    tangent /= np.sqrt((tangent * tangent) @ _ONES)[:, None]
    sigma = s / point[:, 2]
    rel = current - ((1.0 - sigma)[:, None] * point[:, 6:9] + sigma[:, None] * point[:, 9:12])
    kn, kt = point[:, 4], point[:, 5]
    along = (rel * tangent) @ _ONES
    u_t = along[:, None] * tangent
    u_n = rel - u_t
    speed_n = np.sqrt((u_n * u_n) @ _ONES)
    speed_t = np.abs(along)
    force = (kn * speed_n)[:, None] * u_n + (kt * speed_t)[:, None] * u_t
    if motion:  # minus the drag of the current alone
        along_c = tangent @ current
        ut_c = along_c[:, None] * tangent
        un_c = current - ut_c
        force -= ((kn * np.sqrt((un_c * un_c) @ _ONES))[:, None] * un_c
                  + (kt * np.abs(along_c))[:, None] * ut_c)
    wa = ds * (1.0 - sigma)
    wb = ds * sigma
    stacked = np.empty((len(ds), width))  # per quadrature node, a row of the packed layout
    stacked[:, F_A] = wa[:, None] * force
    stacked[:, F_B] = wb[:, None] * force
    if derivative:
        # d(force)/d(rel) = k_n |u_n| (I - t t^T) + k_n u_n u_n^T / |u_n| + 2 k_t |u_t| t t^T
        # (u_n is normal to t), symmetric: its 6 entries
        safe_n = np.where(speed_n > 0.0, speed_n, 1.0)
        alpha = kn * speed_n
        sym = ((2.0 * kt * speed_t - alpha)[:, None] * (tangent.take(_SYM_I, axis=1)
                                                        * tangent.take(_SYM_J, axis=1))
               + (kn / safe_n)[:, None] * (u_n.take(_SYM_I, axis=1) * u_n.take(_SYM_J, axis=1)))
        sym[:, 0:3] += alpha[:, None]
        # d(rel)/d(v_a) = -(1 - sigma) I, d(rel)/d(v_b) = -sigma I
        stacked[:, PACKED_AA] = (wa * (sigma - 1.0))[:, None] * sym
        stacked[:, PACKED_AB] = (-wa * sigma)[:, None] * sym
        stacked[:, PACKED_BB] = (-wb * sigma)[:, None] * sym
    offsets, at, with_points = [], 0, []
    for k, count in enumerate(counts):
        if count:
            offsets.append(at)
            with_points.append(k)
            at += count * npt
    sums = np.add.reduceat(stacked, offsets, axis=0).tolist()
    if len(with_points) == len(segments):
        return sums
    rows = [[0.0] * width for _ in segments]
    for k, row in zip(with_points, sums):
        rows[k] = row
    return rows

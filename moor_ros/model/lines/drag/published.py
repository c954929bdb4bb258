# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The paper's line-drag formulation as its equations read (docs/model.md §10): ``published``.

Each part is an option, so that each can be measured on its own (all on by default):

- ``horizontal``: the line drag acts in the horizontal plane only. The paper's buoy equations
  (18)-(20) carry drag in surge and sway, none in heave (eq. 20), and its vessel equations
  (9)-(11) only surge, sway and yaw; the vertical component is dropped.
- ``sag_split``: a segment's drag is lumped by its sag point, not shared linearly between its
  ends: the suspended segment's buoy-side part S2A (buoy to the lowest point) acts on the buoy
  (eqs 18-19), its vessel-side part S2B on the vessel (eqs 9-11, F_BDx, F_BDy). A segment with
  seabed contact splits at its grounded part; one without an interior lowest point lumps
  whole onto the end that is its lowest point's far side.
- ``sag_kinematics``: the chain moves with its geometry (the paper's kinematics, eqs 21-23):
  the velocity along each part is interpolated between its end and the *sag point*, whose
  velocity is the time derivative of the catenary's lowest point, d/dt (p_a + x* e, z_a - h2A),
  from the analytic catenary partials (x* = a asinh(-V_a/H), h2A = (sqrt(H^2 + V_a^2) - H)/w).
  Buoy heave so enters the horizontal drag on the buoy without any vertical counterpart: the
  damping is no longer reciprocal. With ``touchdown_kinematics`` (default) a segment resting on
  the seabed moves the same way with its touchdown points (the lowest points of its suspended
  parts; the anchor segment's moves toward the anchor as the buoy rises); without, only sag
  points move with the geometry (docs/model.md §10's hypothesis in its narrow form).
  ``kinematics_gain`` scales the geometric part of these velocities (1 = as the geometry gives
  it; other values are an exploration knob, not physics).
- ``static_load``: false (default) keeps only the drag change of the line's motion,
  F(U(z) - v) - F(U(z)), as the ``motion`` formulation (docs/model.md §3: the paper's lines
  carried
  little static current drag); true keeps the full relative velocity.
- The current profile (``current.profile: linear`` in the scenario, the paper's kinematics
  "assume a linear current profile") is applied at every quadrature node: U(z) = U_c (1 + z/h),
  zero at the seabed.

Normal and tangential Morison drag (the paper's "parallel and perpendicular to the mooring line
motion" on AC) are those of :func:`~moor_ros.model.lines.drag.morison._morison` on every segment.
"""

from dataclasses import dataclass
import math

from moor_ros.model.errors import ScenarioError
from moor_ros.model.lines.drag.base import (DERIVATIVES, F_A, F_B, FORCES_WIDTH, FULL_AA,
                                            FULL_AB, FULL_BA, FULL_BB, FULL_WIDTH, LineDrag)
from moor_ros.model.lines.drag.morison import _GAUSS_POINTS, _GAUSS_WEIGHTS, _morison
import numpy as np

_END_A = np.eye(3, 6)  # [I, 0]: the velocity of end a
_END_B = np.eye(3, 6, 3)  # [0, I]: the velocity of end b


@dataclass(frozen=True)
class PublishedDrag(LineDrag):
    """The paper's drag formulation, ``published`` (docs/model.md §10).

    Its options: see the module docstring.
    """

    horizontal: bool = True
    sag_split: bool = True
    sag_kinematics: bool = True
    touchdown_kinematics: bool = True
    kinematics_gain: float = 1.0
    static_load: bool = False

    name = 'published'
    reciprocal = False
    geometric = True

    def __post_init__(self):
        for key in ('horizontal', 'sag_split', 'sag_kinematics', 'touchdown_kinematics',
                    'static_load'):
            if not isinstance(getattr(self, key), bool):
                raise ScenarioError(f'drag.lines.{key} = {getattr(self, key)!r}: must be true '
                                    f'or false')
        gain = self.kinematics_gain
        if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not 0 <= gain <= 100:
            raise ScenarioError(f'drag.lines.kinematics_gain = {gain!r}: must be a number in '
                                f'[0, 100]')

    @property
    def moves_only(self):
        """Without the static load the drag vanishes wherever nothing moves."""
        return not self.static_load

    def options(self) -> dict:
        return {'horizontal': self.horizontal, 'sag_split': self.sag_split,
                'sag_kinematics': self.sag_kinematics,
                'touchdown_kinematics': self.touchdown_kinematics,
                'kinematics_gain': float(self.kinematics_gain), 'static_load': self.static_load}

    def velocity_blocks(self, row):
        blocks = np.asarray(row[DERIVATIVES]).reshape(2, 2, 3, 3)  # the full layout
        return ((blocks[0, 0].tolist(), blocks[0, 1].tolist()),
                (blocks[1, 0].tolist(), blocks[1, 1].tolist()))

    def rows(self, inputs, current, derivative=True):
        """Rows ``F_a, F_b`` and, with ``derivative``, ``D_aa, D_ab, D_ba, D_bb``: the full layout.

        Each input is that of :func:`~moor_ros.model.lines.drag.morison.segments_drag_rows`
        followed by the geometry ``(partials, span, z_a, seabed_z, linear_profile)``: the catenary
        partials d(H, V_a, V_b)/d(X, z_a, z_b) (9) [N/m], the horizontal span X [m], end a's height
        [m], the seabed height [m] and whether the current falls linearly to zero at the
        seabed.
        """
        current = np.asarray(current, dtype=float)
        return [self._row(item, current, derivative) for item in inputs]

    def _row(self, item, current, derivative):
        (free, h, v_a, v_b, ex, ey, length, weight, kn, kt, vel_a, vel_b, partials, span,
         z_a, seabed_z, linear) = item
        pieces = self._pieces(free, h, v_a, v_b, ex, ey, length, weight, span, partials, z_a,
                              seabed_z)
        if not pieces:
            return [0.0] * (FULL_WIDTH if derivative else FORCES_WIDTH)
        vert, z, w_a, w_b, maps = [], [], [], [], []
        for start, stop, v_start, z_start, side, map_start, map_stop in pieces:
            half = 0.5 * (stop - start)
            q = start + half * (_GAUSS_POINTS + 1.0)
            dq = half * _GAUSS_WEIGHTS
            vq = v_start + weight * (q - start)
            vert.append(vq)
            z.append(z_start + (np.hypot(h, vq) - math.hypot(h, v_start)) / weight)
            share = 1.0 - q / length if side == 'lin' else (1.0 if side == 'a' else 0.0)
            w_a.append(dq * share)
            w_b.append(dq * (1.0 - share))
            t = ((q - start) / (stop - start))[:, None, None]
            maps.append((1.0 - t) * map_start + t * map_stop)
        vert, z = np.concatenate(vert), np.concatenate(z)
        w_a, w_b, maps = np.concatenate(w_a), np.concatenate(w_b), np.concatenate(maps)
        tangent = np.column_stack((np.full_like(vert, h * ex), np.full_like(vert, h * ey), vert))
        tangent /= np.linalg.norm(tangent, axis=1)[:, None]
        scale = np.clip(1.0 + z / -seabed_z, 0.0, 1.0) if linear else np.ones_like(z)
        water = scale[:, None] * current[None, :]
        velocities = np.concatenate((vel_a, vel_b))
        force, dforce = _morison(water - maps @ velocities, tangent, kn, kt, derivative)
        if not self.static_load:
            force = force - _morison(water, tangent, kn, kt, False)[0]
        if self.horizontal:
            force[:, 2] = 0.0
            if derivative:
                dforce[:, 2, :] = 0.0
        row = np.empty(FULL_WIDTH if derivative else FORCES_WIDTH)
        row[F_A] = w_a @ force
        row[F_B] = w_b @ force
        if derivative:
            dmap = np.einsum('qij,qjk->qik', dforce, maps)  # d(rel)/d(v_a, v_b) = -maps
            d_a = -np.einsum('q,qik->ik', w_a, dmap)
            d_b = -np.einsum('q,qik->ik', w_b, dmap)
            row[FULL_AA] = d_a[:, :3].ravel()
            row[FULL_AB] = d_a[:, 3:].ravel()
            row[FULL_BA] = d_b[:, :3].ravel()
            row[FULL_BB] = d_b[:, 3:].ravel()
        return row.tolist()

    def _pieces(self, free, h, v_a, v_b, ex, ey, length, weight, span, partials, z_a,
                seabed_z):
        """Suspended pieces ``(s_start, s_stop, V_start, z_start, side, map_start, map_stop)``.

        ``side`` ``a``/``b`` lumps the piece whole onto that end, ``lin`` shares it linearly;
        the maps (3, 6) give the chain's velocity at the piece's ends from (v_a, v_b): the
        ends' own, the lowest point's (sag or touchdown point, moving with the geometry), or,
        without ``sag_kinematics``, the linear interpolation between the segment's ends.
        """
        split = self.sag_split

        def low(at_a):  # the map of the lowest point next to end a (or b)
            base = _END_A if at_a else _END_B
            if not self.sag_kinematics:
                return None
            return base + self.kinematics_gain * _lowest_point_map(
                h, v_a if at_a else v_b, at_a, ex, ey, span, weight, partials)

        def linear(s):
            return (1.0 - s / length) * _END_A + (s / length) * _END_B

        if free:
            sag = -v_a / weight
            if not 0.0 < sag < length:  # monotone: no lowest point inside
                side = ('b' if sag <= 0.0 else 'a') if split else 'lin'
                return [(0.0, length, v_a, z_a, side, _END_A, _END_B)]
            z_sag = z_a - (math.hypot(h, v_a) - h) / weight
            at_sag = low(True)
            if at_sag is None:
                at_sag = linear(sag)
            if not split:
                return [(0.0, sag, v_a, z_a, 'lin', _END_A, at_sag),
                        (sag, length, 0.0, z_sag, 'lin', at_sag, _END_B)]
            return [(0.0, sag, v_a, z_a, 'a', _END_A, at_sag),
                    (sag, length, 0.0, z_sag, 'b', at_sag, _END_B)]
        pieces = []  # parts rising from the seabed to each end (h = 0: hanging vertically)
        rise_a, rise_b = -v_a / weight, v_b / weight
        moving = h > 0.0 and self.touchdown_kinematics
        if rise_a > 0.0:
            touch = (low(True) if moving else None)
            pieces.append((0.0, rise_a, v_a, z_a, 'a' if split else 'lin', _END_A,
                           linear(rise_a) if touch is None else touch))
        if rise_b > 0.0:
            touch = (low(False) if moving else None)
            pieces.append((length - rise_b, length, 0.0, seabed_z, 'b' if split else 'lin',
                           linear(length - rise_b) if touch is None else touch, _END_B))
        return pieces


def _lowest_point_map(h, v_end, at_a, ex, ey, span, weight, partials):
    """Return d(lowest point - end)/d(p_a, p_b), (3, 6) [-], from the catenary partials.

    The velocity of the lowest point next to an end (sag point, or touchdown point) relative to
    that end, per end velocity, for the inextensible geometry.

    From end a the lowest point lies x* = (H/w) asinh(-V_a/H) along e and h* = (sqrt(H^2 +
    V_a^2) - H)/w below; from end b, x* = (H/w) asinh(V_b/H) back along e. H and V change with
    the span X = e.(p_b - p_a) and the end heights as the partials d(H, V_a, V_b)/d(X, z_a,
    z_b) say, and e turns with the sideways motion, de = (I - e e^T) d(p_b - p_a)/X.
    """
    h0, h1, h2, a0, a1, a2, b0, b1, b2 = partials
    e = np.array([ex, ey, 0.0])
    d_span = np.concatenate((-e, e))
    d_za, d_zb = np.eye(6)[2], np.eye(6)[5]
    d_h = h0 * d_span + h1 * d_za + h2 * d_zb
    if at_a:
        q, d_v, sign = -v_end / h, -(a0 * d_span + a1 * d_za + a2 * d_zb), 1.0
    else:
        q, d_v, sign = v_end / h, b0 * d_span + b1 * d_za + b2 * d_zb, -1.0
    root = math.sqrt(1.0 + q * q)
    x_star = h / weight * math.asinh(q)
    # d x* = (asinh q - q/root) dH / w + dV' / (w root), V' = -V_a or V_b (q = V'/H)
    d_x = (math.asinh(q) - q / root) / weight * d_h + d_v / (weight * root)
    d_depth = (1.0 / root - 1.0) / weight * d_h + (q / root) / weight * d_v
    out = sign * np.outer(e, d_x)
    if span > 0.0:
        turn = (np.eye(3) - np.outer(e, e)) * (sign * x_star / span)
        turn[2, :] = 0.0
        turn[:, 2] = 0.0
        out += np.hstack((-turn, turn))
    out[2] = -d_depth
    return out

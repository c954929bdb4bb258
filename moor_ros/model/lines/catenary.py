# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""One quasi-static catenary segment between two end points, with seabed contact.

A segment runs from end ``a`` to end ``b`` in its own vertical plane. It has an unstretched
length ``L`` [m], a weight in water ``w`` [N/m] and an axial stiffness ``EA`` [N]
(``math.inf``: inextensible, the default of the paper). The seabed is flat, horizontal and
frictionless at ``z = seabed_z``.

Every regime of docs/model.md §2 is solved, continuously:

- ``free``: the whole segment hangs; this covers a sag point inside the span, a monotone
  segment (no sag point) and anchor uplift (no grounded length, vertical load at the anchor);
- ``seabed``: part of the chain rests on the seabed, between two suspended parts rising to the
  ends (an end resting on the seabed has no suspended part: the classic touchdown);
- ``slack``: no horizontal tension, the chain hangs vertically from the ends and piles on the
  seabed;
- taut (inextensible and shorter than the chord): :class:`LineSolveError`.

Sign convention of the result: the segment pulls end ``a`` with ``(H e, V_a)`` and end ``b``
with ``(-H e, -V_b)``, where ``e`` is the horizontal unit vector from ``a`` to ``b``, ``H`` the
horizontal tension and ``V_a``/``V_b`` the vertical tension components at the ends (``V`` grows
by ``w`` per metre of arc from ``a`` to ``b``).
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

from moor_ros.model.errors import LineSolveError
import numpy as np

MAX_ITERATIONS = 100
"""Bound on every iterative solve in this module."""

_ON_SEABED = 1e-6  # [m] an end this close to the seabed rests on it


class SegmentRaw(NamedTuple):
    """The layout of :func:`segment_raw`'s solution, a plain tuple on the fast path.

    The fields of :class:`SegmentSolution`, the direction split and the partials flat. The fast
    path returns a plain tuple in this order (building a named tuple per solve costs 3 % of a
    monitor update); ``SegmentRaw(*raw)`` names it, and consumers unpack it in this order.
    """

    regime: str  # 'free', 'seabed' or 'slack'
    horizontal_tension: float  # H [N]
    vertical_a: float  # V_a [N] (> 0: pulls a up)
    vertical_b: float  # V_b [N] (> 0: pulls b down)
    grounded_length: float  # [m]
    ex: float  # horizontal unit vector from a to b
    ey: float
    span: float  # X [m]
    partials: tuple  # d(H, V_a, V_b)/d(X, z_a, z_b), 9 floats row by row [N/m]
    iterations: int


@dataclass(frozen=True)
class SegmentSolution:
    """Static solution of one segment.

    Attributes:
        regime: ``'free'``, ``'seabed'`` or ``'slack'``.
        horizontal_tension: H [N], the same all along the segment.
        vertical_a: V_a [N], vertical tension component at end a (> 0: pulls a up).
        vertical_b: V_b [N], vertical tension component at end b (> 0: pulls b down).
        grounded_length: unstretched length resting on the seabed [m].
        direction: horizontal unit vector (e_x, e_y) from a to b.
        span: horizontal distance X from a to b [m].
        partials: 3x3 array, d(H, V_a, V_b)/d(X, z_a, z_b) [N/m].
        iterations: iterations the solve took.
    """

    regime: str
    horizontal_tension: float
    vertical_a: float
    vertical_b: float
    grounded_length: float
    direction: tuple
    span: float
    partials: np.ndarray
    iterations: int

    @property
    def force_a(self) -> np.ndarray:
        """Force of the segment on end a [N], inertial axes."""
        ex, ey = self.direction
        h = self.horizontal_tension
        return np.array([h * ex, h * ey, self.vertical_a])

    @property
    def force_b(self) -> np.ndarray:
        """Force of the segment on end b [N], inertial axes."""
        ex, ey = self.direction
        h = self.horizontal_tension
        return np.array([-h * ex, -h * ey, -self.vertical_b])

    @property
    def tension_a(self) -> float:
        """Tension magnitude at end a [N]."""
        return math.hypot(self.horizontal_tension, self.vertical_a)

    @property
    def tension_b(self) -> float:
        """Tension magnitude at end b [N]."""
        return math.hypot(self.horizontal_tension, self.vertical_b)

    def shape(self, p_a, length: float, weight: float, samples: int = 20) -> np.ndarray:
        """Points along the segment [m], (samples, 3), from end a (for drawing; inextensible).

        Args:
            p_a: position of end a [m].
            length: unstretched length [m].
            weight: weight in water per length [N/m].
            samples: number of points.
        """
        h = self.horizontal_tension
        arc = np.linspace(0.0, length, samples)
        if self.regime == 'free':
            vert = self.vertical_a + weight * arc
        else:  # hanging parts at the ends, grounded in between (V = 0 there)
            s_a = -self.vertical_a / weight
            s_b = self.vertical_b / weight
            vert = np.where(arc < s_a, -weight * (s_a - arc),
                            np.where(arc > length - s_b, weight * (arc - (length - s_b)), 0.0))
        if h > 0.0:
            q = vert / h
            dx = h / np.sqrt(h * h + vert * vert)
            dz = q * dx
        else:
            dx = (vert == 0.0).astype(float)
            dz = np.sign(vert)
        step = np.diff(arc)
        x = np.concatenate(([0.0], np.cumsum(0.5 * (dx[1:] + dx[:-1]) * step)))
        z = np.concatenate(([0.0], np.cumsum(0.5 * (dz[1:] + dz[:-1]) * step)))
        ex, ey = self.direction
        return np.column_stack((p_a[0] + x * ex, p_a[1] + x * ey, p_a[2] + z))

    def stiffness(self) -> np.ndarray:
        """Return d(force_a, force_b)/d(p_a, p_b), a 6x6 matrix [N/m].

        Rows: the force on a (x, y, z) then on b; columns: the position of a then of b.
        An end resting on the seabed is treated as pinned there (its vertical partials are 0).
        """
        ex, ey = self.direction
        p = self.partials
        return np.array(stiffness_rows(self.horizontal_tension, ex, ey, self.span,
                                       p[0, 0], p[0, 1], p[0, 2], p[1, 0], p[1, 1], p[1, 2],
                                       p[2, 0], p[2, 1], p[2, 2]))


def stiffness_rows(h, ex, ey, span, h0, h1, h2, a0, a1, a2, b0, b1, b2):
    """Return the rows of :meth:`SegmentSolution.stiffness` from plain floats (6 lists of 6).

    ``h0..h2``, ``a0..a2``, ``b0..b2``: the rows d(H, V_a, V_b)/d(X, z_a, z_b) of the partials.
    """
    t = h / span if span > 0.0 else 0.0
    # d(H e)/d(p_b xy) = e e^T dH/dX + (I - e e^T) H / X
    exx = ex * ex * h0 + (1.0 - ex * ex) * t
    exy = ex * ey * h0 + (0.0 - ex * ey) * t
    eyy = ey * ey * h0 + (1.0 - ey * ey) * t
    eh1, eh2 = ex * h1, ex * h2
    fh1, fh2 = ey * h1, ey * h2
    ra = [-a0 * ex, -a0 * ey, a1, a0 * ex, a0 * ey, a2]
    rb = [b0 * ex, b0 * ey, -b1, -b0 * ex, -b0 * ey, -b2]
    return ([-exx, -exy, eh1, exx, exy, eh2],
            [-exy, -eyy, fh1, exy, eyy, fh2],
            ra,
            [exx, exy, -eh1, -exx, -exy, -eh2],
            [exy, eyy, -fh1, -exy, -eyy, -fh2],
            rb)


def make_solution(raw) -> SegmentSolution:
    """Build a :class:`SegmentSolution` from the :class:`SegmentRaw` of :func:`segment_raw`.

    Without __init__.
    """
    regime, h, v_a, v_b, grounded, ex, ey, span, p, iterations = raw
    sol = object.__new__(SegmentSolution)
    sol.__dict__.update(regime=regime, horizontal_tension=h, vertical_a=v_a, vertical_b=v_b,
                        grounded_length=grounded, direction=(ex, ey), span=span,
                        partials=np.array(p).reshape(3, 3), iterations=iterations)
    return sol


def solve_segment(p_a, p_b, length: float, weight: float, seabed_z: float,
                  axial_stiffness: float = math.inf) -> SegmentSolution:
    """Solve one catenary segment between two end points.

    Args:
        p_a: end a (x, y, z) [m], inertial, z up.
        p_b: end b (x, y, z) [m].
        length: unstretched length L [m], > 0.
        weight: weight in water per unit length w [N/m], > 0.
        seabed_z: height of the seabed [m]; an end below it is taken as resting on it.
        axial_stiffness: EA [N]; ``math.inf`` for an inextensible chain.

    Returns:
        The :class:`SegmentSolution`.

    Raises:
        LineSolveError: the segment is taut (inextensible and shorter than its chord), a
            solve did not converge within :data:`MAX_ITERATIONS`, or its equations are
            numerically singular.
    """
    for name, value in (('p_a', p_a), ('p_b', p_b)):
        if not all(math.isfinite(c) for c in value):
            raise LineSolveError(f'segment end {name} = {tuple(value)} is not finite')
    compliance = 0.0 if math.isinf(axial_stiffness) else 1.0 / axial_stiffness
    return make_solution(segment_raw(float(p_a[0]), float(p_a[1]), float(p_a[2]),
                                     float(p_b[0]), float(p_b[1]), float(p_b[2]),
                                     float(length), float(weight), float(seabed_z),
                                     compliance))


def segment_raw(ax, ay, az, bx, by, bz, length, w, seabed_z, c):
    """Return the kernel of :func:`solve_segment` on plain Python floats.

    Args:
        ax, ay, az, bx, by, bz: the end points [m].
        length: unstretched length [m].
        w: weight in water per length [N/m].
        seabed_z: seabed height [m].
        c: axial compliance 1 / EA [1/N] (0: inextensible).

    Returns:
        A plain tuple in the order of :class:`SegmentRaw`.

    Raises:
        LineSolveError: as :func:`solve_segment`.
    """
    if not (math.isfinite(ax) and math.isfinite(ay) and math.isfinite(az)):
        raise LineSolveError(f'segment end p_a = {(ax, ay, az)} is not finite')
    if not (math.isfinite(bx) and math.isfinite(by) and math.isfinite(bz)):
        raise LineSolveError(f'segment end p_b = {(bx, by, bz)} is not finite')
    dx = bx - ax
    dy = by - ay
    span = math.hypot(dx, dy)
    if span > 0.0:
        ex, ey = dx / span, dy / span
    else:
        ex, ey = 1.0, 0.0
    h_a = max(az - seabed_z, 0.0)
    h_b = max(bz - seabed_z, 0.0)
    try:
        if c == 0.0 and h_a <= _ON_SEABED < h_b:  # the anchored segment: _hang etc. inlined
            grounded0 = length - (w * 2.0 * h_b / 2.0) / w
            if grounded0 > 0.0:
                if span <= grounded0:
                    return _slack(0.0, w * 2.0 * h_b / 2.0, span, ex, ey, length, w, c)
                h_star = w * (length * length - h_b * h_b) / (2.0 * h_b)
                # _contact_span(h_star, 0, h_b)
                pull = w * math.sqrt(h_b * h_b + 2.0 * h_star / w * h_b)
                if span <= length + (h_star / w * math.asinh(pull / h_star) - pull / w):
                    return _contact(h_a, h_b, span, ex, ey, h_star, 0, length, w, c)
            return _free(span, bz - az, ex, ey, length, w, c)
        # Hanging straight down from both ends with H = 0.
        p_a0, p_b0 = _hang(h_a, w, c), _hang(h_b, w, c)
        grounded0 = length - (p_a0 + p_b0) / w
        if grounded0 > 0.0 and span <= grounded0:
            return _slack(p_a0, p_b0, span, ex, ey, length, w, c)
        if grounded0 > 0.0:
            h_star, it0 = _contact_limit(h_a, h_b, length, w, c)
            if h_star is None or span <= _contact_span(h_star, h_a, h_b, length, w, c)[0]:
                return _contact(h_a, h_b, span, ex, ey, h_star, it0, length, w, c)
        return _free(span, bz - az, ex, ey, length, w, c)
    except (np.linalg.LinAlgError, ArithmeticError) as err:  # sizes beyond double precision
        raise LineSolveError(f'segment equations are numerically singular (length '
                             f'{length:.6g} m, span {span:.6g} m): {err}') from None


# --- hanging parts rising from a vertex on the seabed (V = 0) to an end ---------------------

def _hang(height, w, c):
    """Vertical pull P [N] of a chain hanging straight from an end ``height`` above seabed."""
    if height <= _ON_SEABED:
        return 0.0
    # height = s + w s^2 c / 2 with s = P / w
    return w * 2.0 * height / (1.0 + math.sqrt(1.0 + 2.0 * w * c * height))


def _rise(pull, htens, w, c):
    """Height [m] and d/dH, d/dP of a part from a seabed vertex to an end pulled by P.

    ``H / w (sqrt(1 + q^2) - 1)`` is evaluated as ``P^2 / (w H (sqrt(1 + q^2) + 1))``: the
    difference loses every digit when P is small against H (a low end under a large tension).
    """
    q = pull / htens
    root = math.sqrt(1.0 + q * q)
    height = pull * pull / w * (1.0 / (htens * (root + 1.0)) + 0.5 * c)
    return height, -q * q / (root * (root + 1.0)) / w, q / root / w + c * pull / w


def _pull_for(height, htens, w, c):
    """Pull P [N] at an end ``height`` above a seabed vertex, for horizontal tension H."""
    if height <= _ON_SEABED:
        return 0.0
    pull = w * math.sqrt(height * height + 2.0 * htens / w * height)  # inextensible
    if c == 0.0:
        return pull
    # both the inextensible pull and the pull of the stretch alone, c P^2 / (2 w) = height,
    # lie above the root; start from the lower one (the other can be far off for large H)
    pull = min(pull, math.sqrt(2.0 * w * height / c))
    for _ in range(MAX_ITERATIONS):  # convex increasing: Newton from above is monotone
        value, _, d_pull = _rise(pull, htens, w, c)
        step = (value - height) / d_pull
        pull -= step
        if abs(step) <= 1e-12 * max(pull, 1.0) or abs(value - height) <= 1e-14 * height:
            return pull
    raise LineSolveError(f'hanging-part solve did not converge (height {height:.6g} m)')


def _contact_span(htens, h_a, h_b, length, w, c):
    """Span X [m] of the seabed regime at H, and dX/dH along it (pulls following H)."""
    span = length + htens * length * c
    d_span = length * c
    for height in (h_a, h_b):
        pull = _pull_for(height, htens, w, c)
        if pull == 0.0:
            continue
        q = pull / htens
        root = math.sqrt(1.0 + q * q)
        ash = math.asinh(q)
        span += htens / w * ash - pull / w
        dx_dh = (ash - q / root) / w
        dx_dp = (1.0 / root - 1.0) / w
        # the rise of this part: dz/dH = dx_dp, dz/dP as in _rise
        d_span += dx_dh - dx_dp * dx_dp / (q / root / w + c * pull / w)
    return span, d_span


def _pull_slope(pull, htens, w, c):
    """dP/dH [-] of a hanging part at fixed end height."""
    if pull == 0.0:
        return 0.0
    _, dz_dh, dz_dp = _rise(pull, htens, w, c)
    return -dz_dh / dz_dp


def _contact_limit(h_a, h_b, length, w, c):
    """Horizontal tension H* [N] at which the grounded length vanishes (None: never)."""
    if h_a <= _ON_SEABED and h_b <= _ON_SEABED:
        return None, 0
    if c == 0.0 and min(h_a, h_b) <= _ON_SEABED:
        height = max(h_a, h_b)  # sqrt(h^2 + 2 a h) = L
        return w * (length * length - height * height) / (2.0 * height), 0
    if c > 0.0:
        # the pulls grow with H towards sqrt(2 w h EA) (the stretch alone reaching h): when
        # even those cannot lift the whole chain, part of it always rests on the seabed
        top = sum(math.sqrt(2.0 * w * h / c) for h in (h_a, h_b) if h > _ON_SEABED)
        if top <= w * length:
            return None, 0

    def excess(htens):
        p_a, p_b = _pull_for(h_a, htens, w, c), _pull_for(h_b, htens, w, c)
        return (p_a + p_b - w * length,
                _pull_slope(p_a, htens, w, c) + _pull_slope(p_b, htens, w, c))

    return _increasing_root(excess, w * length, 'touchdown limit of the seabed regime',
                            tol=1e-12 * w * length)


# --- the three regimes -------------------------------------------------------------------------

def _slack(p_a, p_b, span, ex, ey, length, w, c):
    d_a = -w / (1.0 + c * p_a) if p_a > 0.0 else 0.0
    d_b = w / (1.0 + c * p_b) if p_b > 0.0 else 0.0
    return ('slack', 0.0, -p_a, p_b, length - (p_a + p_b) / w, ex, ey, span,
            (0.0, 0.0, 0.0, 0.0, d_a, 0.0, 0.0, 0.0, d_b), 0)


def _contact(h_a, h_b, span, ex, ey, h_star, iterations, length, w, c):
    if h_a <= _ON_SEABED and h_b <= _ON_SEABED:  # the chain lies straight on the seabed
        if c == 0.0:
            raise LineSolveError(
                f'segment lying on the seabed is taut: span {span:.3f} m > length '
                f'{length:.3f} m')
        htens = (span / length - 1.0) / c
        return ('seabed', htens, 0.0, 0.0, length, ex, ey, span,
                (1.0 / (length * c), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0)
    # the root of contact_span(H) = span, as _increasing_root (Newton safeguarded by bisection)
    tol = 1e-10 * length
    lo = 0.0
    hi = h_star
    x = w * length if h_star is None else 0.5 * h_star  # None: never fully lifted
    asinh, sqrt = math.asinh, math.sqrt
    up_a, up_b = h_a > _ON_SEABED, h_b > _ON_SEABED
    for it in range(MAX_ITERATIONS):
        if c == 0.0:  # _contact_span inlined for an inextensible chain (the same arithmetic)
            value = length
            slope = 0.0
            if up_a:
                pull = w * sqrt(h_a * h_a + 2.0 * x / w * h_a)
                q = pull / x
                root = sqrt(1.0 + q * q)
                ash = asinh(q)
                value += x / w * ash - pull / w
                dx_dp = (1.0 / root - 1.0) / w
                slope += (ash - q / root) / w - dx_dp * dx_dp / (q / root / w)
            if up_b:
                pull = w * sqrt(h_b * h_b + 2.0 * x / w * h_b)
                q = pull / x
                root = sqrt(1.0 + q * q)
                ash = asinh(q)
                value += x / w * ash - pull / w
                dx_dp = (1.0 / root - 1.0) / w
                slope += (ash - q / root) / w - dx_dp * dx_dp / (q / root / w)
        else:
            value, slope = _contact_span(x, h_a, h_b, length, w, c)
        value -= span
        if value < 0.0:
            lo = x
        else:
            hi = x
        if abs(value) <= tol or (hi is not None and hi - lo <= 1e-14 * hi):
            break
        trial = x - value / slope if slope > 0.0 else -1.0
        if abs(trial - x) <= 1e-15 * x:
            break
        if hi is None:
            x = trial if trial > lo else 4.0 * x
        else:
            x = trial if lo < trial < hi else 0.5 * (lo + hi)
    else:
        raise LineSolveError(f'seabed-regime solve did not converge in {MAX_ITERATIONS} '
                             f'iterations')
    htens = x
    p_a, p_b = _pull_for(h_a, htens, w, c), _pull_for(h_b, htens, w, c)
    # Implicit partials of (H, P_a, P_b) w.r.t. (X, z_a, z_b): R = (X_c - X, h_a - ., h_b - .),
    # R_g = -I, so du/dg = R_u^-1. R_u = [[j00, j0a, j0b], [j0a, jaa, 0], [j0b, 0, jbb]] on the
    # ends that hang (the others drop out), inverted through the Schur complement of j00.
    j00 = length * c
    j0a = j0b = 0.0
    jaa = jbb = 1.0
    if p_a != 0.0:
        q = p_a / htens
        root = math.sqrt(1.0 + q * q)
        j00 += (math.asinh(q) - q / root) / w
        j0a = (1.0 / root - 1.0) / w
        jaa = q / root / w + c * p_a / w
    if p_b != 0.0:
        q = p_b / htens
        root = math.sqrt(1.0 + q * q)
        j00 += (math.asinh(q) - q / root) / w
        j0b = (1.0 / root - 1.0) / w
        jbb = q / root / w + c * p_b / w
    ga, gb = j0a / jaa, j0b / jbb  # zero for an end on the seabed
    s = 1.0 / (j00 - ga * j0a - gb * j0b)
    i00 = s
    i0a, i0b = -ga * s, -gb * s
    iaa = (1.0 / jaa if p_a != 0.0 else 0.0) + ga * ga * s
    ibb = (1.0 / jbb if p_b != 0.0 else 0.0) + gb * gb * s
    iab = ga * gb * s
    partials = (i00, i0a, i0b, -i0a, -iaa, -iab, i0b, iab, ibb)
    return ('seabed', htens, -p_a, p_b, length - (p_a + p_b) / w, ex, ey, span, partials,
            iterations + it + 1)


def _free(span, rise, ex, ey, length, w, c):
    chord = math.hypot(span, rise)
    if chord >= length and c == 0.0:
        raise LineSolveError(
            f'segment is taut: chord {chord:.3f} m >= length {length:.3f} m')
    iterations = 0
    start = None
    if chord < length:
        try:
            start = _free_inextensible(span, rise, length, w)
        except LineSolveError:  # taut to rounding
            if c == 0.0:
                raise
    if start is not None:
        htens, v_b, iterations = start
    else:  # elastic and stretched to or beyond its length: start from the straight line
        htens = max((chord / length - 1.0) / c * span / chord, 1e-6 * w * length)
        v_b = htens * rise / max(span, 1e-9) + 0.5 * w * length
    if c > 0.0 or span <= 0.0:
        htens, v_b, it = _free_newton(span, rise, htens, v_b, length, w, c)
        iterations += it
    a, b, d = _free_jacobian(htens, v_b, length, w, c)
    det = a * d - b * b
    i00, i01, i11 = d / det, -b / det, a / det
    # R = (X_f - X, Z_f - (z_b - z_a)): R_g = [[-1, 0, 0], [0, 1, -1]]
    return ('free', htens, v_b - w * length, v_b, 0.0, ex, ey, span,
            (i00, -i01, i01, i01, -i11, i11, i01, -i11, i11), iterations)


def _free_residual(htens, v_b, length, w, c):
    v_a = v_b - w * length
    qa, qb = v_a / htens, v_b / htens
    x = htens / w * (math.asinh(qb) - math.asinh(qa)) + htens * length * c
    z = (htens / w * (math.sqrt(1.0 + qb * qb) - math.sqrt(1.0 + qa * qa))
         + c * (v_b * v_b - v_a * v_a) / (2.0 * w))
    return x, z


def _free_jacobian(htens, v_b, length, w, c):
    """d(X, Z)/d(H, V_b) of a free segment: (dX/dH, dX/dV = dZ/dH, dZ/dV)."""
    qa, qb = (v_b - w * length) / htens, v_b / htens
    ra, rb = math.sqrt(1.0 + qa * qa), math.sqrt(1.0 + qb * qb)
    dx_dh = (math.asinh(qb) - math.asinh(qa) - qb / rb + qa / ra) / w + length * c
    dx_dv = (1.0 / rb - 1.0 / ra) / w
    dz_dv = (qb / rb - qa / ra) / w + length * c
    return dx_dh, dx_dv, dz_dv


def _free_newton(span, rise, htens, v_b, length, w, c):
    htens = max(htens, 1e-9 * w * length)
    for it in range(MAX_ITERATIONS):
        x, z = _free_residual(htens, v_b, length, w, c)
        rx, rz = x - span, z - rise
        # x and z are differences of terms of size H / w: under a huge tension (a short
        # stiff segment pulled beyond its length) rounding alone exceeds 1e-10 L
        if max(abs(rx), abs(rz)) <= 1e-10 * length + 1e-13 * htens / w:
            return htens, v_b, it
        a, b, d = _free_jacobian(htens, v_b, length, w, c)
        det = a * d - b * b
        step0 = (d * rx - b * rz) / det
        step1 = (a * rz - b * rx) / det
        scale = 1.0
        while htens - scale * step0 <= 0.0:
            scale *= 0.5
        htens -= scale * step0
        v_b -= scale * step1
    raise LineSolveError(f'free-segment solve did not converge (span {span:.6g} m)')


def _increasing_root(fun, guess, what, tol, hi=None):
    """Root of an increasing function on (0, inf) by Newton safeguarded with bisection.

    Args:
        fun: x -> (value, slope), increasing in x, negative near 0.
        guess: starting point (> 0).
        what: name of the solve for the error message.
        hi: a known point where fun >= 0, if any.
        tol: absolute tolerance on the value.

    Returns:
        (root, iterations).
    """
    lo = 0.0
    x = guess
    for it in range(MAX_ITERATIONS):
        value, slope = fun(x)
        if value < 0.0:
            lo = x
        else:
            hi = x
        if abs(value) <= tol or (hi is not None and hi - lo <= 1e-14 * hi):
            return x, it + 1
        trial = x - value / slope if slope > 0.0 else -1.0
        if abs(trial - x) <= 1e-15 * x:
            return x, it + 1
        if hi is None:
            x = trial if trial > lo else 4.0 * x
        else:
            x = trial if lo < trial < hi else 0.5 * (lo + hi)
    raise LineSolveError(f'{what} did not converge in {MAX_ITERATIONS} iterations')


def _free_inextensible(span, rise, length, weight):
    """Closed-form inextensible catenary through (0, 0) and (span, rise); returns (H, V_b, it).

    With t = X / (2a): sinh(t) / t = sqrt(L^2 - Z^2) / X, monotone in t, solved by Newton on
    its logarithm; then V_b = w (L + Z coth t) / 2.
    """
    if span <= 0.0:  # hanging vertically: a tiny H keeps the Newton polish regular
        return 1e-9 * weight * length, 0.5 * weight * (length + rise), 0
    ratio = math.sqrt(max((length - rise) * (length + rise), 0.0)) / span
    if not ratio > 1.0:  # the chord equals the length to rounding: no sag left
        raise LineSolveError(f'segment is taut: chord {math.hypot(span, rise):.3f} m >= '
                             f'length {length:.3f} m')
    target = math.log(ratio)
    t = math.sqrt(6.0 * target) if target < 0.5 else target + math.log(2.0 * target + 1.0)
    log, sinh, tanh = math.log, math.sinh, math.tanh
    for it in range(MAX_ITERATIONS):
        if 1e-2 <= t <= 20.0:  # _log_sinhc's main branch, inlined
            g, dg = log(sinh(t) / t), 1.0 / tanh(t) - 1.0 / t
        else:
            g, dg = _log_sinhc(t)
        step = (g - target) / dg
        t_new = t - step
        t = t_new if t_new > 0.0 else 0.5 * t
        if abs(step) <= 1e-14 * max(t, 1e-300) or abs(g - target) <= 1e-15:
            break
    else:
        raise LineSolveError('free-segment shape solve did not converge')
    a = span / (2.0 * t)
    return weight * a, 0.5 * weight * (length + rise / math.tanh(t)), it + 1


def _log_sinhc(t):
    """ln(sinh t / t) and its derivative coth t - 1/t, accurate for small and large t."""
    if t < 1e-2:
        t2 = t * t
        return (t2 / 6.0 - t2 * t2 / 180.0 + t2 * t2 * t2 / 2835.0,
                t / 3.0 - t2 * t / 45.0 + 2.0 * t2 * t2 * t / 945.0)
    if t > 20.0:
        return (t - math.log(2.0 * t) + math.log1p(-math.exp(-2.0 * t)),
                1.0 / math.tanh(t) - 1.0 / t)
    return math.log(math.sinh(t) / t), 1.0 / math.tanh(t) - 1.0 / t

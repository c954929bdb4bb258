# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The straightforward implementation of the model's hot paths, kept as the reference.

The package's fast paths (:mod:`moor_ros.model.lines.catenary`, :mod:`moor_ros.model.system`)
restructure these computations for speed; `test/test_model_fast_paths.py` checks that both agree.
It lives beside the tests, not in the package: it is slow on purpose (one numpy object per segment,
line-drag shape partials by central differences of the whole system).
"""

import math

from moor_ros.model.errors import LineSolveError
from moor_ros.model.lines.catenary import _ON_SEABED, MAX_ITERATIONS, SegmentSolution
from moor_ros.model.lines.drag.morison import quadratic_drag, segment_drag
from moor_ros.model.lines.line import Line, LineSolution
from moor_ros.model.system import Evaluation, MooringSystem
import numpy as np


def solve_line_reference(line: Line, buoy_attachments, fairlead_position,
                         seabed_z: float) -> LineSolution:
    """:func:`moor_ros.model.lines.line.solve_line` on :func:`solve_segment_reference`."""
    nodes = np.vstack((np.asarray(line.anchor, dtype=float).reshape(1, 3),
                       np.asarray(buoy_attachments, dtype=float).reshape(-1, 3),
                       np.asarray(fairlead_position, dtype=float).reshape(1, 3)))
    chain = line.chain
    segments = []
    for k, length in enumerate(line.segment_lengths):
        try:
            segments.append(solve_segment_reference(tuple(nodes[k]), tuple(nodes[k + 1]), length,
                                                    chain.weight, seabed_z,
                                                    chain.axial_stiffness))
        except LineSolveError as err:
            raise LineSolveError(f'{line.name} segment {k + 1}: {err}') from None
    return LineSolution(tuple(segments), nodes)


def stiffness_reference(self) -> np.ndarray:
    """:meth:`moor_ros.model.lines.catenary.SegmentSolution.stiffness`, with numpy blocks."""
    ex, ey = self.direction
    e = np.array([ex, ey])
    h = self.horizontal_tension
    dh, dva, dvb = self.partials
    proj = (np.eye(2) - np.outer(e, e)) * (h / self.span if self.span > 0.0 else 0.0)
    dhe_dpb = np.outer(e, e) * dh[0] + proj  # d(H e)/d(p_b xy)
    k = np.zeros((6, 6))
    # force on a: (H e, V_a)
    k[0:2, 3:5] = dhe_dpb
    k[0:2, 0:2] = -dhe_dpb
    k[0:2, 2] = e * dh[1]
    k[0:2, 5] = e * dh[2]
    k[2, 3:5] = dva[0] * e
    k[2, 0:2] = -dva[0] * e
    k[2, 2] = dva[1]
    k[2, 5] = dva[2]
    # force on b: (-H e, -V_b)
    k[3:5, :] = -k[0:2, :]
    k[5, 3:5] = -dvb[0] * e
    k[5, 0:2] = dvb[0] * e
    k[5, 2] = -dvb[1]
    k[5, 5] = -dvb[2]
    return k


def solve_segment_reference(p_a, p_b, length: float, weight: float, seabed_z: float,
                            axial_stiffness: float = math.inf) -> SegmentSolution:
    """Solve one catenary segment between two end points (reference of ``solve_segment``).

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
    dx = p_b[0] - p_a[0]
    dy = p_b[1] - p_a[1]
    span = math.hypot(dx, dy)
    direction = (dx / span, dy / span) if span > 0.0 else (1.0, 0.0)
    h_a = max(p_a[2] - seabed_z, 0.0)
    h_b = max(p_b[2] - seabed_z, 0.0)
    seg = _Segment(length, weight, axial_stiffness)
    for name, value in (('p_a', p_a), ('p_b', p_b)):
        if not all(math.isfinite(c) for c in value):
            raise LineSolveError(f'segment end {name} = {tuple(value)} is not finite')
    try:
        # Hanging straight down from both ends with H = 0.
        p_a0, p_b0 = seg.hang(h_a), seg.hang(h_b)
        grounded0 = length - (p_a0 + p_b0) / weight
        if grounded0 > 0.0 and span <= grounded0:
            return seg.slack(h_a, h_b, p_a0, p_b0, span, direction)
        if grounded0 > 0.0:
            h_star, it0 = seg.contact_limit(h_a, h_b)
            if h_star is None or span <= seg.contact_span(h_star, h_a, h_b)[0]:
                return seg.contact(h_a, h_b, span, direction, h_star, it0)
        return seg.free(span, p_b[2] - p_a[2], direction)
    except (np.linalg.LinAlgError, ArithmeticError) as err:  # sizes beyond double precision
        raise LineSolveError(f'segment equations are numerically singular (length '
                             f'{length:.6g} m, span {span:.6g} m): {err}') from None


class _Segment:
    """The equations of one segment; internal to :func:`solve_segment`."""

    def __init__(self, length, weight, axial_stiffness):
        self.length = length
        self.weight = weight
        self.ea = axial_stiffness
        self.compliance = 0.0 if math.isinf(axial_stiffness) else 1.0 / axial_stiffness

    # --- hanging parts rising from a vertex on the seabed (V = 0) to an end -------------------

    def hang(self, height):
        """Vertical pull P [N] of a chain hanging straight from an end ``height`` above seabed."""
        if height <= _ON_SEABED:
            return 0.0
        w, c = self.weight, self.compliance
        # height = s + w s^2 c / 2 with s = P / w
        return w * 2.0 * height / (1.0 + math.sqrt(1.0 + 2.0 * w * c * height))

    def rise(self, pull, htens):
        """Height [m] and d/dH, d/dP of a part from a seabed vertex to an end pulled by P."""
        w, c = self.weight, self.compliance
        q = pull / htens
        root = math.sqrt(1.0 + q * q)
        height = htens / w * (root - 1.0) + c * pull * pull / (2.0 * w)
        return height, (1.0 / root - 1.0) / w, q / root / w + c * pull / w

    def pull_for(self, height, htens):
        """Pull P [N] at an end ``height`` above a seabed vertex, for horizontal tension H."""
        if height <= _ON_SEABED:
            return 0.0
        w = self.weight
        pull = w * math.sqrt(height * height + 2.0 * htens / w * height)  # inextensible
        if self.compliance == 0.0:
            return pull
        # both the inextensible pull and the pull of the stretch alone, c P^2 / (2 w) = height,
        # lie above the root; start from the lower one (the other can be far off for large H)
        pull = min(pull, math.sqrt(2.0 * w * height / self.compliance))
        for _ in range(MAX_ITERATIONS):  # convex increasing: Newton from above is monotone
            value, _, d_pull = self.rise(pull, htens)
            step = (value - height) / d_pull
            pull -= step
            if abs(step) <= 1e-12 * max(pull, 1.0):
                return pull
        raise LineSolveError(f'hanging-part solve did not converge (height {height:.6g} m)')

    def contact_span(self, htens, h_a, h_b):
        """Span X [m] of the seabed regime at H, and dX/dH along it (pulls following H)."""
        w, c, length = self.weight, self.compliance, self.length
        span = length + htens * length * c
        d_span = length * c
        for height in (h_a, h_b):
            pull = self.pull_for(height, htens)
            if pull == 0.0:
                continue
            q = pull / htens
            root = math.sqrt(1.0 + q * q)
            span += htens / w * math.asinh(q) - pull / w
            dx_dh = (math.asinh(q) - q / root) / w
            dx_dp = (1.0 / root - 1.0) / w
            _, dz_dh, dz_dp = self.rise(pull, htens)
            d_span += dx_dh - dx_dp * dz_dh / dz_dp
        return span, d_span

    def pull_slope(self, pull, htens):
        """dP/dH [-] of a hanging part at fixed end height."""
        if pull == 0.0:
            return 0.0
        _, dz_dh, dz_dp = self.rise(pull, htens)
        return -dz_dh / dz_dp

    def contact_limit(self, h_a, h_b):
        """Horizontal tension H* [N] at which the grounded length vanishes (None: never)."""
        w, length = self.weight, self.length
        if h_a <= _ON_SEABED and h_b <= _ON_SEABED:
            return None, 0
        if self.compliance == 0.0 and min(h_a, h_b) <= _ON_SEABED:
            height = max(h_a, h_b)  # sqrt(h^2 + 2 a h) = L
            return w * (length * length - height * height) / (2.0 * height), 0
        if self.compliance > 0.0:
            # the pulls grow with H towards sqrt(2 w h EA) (the stretch alone reaching h): when
            # even those cannot lift the whole chain, part of it always rests on the seabed
            top = sum(math.sqrt(2.0 * w * h / self.compliance) for h in (h_a, h_b)
                      if h > _ON_SEABED)
            if top <= w * length:
                return None, 0

        def excess(htens):
            p_a, p_b = self.pull_for(h_a, htens), self.pull_for(h_b, htens)
            return (p_a + p_b - w * length,
                    self.pull_slope(p_a, htens) + self.pull_slope(p_b, htens))

        return _increasing_root(excess, w * length, 'touchdown limit of the seabed regime',
                                tol=1e-12 * w * length)

    # --- the three regimes ---------------------------------------------------------------------

    def slack(self, h_a, h_b, p_a, p_b, span, direction):
        w, c = self.weight, self.compliance
        partials = np.zeros((3, 3))
        if p_a > 0.0:
            partials[1, 1] = -w / (1.0 + c * p_a)
        if p_b > 0.0:
            partials[2, 2] = w / (1.0 + c * p_b)
        return SegmentSolution('slack', 0.0, -p_a, p_b, self.length - (p_a + p_b) / w,
                               direction, span, partials, 0)

    def contact(self, h_a, h_b, span, direction, h_star, iterations):
        w, c, length = self.weight, self.compliance, self.length
        if h_a <= _ON_SEABED and h_b <= _ON_SEABED:  # the chain lies straight on the seabed
            if c == 0.0:
                raise LineSolveError(
                    f'segment lying on the seabed is taut: span {span:.3f} m > length '
                    f'{length:.3f} m')
            htens = (span / length - 1.0) / c
            partials = np.zeros((3, 3))
            partials[0, 0] = 1.0 / (length * c)
            return SegmentSolution('seabed', htens, 0.0, 0.0, length, direction, span,
                                   partials, 0)
        htens, it = _increasing_root(
            lambda hh: _shift(self.contact_span(hh, h_a, h_b), span),
            w * length if h_star is None else 0.5 * h_star,  # None: never fully lifted
            'seabed-regime solve', tol=1e-10 * length, hi=h_star)
        p_a, p_b = self.pull_for(h_a, htens), self.pull_for(h_b, htens)
        # Implicit partials of (H, P_a, P_b) w.r.t. (X, z_a, z_b): R = (X_c - X, h_a - ., h_b - .)
        jac = np.zeros((3, 3))
        jac[0, 0] = length * c
        active = [0]
        for k, pull in ((1, p_a), (2, p_b)):
            if pull == 0.0:
                continue
            active.append(k)
            q = pull / htens
            root = math.sqrt(1.0 + q * q)
            jac[0, 0] += (math.asinh(q) - q / root) / w
            jac[0, k] = (1.0 / root - 1.0) / w
            _, jac[k, 0], jac[k, k] = self.rise(pull, htens)
        sub = np.ix_(active, active)
        du = np.zeros((3, 3))
        du[sub] = np.linalg.inv(jac[sub])  # R_g = -I, so du/dg = R_u^-1
        partials = np.array([du[0], -du[1], du[2]])
        return SegmentSolution('seabed', htens, -p_a, p_b, length - (p_a + p_b) / w,
                               direction, span, partials, iterations + it)

    def free(self, span, rise, direction):
        w, c, length = self.weight, self.compliance, self.length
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
            htens, v_b, it = self._free_newton(span, rise, htens, v_b)
            iterations += it
        jac = self._free_jacobian(htens, v_b)
        inv = np.linalg.inv(jac)
        # R = (X_f - X, Z_f - (z_b - z_a)): R_g = [[-1, 0, 0], [0, 1, -1]]
        du = np.column_stack((inv[:, 0], -inv[:, 1], inv[:, 1]))
        partials = np.array([du[0], du[1], du[1]])
        return SegmentSolution('free', htens, v_b - w * length, v_b, 0.0, direction, span,
                               partials, iterations)

    def _free_residual(self, htens, v_b):
        w, c, length = self.weight, self.compliance, self.length
        v_a = v_b - w * length
        qa, qb = v_a / htens, v_b / htens
        x = htens / w * (math.asinh(qb) - math.asinh(qa)) + htens * length * c
        z = (htens / w * (math.sqrt(1.0 + qb * qb) - math.sqrt(1.0 + qa * qa))
             + c * (v_b * v_b - v_a * v_a) / (2.0 * w))
        return x, z

    def _free_jacobian(self, htens, v_b):
        w, c, length = self.weight, self.compliance, self.length
        qa, qb = (v_b - w * length) / htens, v_b / htens
        ra, rb = math.sqrt(1.0 + qa * qa), math.sqrt(1.0 + qb * qb)
        dx_dh = (math.asinh(qb) - math.asinh(qa) - qb / rb + qa / ra) / w + length * c
        dx_dv = (1.0 / rb - 1.0 / ra) / w
        dz_dv = (qb / rb - qa / ra) / w + length * c
        return np.array([[dx_dh, dx_dv], [dx_dv, dz_dv]])

    def _free_newton(self, span, rise, htens, v_b):
        length = self.length
        htens = max(htens, 1e-9 * self.weight * length)
        for it in range(MAX_ITERATIONS):
            x, z = self._free_residual(htens, v_b)
            rx, rz = x - span, z - rise
            # x and z are differences of terms of size H / w: under a huge tension (a short
            # stiff segment pulled beyond its length) rounding alone exceeds 1e-10 L
            if max(abs(rx), abs(rz)) <= 1e-10 * length + 1e-13 * htens / self.weight:
                return htens, v_b, it
            step = np.linalg.solve(self._free_jacobian(htens, v_b), [rx, rz])
            scale = 1.0
            while htens - scale * step[0] <= 0.0:
                scale *= 0.5
            htens -= scale * step[0]
            v_b -= scale * step[1]
        raise LineSolveError(f'free-segment solve did not converge (span {span:.6g} m)')


def _shift(value_slope, target):
    return value_slope[0] - target, value_slope[1]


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
    for it in range(MAX_ITERATIONS):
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


class ReferenceSystem(MooringSystem):
    """:class:`~moor_ros.model.system.MooringSystem` evaluated the straightforward way."""

    def solve_lines(self, x: np.ndarray):
        """Line solutions at state x; raises LineSolveError when a segment cannot be solved."""
        fair = self.fairlead_positions(x)
        att = self.attachments(x)
        return tuple(solve_line_reference(line, att[self.buoy_start[i]:self.buoy_start[i]
                                                    + len(line.buoys)], fair[i], self.seabed_z)
                     for i, line in enumerate(self.lines)), fair

    def rates(self, x) -> np.ndarray:
        """f(x), the state derivative."""
        return self.evaluate(np.asarray(x, dtype=float), jacobian=False).rates

    def jacobian(self, x) -> np.ndarray:
        """J = df/dx at x (analytic; line drag's shape dependence by central differences)."""
        return self.evaluate(np.asarray(x, dtype=float), jacobian=True).jacobian

    def evaluate(self, x: np.ndarray, jacobian: bool = True, static: bool = False) -> Evaluation:
        """Compute f(x) and, if asked, J(x).

        Args:
            x: state.
            jacobian: also compute J.
            static: x is at rest in the current and only the static balance is wanted (its
                value, and J along at-rest states). In ``motion`` line-drag mode the line drag
                then vanishes identically, so it is skipped; J's velocity columns are then
                incomplete, so do not use it for stability.
        """
        n = self.dimension
        u, v, r, _, _, psi = x[:6]
        c, s = math.cos(psi), math.sin(psi)
        sols, fair = self.solve_lines(x)
        f = np.zeros(n)
        jac = np.zeros((n, n)) if jacobian else None
        body = np.array(self.external, dtype=float)  # (X, Y, N) on the vessel
        dbody = np.zeros((3, n)) if jacobian else None
        buoy_force = np.zeros((self.n_buoys, 3))
        dbuoy = np.zeros((self.n_buoys, 3, n)) if jacobian else None
        self._add_line_forces(sols, fair, x, body, dbody, buoy_force, dbuoy)
        if self.scenario.line_drag == 'current' or (self.scenario.line_drag == 'motion'
                                                    and not static):
            self._add_line_drag(sols, x, body, dbody, buoy_force, dbuoy)
            if jacobian:
                self._add_line_drag_shape_partials(x, dbody, dbuoy, self._line_drag_moves(x))
        # hull
        hx, hy, hn = self.hull_model.forces(u, v, r)  # the scenario's model
        body += (hx, hy, hn)
        f[0] = (body[0] + self.mass_sway * v * r) / self.mass_surge
        f[1] = (body[1] - self.mass_surge * u * r) / self.mass_sway
        f[2] = body[2] / self.inertia
        f[3] = u * c - v * s + self.current[0]
        f[4] = u * s + v * c + self.current[1]
        f[5] = r
        vel = x[6:].reshape(-1, 6)[:, :3]
        for j in range(self.n_buoys):
            drag, ddrag = quadratic_drag(self.buoy_drag[j], self.current - vel[j])
            total = buoy_force[j] + drag
            total[2] += self.net_buoyancy[j]
            row = 6 + 6 * j
            f[row:row + 3] = total / self.buoy_mass[j]
            f[row + 3:row + 6] = vel[j]
            if jacobian:
                dbuoy[j][:, row:row + 3] -= ddrag
                jac[row:row + 3] = dbuoy[j] / self.buoy_mass[j]
                jac[row + 3:row + 6, row:row + 3] = np.eye(3)
        if jacobian:
            dbody[:, 0:3] += self.hull_model.jacobian(u, v, r)
            jac[0] = dbody[0] / self.mass_surge
            jac[0, 1] += self.mass_sway * r / self.mass_surge
            jac[0, 2] += self.mass_sway * v / self.mass_surge
            jac[1] = dbody[1] / self.mass_sway
            jac[1, 0] -= self.mass_surge * r / self.mass_sway
            jac[1, 2] -= self.mass_surge * u / self.mass_sway
            jac[2] = dbody[2] / self.inertia
            jac[3, 0:2] = (c, -s)
            jac[3, 5] = -u * s - v * c
            jac[4, 0:2] = (s, c)
            jac[4, 5] = u * c - v * s
            jac[5, 2] = 1.0
        return Evaluation(f, jac, sols, fair)

    # --- pieces -----------------------------------------------------------------------------

    def _body_map(self, psi, fairlead):
        """B with (X, Y, N) = B F for an inertial force F at a body-frame fairlead; and dB/dpsi."""
        c, s = math.cos(psi), math.sin(psi)
        fx, fy = fairlead[0], fairlead[1]
        b = np.array([[c, s, 0.0], [-s, c, 0.0], [-fx * s - fy * c, fx * c - fy * s, 0.0]])
        db = np.array([[-s, c, 0.0], [-c, -s, 0.0], [-fx * c + fy * s, -fx * s - fy * c, 0.0]])
        return b, db

    def _fairlead_partials(self, psi, fairlead):
        """d(inertial fairlead position)/d(x, y, psi), 3x3."""
        c, s = math.cos(psi), math.sin(psi)
        fx, fy = fairlead[0], fairlead[1]
        return np.array([[1.0, 0.0, -fx * s - fy * c], [0.0, 1.0, fx * c - fy * s],
                         [0.0, 0.0, 0.0]])

    def _node_columns(self, i, line):
        """State columns of the positions of each node of line i (None for the anchor)."""
        cols = [None]
        for k in range(len(line.buoys)):
            j = self.buoy_start[i] + k
            cols.append(self.buoy_columns(j))
        cols.append('vessel')
        return cols

    def _add_line_forces(self, sols, fair, x, body, dbody, buoy_force, dbuoy):
        psi = x[5]
        for i, (line, sol) in enumerate(zip(self.lines, sols)):
            forces = sol.node_forces()
            b, db = self._body_map(psi, line.fairlead)
            body += b @ forces[-1]
            nb = len(line.buoys)
            start = self.buoy_start[i]
            buoy_force[start:start + nb] += forces[1:-1]
            if dbody is None:
                continue
            k = _node_stiffness(sol)
            pf = self._fairlead_partials(psi, line.fairlead)
            cols = self._node_columns(i, line)
            for m in range(1, nb + 2):  # force on node m
                rows = k[3 * m:3 * m + 3]
                d = np.zeros((3, self.dimension))
                for mm, col in enumerate(cols):
                    if col is None:
                        continue
                    block = rows[:, 3 * mm:3 * mm + 3]
                    if col == 'vessel':
                        d[:, 3:6] += block @ pf
                    else:
                        d[:, col] += block
                if m == nb + 1:
                    dbody += b @ d
                    dbody[:, 5] += db @ forces[-1]
                else:
                    dbuoy[start + m - 1] += d

    def _node_velocities(self, x, line, i):
        """Velocities of the nodes of line i [m/s] and d(fairlead velocity)/d(u, v, r)."""
        u, v, r, _, _, psi = x[:6]
        c, s = math.cos(psi), math.sin(psi)
        fx, fy, _ = line.fairlead
        rel = np.array([u - r * fy, v + r * fx])
        rot = np.array([[c, -s], [s, c]])
        v_fair = self.current + np.append(rot @ rel, 0.0)
        dv_fair = np.zeros((3, 3))
        dv_fair[0:2, 0] = rot[:, 0]
        dv_fair[0:2, 1] = rot[:, 1]
        dv_fair[0:2, 2] = rot @ np.array([-fy, fx])
        vel = x[6:].reshape(-1, 6)[:, :3]
        start = self.buoy_start[i]
        nodes = [np.zeros(3)] + [vel[start + k] for k in range(len(line.buoys))] + [v_fair]
        return nodes, dv_fair

    def _add_line_drag(self, sols, x, body, dbody, buoy_force, dbuoy):
        psi = x[5]
        mode = self.scenario.line_drag
        for i, (line, sol) in enumerate(zip(self.lines, sols)):
            nodes, dv_fair = self._node_velocities(x, line, i)
            nb = len(line.buoys)
            start = self.buoy_start[i]
            b, _ = self._body_map(psi, line.fairlead)
            # velocity columns of each node: None (anchor), a buoy's velocity, or the vessel
            vcols = [None] + [slice(6 + 6 * (start + k), 6 + 6 * (start + k) + 3)
                              for k in range(nb)] + ['vessel']
            for k, seg in enumerate(sol.segments):
                f_a, f_b, dd = segment_drag(seg, line.segment_lengths[k], line.chain, self.rho,
                                            self.current, nodes[k], nodes[k + 1], mode,
                                            derivative=dbody is not None)
                for end, force in ((k, f_a), (k + 1, f_b)):
                    d = None
                    if dbody is not None:
                        d = np.zeros((3, self.dimension))
                        for other, block in ((k, dd[end - k][0]), (k + 1, dd[end - k][1])):
                            col = vcols[other]
                            if col is None:
                                continue
                            if col == 'vessel':
                                d[:, 0:3] += block @ dv_fair
                            else:
                                d[:, col] += block
                    if end == nb + 1:
                        body += b @ force
                        if d is not None:
                            dbody += b @ d
                    elif end > 0:
                        buoy_force[start + end - 1] += force
                        if d is not None:
                            dbuoy[start + end - 1] += d

    def _line_drag_moves(self, x):
        """Return False in ``motion`` mode when no node moves relative to the ground."""
        if self.scenario.line_drag == 'current':
            return True
        return bool(np.any(x[0:3] != self._still_velocity(x)) or
                    np.any(x[6:].reshape(-1, 6)[:, :3] != 0.0))

    def _still_velocity(self, x):
        rel, _ = self.relative_velocity(x[5])
        return np.array([rel[0], rel[1], 0.0])

    def _line_drag_only(self, x):
        body = np.zeros(3)
        buoy_force = np.zeros((self.n_buoys, 3))
        sols, _ = self.solve_lines(x)
        self._add_line_drag(sols, x, body, None, buoy_force, None)
        return body, buoy_force

    def _add_line_drag_shape_partials(self, x, dbody, dbuoy, moving):
        """Central differences of the line drag in the position columns (shape dependence).

        When nothing moves relative to the ground in ``motion`` mode the drag is zero for every
        shape, so only the heading column (which turns the water-relative velocity) is left.
        """
        cols = [5]
        if moving:
            cols += [3, 4] + [6 + 6 * j + k for j in range(self.n_buoys) for k in (3, 4, 5)]
        for col in cols:
            step = 1e-4 if col == 5 else 1e-2
            xp, xm = x.copy(), x.copy()
            xp[col] += step
            xm[col] -= step
            bp, fp = self._line_drag_only(xp)
            bm, fm = self._line_drag_only(xm)
            dbody[:, col] += (bp - bm) / (2.0 * step)
            dbuoy[:, :, col] += (fp - fm) / (2.0 * step)


def _node_stiffness(sol):
    n = len(sol.nodes)
    k = np.zeros((3 * n, 3 * n))
    for i, seg in enumerate(sol.segments):
        k[3 * i:3 * i + 6, 3 * i:3 * i + 6] += stiffness_reference(seg)
    return k

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Catastrophe sets: where the principal equilibrium changes region in a design plane.

The sets of docs/model.md §7.

A plane is two canonical parameters (default buoy diameter x suspended length) at one water
depth. The principal equilibrium is followed continuously over a grid (Newton from the
neighbour's equilibrium, the parameter step halved when Newton fails or lands far away), every
node classified by its eigenvalues. Where the sign of a test function changes along a grid line
(det J for static loss, the bialternate product for dynamic loss, see :mod:`.stability`) the
crossing is located by bracketed root finding, and from each crossing the boundary curve is
continued through the plane by a predictor-corrector.

Coordinates inside the solver are scaled to the unit square, ``s`` along x and ``t`` along y.
This module holds the plane, its points and the solver; :mod:`moor_ros.model.catastrophe.plan`
splits a whole set into tasks, runs them and assembles the curves and the region shares.
"""

from dataclasses import dataclass, field
import math

from moor_ros.model.equilibrium import find_equilibrium, newton
from moor_ros.model.errors import CatastropheError, ModelError, one_line
from moor_ros.model.parameters import attachment_limit, CANONICAL, PARAMETERS
from moor_ros.model.scenario import apply_overrides, parse
from moor_ros.model.stability import analyse, hopf_test, is_real, static_test, unstable_counts
from moor_ros.model.system import MooringSystem
import numpy as np

KINDS = ('static', 'dynamic')
MAX_JUMP = 25.0  # [m] largest vessel displacement accepted in one continuation step
MAX_TURN = 0.1  # [rad] largest heading change accepted in one continuation step
MAX_HALVINGS = 5  # parameter-step halvings of one continuation step
POINT_FAILURES = (ModelError, ValueError, ArithmeticError)
"""What a model failure at one point of a study raises: a line without a solution
(LineSolveError), a scenario the value makes invalid or whose anchors cannot be placed
(ScenarioError), a singular matrix (numpy's LinAlgError is a ValueError), an overflow. A study
(catastrophe set, sensitivity, distances) makes it that point's result, with the reason, and
goes on."""
NO_REGION = 'none'
"""The region of a study point without an equilibrium (a model failure or no convergence)."""


def failure_reason(error: BaseException) -> str:
    """Return the one-line reason of a model failure (the type named when not the model's)."""
    return one_line(error, named=not isinstance(error, ModelError))


@dataclass(frozen=True)
class Axis:
    """One design parameter swept from ``minimum`` to ``maximum`` in ``count`` grid values.

    Attributes:
        name: canonical parameter name (see :data:`moor_ros.model.parameters.CANONICAL`).
        minimum: first value [unit of the parameter, see :mod:`.parameters`].
        maximum: last value, > minimum.
        count: number of grid values, >= 2.
    """

    name: str
    minimum: float
    maximum: float
    count: int

    def __post_init__(self):
        """Check the name, the range and the count (:class:`CatastropheError`)."""
        if self.name not in CANONICAL:
            raise CatastropheError(f'axis parameter {self.name!r}: must be one of '
                                   f'{", ".join(CANONICAL)}')
        for key in ('minimum', 'maximum'):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise CatastropheError(f'{self.name} {key} = {value!r}: must be a finite number')
        if not self.minimum < self.maximum:
            raise CatastropheError(f'{self.name} range {self.minimum:g}..{self.maximum:g}: '
                                   f'minimum must be below maximum')
        if isinstance(self.count, bool) or not isinstance(self.count, int) \
                or not 2 <= self.count <= 1001:
            raise CatastropheError(f'{self.name} count = {self.count!r}: must be an integer '
                                   f'in 2..1001')

    @property
    def unit(self) -> str:
        """Unit of the parameter."""
        return PARAMETERS[self.name].unit

    def value(self, scaled: float) -> float:
        """Parameter value at a scaled coordinate in [0, 1]."""
        return self.minimum + scaled * (self.maximum - self.minimum)

    def grid(self) -> np.ndarray:
        """Return the scaled grid coordinates, shape (count,)."""
        return np.linspace(0.0, 1.0, self.count)


@dataclass(frozen=True, eq=False)
class PlaneSpec:
    """One catastrophe set to compute: a scenario at one depth over the plane x * y.

    Attributes:
        label: name of the scenario (for output).
        raw: the raw scenario dictionary, with any ``--set`` overrides already applied.
        depth: water depth [m], or None to keep the scenario's (or when an axis is the depth).
        x: the horizontal axis.
        y: the vertical axis.
        tolerance: accuracy of located boundary points, as a fraction of each axis span.
    """

    label: str
    raw: dict = field(repr=False)
    depth: float
    x: Axis
    y: Axis
    tolerance: float = 2e-4

    def __post_init__(self):
        """Check the axes against each other and the plane's corners against the scenario."""
        if self.x.name == self.y.name:
            raise CatastropheError(f'x and y are both {self.x.name}: choose two parameters')
        if self.depth is not None and 'water_depth' in (self.x.name, self.y.name):
            raise CatastropheError('water_depth is an axis: give no separate depths')
        if not 0.0 < self.tolerance < 0.01:
            raise CatastropheError(f'tolerance = {self.tolerance!r}: must lie in (0, 0.01)')
        for axis in (self.x, self.y):
            if axis.name == 'suspended_length':
                self._check_attachments(axis)
        for s in (0.0, 1.0):
            for t in (0.0, 1.0):
                parse(apply_overrides(self.raw, self.overrides(s, t)))

    def _check_attachments(self, axis):
        """Refuse a suspended-length range that would move a buoy off its line.

        The range is refused (not clipped: the user chose it) when its maximum would put a
        line's anchor-nearest buoy on or past the anchor end
        (:func:`.parameters.attachment_limit`).
        """
        limit, why = attachment_limit(parse(self.raw).lines)
        if limit is not None and axis.maximum >= limit:
            raise CatastropheError(
                f'{axis.name} range {axis.minimum:g}..{axis.maximum:g} {axis.unit}: the maximum '
                f'must stay below {limit:g} {axis.unit} ({why})')

    def overrides(self, s: float, t: float) -> dict:
        """Canonical overrides at scaled coordinates (s, t)."""
        out = {} if self.depth is None else {'water_depth': self.depth}
        out[self.x.name] = self.x.value(s)
        out[self.y.name] = self.y.value(t)
        return out

    def values(self, s: float, t: float) -> tuple:
        """Parameter values at the scaled coordinates (s, t), as a pair (x, y)."""
        return self.x.value(s), self.y.value(t)

    def system(self, s: float, t: float) -> MooringSystem:
        """Return the moored system at scaled coordinates (s, t)."""
        return MooringSystem(parse(apply_overrides(self.raw, self.overrides(s, t))))


@dataclass(frozen=True, eq=False)
class PlanePoint:
    """The principal equilibrium at one point of the plane and its classification.

    Attributes:
        s: scaled x coordinate [-].
        t: scaled y coordinate [-].
        converged: an equilibrium was found (everything below is NaN, the region
            :data:`NO_REGION` and ``reason`` says why, otherwise).
        restarted: continuation failed and the equilibrium was searched from the default start.
        state: the equilibrium state (the last Newton iterate, or None after a model failure).
        region: 'I', 'II', 'III' (:func:`.stability.analyse`) or :data:`NO_REGION`.
        margin: -max Re(lambda) [1/s].
        static_margin: -max Re of the real eigenvalues [1/s].
        dynamic_margin: -max Re of the complex eigenvalues [1/s].
        static_test: :func:`.stability.static_test` [1/s], > 0 on the stable side.
        hopf_test: :func:`.stability.hopf_test` [1/s], > 0 on the stable side.
        unstable_real: number of unstable real eigenvalues.
        unstable_pairs: number of unstable complex pairs.
        eigenvalues: all eigenvalues, largest real part first [1/s].
        reason: why there is no equilibrium, one line ('' when converged).
    """

    s: float
    t: float
    converged: bool
    restarted: bool
    state: np.ndarray = field(repr=False)
    region: str = NO_REGION
    margin: float = math.nan
    static_margin: float = math.nan
    dynamic_margin: float = math.nan
    static_test: float = math.nan
    hopf_test: float = math.nan
    unstable_real: int = -1
    unstable_pairs: int = -1
    eigenvalues: np.ndarray = field(default=None, repr=False)
    reason: str = ''

    def test(self, kind: str) -> float:
        """The test function of a boundary kind ('static' or 'dynamic') [1/s].

        The dynamic one is the dynamic margin (-max Re of the complex eigenvalues), not the
        bialternate determinant: that one changes sign once per pair crossing, so it misses a
        boundary where two pairs cross together (a buoy doublet: symmetric and antisymmetric
        modes of the two forward buoys); the margin crosses zero at the first pair.
        """
        return self.static_test if kind == 'static' else self.dynamic_margin


@dataclass(frozen=True, eq=False)
class BoundaryPoint:
    """A point of a region boundary.

    Attributes:
        s: scaled x coordinate [-].
        t: scaled y coordinate [-].
        kind: 'static' (I <-> II, det J = 0) or 'dynamic' (I <-> III, Hopf).
        eigenvalue: the critical eigenvalue there (real, or the member with Im > 0) [1/s].
        state: the equilibrium state at the nearer end of the final bracket.
        edge: the grid edge ((i0, j0), (i1, j1)) it was found on; None on a traced curve.
    """

    s: float
    t: float
    kind: str
    eigenvalue: complex
    state: np.ndarray = field(repr=False)
    edge: tuple = None


@dataclass(frozen=True, eq=False)
class BoundaryCurve:
    """One traced boundary curve.

    Attributes:
        kind: 'static' or 'dynamic'.
        points: (n, 2) array of (x, y) parameter values along the curve.
        scaled: (n, 2) array of the same points in scaled coordinates.
        closed: the curve closes on itself.
        ends: how each end finished: 'border', 'closed', 'lost' or 'limit'.
    """

    kind: str
    points: np.ndarray
    scaled: np.ndarray = field(repr=False)
    closed: bool
    ends: tuple


class PlaneSolver:
    """Equilibria, classification, boundary location and tracing in one plane.

    Args:
        spec: the plane.

    Attributes:
        evaluations: equilibria solved and classified so far.
        restarts: continuation steps that fell back to the default start so far.
        at: the scaled point (s, t) last asked for (None before the first), for error messages.
    """

    def __init__(self, spec: PlaneSpec):
        self.spec = spec
        self.evaluations = 0
        self.restarts = 0
        self.at = None

    # --- one point ----------------------------------------------------------------------------

    def point(self, s: float, t: float, start=None) -> PlanePoint:
        """Return the principal equilibrium at (s, t).

        Args:
            s: scaled x coordinate [-].
            t: scaled y coordinate [-].
            start: where to continue from: anything with ``s``, ``t`` and an equilibrium
                ``state`` (a :class:`PlanePoint` or :class:`BoundaryPoint`); None (or an
                unconverged point) searches from the default start.
        """
        self.at = (s, t)
        self.evaluations += 1
        try:
            system = self.spec.system(s, t)
        except POINT_FAILURES as err:
            return PlanePoint(s, t, False, False, None, reason=failure_reason(err))
        eq = None
        if start is not None and getattr(start, 'converged', True):
            eq = self._continue(start, s, t, system, MAX_HALVINGS)
        restarted = eq is None and start is not None
        self.restarts += int(restarted)
        try:
            if eq is None:
                eq = find_equilibrium(system)
            if not eq.converged:
                return PlanePoint(s, t, False, restarted, eq.state,
                                  reason=f'no equilibrium: {eq.message}')
            return classify(system, eq.state, s, t, restarted)
        except POINT_FAILURES as err:
            return PlanePoint(s, t, False, restarted, None, reason=failure_reason(err))

    def _continue(self, start, s, t, system, halvings):
        """Newton from ``start``, the step halved on failure; None when continuation fails."""
        try:
            eq = newton(system, start.state)
        except POINT_FAILURES:
            eq = None
        if eq is not None and eq.converged and _close(start.state, eq.state):
            return eq
        if halvings == 0:
            return None
        sm, tm = 0.5 * (start.s + s), 0.5 * (start.t + t)
        try:
            middle = self.spec.system(sm, tm)
        except POINT_FAILURES:
            return None
        mid = self._continue(start, sm, tm, middle, halvings - 1)
        if mid is None:
            return None
        step = _Start(sm, tm, mid.state)
        return self._continue(step, s, t, system, halvings - 1)

    # --- locating a crossing ------------------------------------------------------------------

    def locate(self, a, b, kind: str, edge=None):
        """Return the boundary point of ``kind`` on the segment between points ``a`` and ``b``.

        Regula falsi with the Illinois modification on the test function, continuing each
        equilibrium from the nearer bracket end, until the bracket is shorter than the
        tolerance.

        Returns:
            A :class:`BoundaryPoint`, or None when the test function does not change sign,
            an equilibrium is lost, or the dynamic root is a neutral saddle rather than a Hopf
            point.
        """
        lo, hi = [0.0, a.test(kind), a], [1.0, b.test(kind), b]
        if not (math.isfinite(lo[1]) and math.isfinite(hi[1])) or lo[1] * hi[1] > 0.0:
            return None
        if lo[1] == 0.0 or hi[1] == 0.0:
            end = lo[2] if lo[1] == 0.0 else hi[2]
            return self._boundary(end, end, 0.0, kind, edge)
        length = math.hypot(b.s - a.s, b.t - a.t)
        kept = 0  # -1: lo was replaced last time, +1: hi was
        for _ in range(60):
            width = hi[0] - lo[0]
            if width * length <= self.spec.tolerance:
                break
            tau = (lo[0] * hi[1] - hi[0] * lo[1]) / (hi[1] - lo[1])
            tau = min(max(tau, lo[0] + 0.02 * width), hi[0] - 0.02 * width)
            near = lo[2] if tau - lo[0] <= hi[0] - tau else hi[2]
            p = self.point(a.s + tau * (b.s - a.s), a.t + tau * (b.t - a.t), near)
            if not p.converged:
                return None
            g = p.test(kind)
            if g * lo[1] > 0.0:
                lo = [tau, g, p]
                if kept == -1:
                    hi[1] *= 0.5  # Illinois: hi kept twice in a row
                kept = -1
            else:
                hi = [tau, g, p]
                if kept == 1:
                    lo[1] *= 0.5
                kept = 1
        tau = lo[0] + (hi[0] - lo[0]) * lo[1] / (lo[1] - hi[1])
        return self._boundary(lo[2], hi[2], tau, kind, edge, a, b)

    def _boundary(self, lo, hi, tau, kind, edge, a=None, b=None):
        a, b = a or lo, b or hi
        s, t = a.s + tau * (b.s - a.s), a.t + tau * (b.t - a.t)
        near = lo if math.hypot(lo.s - s, lo.t - t) <= math.hypot(hi.s - s, hi.t - t) else hi
        value = _critical(near.eigenvalues, kind)
        if value is None:
            return None
        return BoundaryPoint(s, t, kind, value, near.state, edge)

    # --- tracing a curve ----------------------------------------------------------------------

    def trace(self, seed: BoundaryPoint, direction: int, step: float, max_points: int = 400):
        """Continue the boundary through ``seed`` in one direction (+1 or -1).

        Predictor along the chord (the gradient of the test function at the seed to start),
        corrector along the normal by :meth:`locate`; the step adapts to how far the corrector
        moved. Where the corrector fails even at the smallest step (the sharp tip of a narrow
        region), the curve is searched on a small circle around the last point, ahead of it.
        Stops at the border of the plane (solving for the point on it), when the curve closes
        on the seed, when it is lost, or after ``max_points``.

        Returns:
            ``(points, end)``: the :class:`BoundaryPoint` s from the seed on, and how the trace
            ended ('border', 'closed', 'lost' or 'limit').
        """
        kind = seed.kind
        h, h_min, h_max = step, step / 16.0, step
        here = self.point(seed.s, seed.t, seed)
        if not here.converged:
            return (seed,), 'lost'
        ds = 0.25 * step if seed.s + 0.25 * step <= 1.0 else -0.25 * step
        dt = 0.25 * step if seed.t + 0.25 * step <= 1.0 else -0.25 * step
        gs = self.point(seed.s + ds, seed.t, here)
        gt = self.point(seed.s, seed.t + dt, here)
        if not (gs.converged and gt.converged):
            return (seed,), 'lost'
        grad = np.array([(gs.test(kind) - here.test(kind)) / ds,
                         (gt.test(kind) - here.test(kind)) / dt])
        if not np.all(np.isfinite(grad)) or not np.any(grad):
            return (seed,), 'lost'
        slope = float(np.linalg.norm(grad))
        normal = grad / slope
        tangent = direction * np.array([-normal[1], normal[0]])
        points = [seed]
        last = here
        while len(points) < max_points:
            p = np.array([points[-1].s, points[-1].t])
            guess = p + h * tangent
            if not np.all((guess >= -1e-12) & (guess <= 1.0 + 1e-12)):
                end = self._border_point(p, tangent, h, kind, last)
                if end is not None:
                    points.append(end)
                return tuple(points), 'border'
            found = self._correct(guess, normal, h, slope, kind, last)
            if found is None and h <= h_min:
                behind = points[-2] if len(points) > 1 else None
                found = self._turn(points[-1], tangent, behind, 4.0 * h_min, kind, last, slope)
                if found is None:
                    return tuple(points), 'lost'
            elif found is None:
                h = max(0.5 * h, h_min)
                continue
            new, slope, last = found
            q = np.array([new.s, new.t])
            moved = abs(float(np.dot(q - guess, normal)))
            chord = q - p
            if np.linalg.norm(chord) < 1e-9:
                return tuple(points), 'lost'
            tangent = chord / np.linalg.norm(chord)
            turned = np.array([-tangent[1], tangent[0]])
            side = last.test(kind) * float(np.dot(turned, (last.s - new.s, last.t - new.t)))
            if side == 0.0:  # the probe sits on the curve: keep the normal's old side
                side = float(np.dot(turned, normal))
            normal = turned if side > 0.0 else -turned  # towards the stable (g > 0) side
            points.append(new)
            reach = 0.5 * max(h, float(np.linalg.norm(chord)))
            if len(points) > 3 and segment_distance(seed, p, q) < reach:
                points.append(seed)
                return tuple(points), 'closed'
            h = min(1.5 * h, h_max) if moved < 0.1 * h else (max(0.5 * h, h_min)
                                                             if moved > 0.5 * h else h)
        return tuple(points), 'limit'

    def _correct(self, guess, normal, h, slope, kind, start):
        """Root of the test function on the normal through ``guess``, within +-h."""
        first = self.point(guess[0], guess[1], start)
        if not first.converged:
            return None
        g0 = first.test(kind)
        tol = self.spec.tolerance
        if abs(g0) <= 0.5 * slope * tol:
            found = self._boundary(first, first, 0.0, kind, None)
            return None if found is None else (found, slope, first)
        sigma = -g0 / slope
        sigma = 1.2 * sigma + math.copysign(2.0 * tol, sigma)
        for _ in range(4):
            sigma = float(np.clip(sigma, -h, h))
            q = _clip(guess + sigma * normal)
            other = self.point(q[0], q[1], first)
            if not other.converged:
                return None
            g1 = other.test(kind)
            if g0 * g1 <= 0.0:
                found = self.locate(first, other, kind)
                if found is None:
                    return None
                new_slope = abs(g1 - g0) / max(float(np.linalg.norm(q - guess)), 1e-12)
                return found, (new_slope if new_slope > 0.0 else slope), other
            if abs(sigma) >= h:
                return None
            secant = sigma * g0 / (g0 - g1) if (g0 - g1) * g0 > 0.0 else 2.0 * sigma
            sigma = math.copysign(max(1.2 * abs(secant), 2.0 * abs(sigma)), sigma)
        return None

    def _turn(self, here, tangent, behind, radius, kind, start, slope):
        """Return the curve on a circle around ``here``: the crossing most nearly ahead.

        Of the crossings on the circle, the one nearest the previous curve point ``behind``
        (or straight back) is where the curve came from; the sharp tip of a narrow region
        puts the way on close beside it.
        """
        centre = np.array([here.s, here.t])
        heading = math.atan2(tangent[1], tangent[0])
        back = (math.atan2(behind.t - here.t, behind.s - here.s) if behind is not None
                else heading + math.pi)
        angles = heading + np.linspace(-math.pi, math.pi, 33)[:-1]
        ring = [self.point(*_clip(centre + radius * np.array([math.cos(a), math.sin(a)])),
                           start) for a in angles]
        crossings = []
        for k in range(len(ring)):
            a, b = ring[k], ring[(k + 1) % len(ring)]
            if a.converged and b.converged and a.test(kind) * b.test(kind) <= 0.0:
                middle = angles[k] + math.pi / len(ring)
                crossings.append((abs(math.remainder(middle - back, 2.0 * math.pi)), a, b))
        if len(crossings) < 2:
            return None
        crossings.sort(key=lambda c: c[0])
        ahead = max(crossings[1:], key=lambda c: c[0]) if len(crossings) > 2 else crossings[1]
        found = self.locate(ahead[1], ahead[2], kind)
        return None if found is None else (found, slope, ahead[1])

    def _border_point(self, p, tangent, h, kind, start):
        """Return the curve's end on the border of the unit square, near the exit of the chord."""
        limits = []
        for k in range(2):
            if tangent[k] > 0.0:
                limits.append(((1.0 - p[k]) / tangent[k], k))
            elif tangent[k] < 0.0:
                limits.append((-p[k] / tangent[k], k))
        reach, axis = min(limits)
        exit_point = _clip(p + reach * tangent)
        along = np.zeros(2)
        along[1 - axis] = 1.0
        a = _clip(exit_point - h * along)
        b = _clip(exit_point + h * along)
        pa = self.point(a[0], a[1], start)
        pb = self.point(b[0], b[1], pa if pa.converged else start)
        if not (pa.converged and pb.converged):
            return None
        return self.locate(pa, pb, kind)


@dataclass(frozen=True)
class _Start:
    s: float
    t: float
    state: np.ndarray


def _close(before, after) -> bool:
    return (math.hypot(after[3] - before[3], after[4] - before[4]) <= MAX_JUMP
            and abs(after[5] - before[5]) <= MAX_TURN)


def _clip(p):
    return np.clip(p, 0.0, 1.0)


def segment_distance(point, a, b) -> float:
    """Distance of a point (``.s``, ``.t``) from the segment a-b (scaled coordinates)."""
    q = np.array([point.s, point.t])
    d = b - a
    u = 0.0 if not np.any(d) else float(np.clip(np.dot(q - a, d) / np.dot(d, d), 0.0, 1.0))
    return float(np.linalg.norm(q - (a + u * d)))


def _critical(eigenvalues, kind):
    """Return the eigenvalue that makes a test function vanish, or None (neutral saddle)."""
    values = np.asarray(eigenvalues)
    real = np.array([is_real(v) for v in values])
    if kind == 'static':
        candidates = values[real]
        return complex(candidates[np.argmin(np.abs(candidates))]) if len(candidates) else None
    pairs = values[~real & (values.imag > 0.0)]
    if not len(pairs):
        return None
    best = pairs[np.argmin(np.abs(pairs.real))]
    i, j = np.tril_indices(len(values), -1)
    smallest = np.abs(values[i] + values[j]).min()
    return complex(best) if 2.0 * abs(best.real) <= 1.5 * smallest + 1e-12 else None


def classify(system: MooringSystem, state: np.ndarray, s: float, t: float,
             restarted: bool = False) -> PlanePoint:
    """Linearise at an equilibrium and classify it.

    Args:
        system: the moored system.
        state: an equilibrium state of it.
        s: scaled x coordinate of the point [-].
        t: scaled y coordinate of the point [-].
        restarted: recorded in the result (continuation fell back to the default start).
    """
    jac = system.jacobian(state)
    st = analyse(jac)
    values = st.eigenvalues
    real = np.array([is_real(v) for v in values])
    n_real, n_pairs = unstable_counts(values)
    return PlanePoint(
        s, t, True, restarted, state, st.region, st.margin,
        float(-values[real].real.max()) if real.any() else math.inf,
        float(-values[~real].real.max()) if (~real).any() else math.inf,
        static_test(jac, values), hopf_test(jac, values), n_real, n_pairs, values)

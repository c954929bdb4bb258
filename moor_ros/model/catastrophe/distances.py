# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Distance to the stability boundary in one operating or design parameter at a time.

From a given equilibrium, the principal branch is continued in one canonical parameter
(natural-parameter continuation: step the parameter, rebuild the system through the scenario
overrides, Newton from the previous equilibrium) in both directions until the region changes,
the branch ends (Newton fails, a line has no solution, the scenario refuses the value) or the
search range (:attr:`.parameters.Parameter.search`) is left. A region change is detected by a
change in the numbers of unstable real eigenvalues and unstable complex pairs, and located by
bisection on those counts (for one crossing the same as bisection on the sign of
:func:`.stability.static_test` or :func:`.stability.hopf_test`, but blind to the neutral saddles
where the Hopf test also vanishes); the critical value is the root of the linear interpolation
of the test function of the kind that changed across the final bracket.

Warm start (the live monitor): given the previous answers as ``hints``, continuation starts
with its largest step, lands exactly on the previous bracket's stable end and re-checks the
bracket by Newton from the previous critical side's state; when the bracket still holds, the
answer needs no further continuation or bisection, otherwise continuation goes on from there as
usual. The first crossing from the present equilibrium is still found: the branch from the
present value to the bracket is walked (in large steps) every time.
"""

from dataclasses import dataclass, field
import math

from moor_ros.model.catastrophe.plane import MAX_JUMP, MAX_TURN
from moor_ros.model.equilibrium import newton
from moor_ros.model.errors import DistanceCancelled, DistanceError, ModelError, one_line
from moor_ros.model.jobs import serve_jobs
from moor_ros.model.parameters import CANONICAL, PARAMETERS
from moor_ros.model.scenario import Scenario
from moor_ros.model.stability import analyse, hopf_test, is_real, static_test, unstable_counts
from moor_ros.model.system import MooringSystem
import numpy as np

DIRECTIONS = ('increase', 'decrease')
MAX_HALVINGS = 6  # step halvings before the branch counts as ended


@dataclass(frozen=True)
class Bracket:
    """The final bracket of a region change: parameter values and equilibria either side."""

    lo_value: float
    lo_state: np.ndarray = field(repr=False)
    hi_value: float
    hi_state: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class Distance:
    """How far one parameter can move, one way, before the region of the equilibrium changes.

    Attributes:
        parameter: canonical parameter name.
        direction: 'increase' or 'decrease'.
        critical_value: the parameter value where the region changes [unit of the parameter,
            see :mod:`.parameters`], or None (none within the range, or the branch ended first).
        delta: critical_value minus the present value (signed), or None.
        kind: 'static' (a real eigenvalue crossed), 'dynamic' (a complex pair crossed) or None.
        mode: which DOFs take part in the critical eigenvector (see :func:`describe_mode`), or
            None.
        message: what happened, for people.
        region: the region just past the critical value ('I', 'II', 'III'), or None.
        searched_to: the last parameter value reached [unit of the parameter].
        bracket: the :class:`Bracket` located (a warm start for the next call), or None.
    """

    parameter: str
    direction: str
    critical_value: float
    delta: float
    kind: str
    mode: str
    message: str
    region: str = None
    searched_to: float = None
    bracket: Bracket = field(default=None, repr=False, compare=False)


@dataclass(frozen=True)
class _Point:
    value: float
    state: np.ndarray
    jacobian: np.ndarray
    eigenvalues: np.ndarray
    counts: tuple
    region: str


def parameter_range(scenario: Scenario, parameter: str) -> tuple:
    """Return the physical range (lower, upper) of a parameter for a scenario.

    Args:
        scenario: the scenario.
        parameter: canonical parameter name.

    Returns:
        ``(lower, upper)`` [unit of the parameter].
    """
    how, low, high = PARAMETERS[parameter].search
    present = present_value(scenario, parameter)
    if how == 'offset':
        return present + low, present + high
    if how == 'factor':
        return present * low, present * high
    if how == 'line':
        length = min(line.length for line in scenario.lines)
        return low, length + high
    return low, high


def present_value(scenario: Scenario, parameter: str) -> float:
    """Return the parameter's value in a scenario [unit of the parameter].

    Raises:
        DistanceError: a buoy parameter that differs between the buoys (the override would
            set them all equal, so continuation could not start from the scenario).
    """
    sc = scenario
    if parameter == 'current_speed':
        return sc.current_speed
    if parameter == 'current_direction':
        return math.degrees(sc.current_direction)
    if parameter == 'water_depth':
        return sc.water_depth
    if parameter == 'buoy_diameter':
        values = {b.diameter for line in sc.lines for b in line.buoys}
    else:
        values = {line.buoy_distances[0] for line in sc.lines if line.buoys}
    if len(values) != 1:
        raise DistanceError(f'{parameter}: the scenario has {len(values)} different values '
                            f'({sorted(values)}); distances need one value on every line')
    return float(values.pop())


def check_parameters(parameters) -> tuple:
    """Validate a list of parameter names; returns them as a tuple (DistanceError if bad)."""
    names = tuple(parameters)
    if not names:
        raise DistanceError('parameters: give at least one of ' + ', '.join(CANONICAL))
    for name in names:
        if name not in CANONICAL:
            raise DistanceError(f'parameter {name!r}: must be one of {", ".join(CANONICAL)}')
    return names


def distances(system: MooringSystem, equilibrium, parameters=CANONICAL, ranges=None,
              tolerance: float = 1e-4, hints=None, stop=None) -> tuple:
    """Distance to the first region change in each parameter, both ways.

    Args:
        system: the moored system (the parameters are set in its scenario,
            :meth:`.scenario.Scenario.with_values`).
        equilibrium: the equilibrium to start from (an :class:`.equilibrium.Equilibrium` or
            its full state vector).
        parameters: canonical parameter names.
        ranges: optional ``{parameter: (lower, upper)}`` replacing :func:`parameter_range`.
        tolerance: accuracy of a critical value as a fraction of its range [-].
        hints: optional previous answers, ``{(parameter, direction): Distance}``, to warm-start
            from (see the module text); any value gives the same answers as none, faster.
        stop: optional callable; when it returns True the computation ends with
            :class:`DistanceCancelled` (checked before every equilibrium solve).

    Returns:
        One :class:`Distance` per parameter and direction, in the order given.
    """
    names = check_parameters(parameters)
    if not 0.0 < tolerance <= 0.01:
        raise DistanceError(f'tolerance = {tolerance!r}: must lie in (0, 0.01]')
    if getattr(equilibrium, 'converged', True) is False:
        raise DistanceError(f'equilibrium: not converged ({equilibrium.message})')
    state = np.asarray(getattr(equilibrium, 'state', equilibrium), dtype=float)
    if state.shape != (system.dimension,):
        raise DistanceError(f'equilibrium: state of shape {state.shape}, expected '
                            f'({system.dimension},)')
    scenario = system.scenario
    out = []
    for name in names:
        try:
            present = present_value(scenario, name)
        except DistanceError as err:
            out += [Distance(name, d, None, None, None, None, str(err)) for d in DIRECTIONS]
            continue
        low, high = (ranges or {}).get(name) or parameter_range(scenario, name)
        start = _classify(system, state, present)
        for direction in DIRECTIONS:
            bound = high if direction == 'increase' else low
            hint = (hints or {}).get((name, direction))
            out.append(_Continuation(scenario, name, (high - low) * tolerance,
                                     (high - low) / PARAMETERS[name].steps, stop).run(
                                         start, bound, direction, hint))
    return tuple(out)


class _Continuation:
    """Natural-parameter continuation of the principal branch in one parameter."""

    def __init__(self, scenario, name, tolerance, max_step, stop=None):
        self.scenario, self.name = scenario, name
        self.tolerance, self.max_step = tolerance, max_step
        self.stop = stop
        self._unit = PARAMETERS[name].unit

    def system(self, value):
        """Return the system at a parameter value (ModelError when the scenario refuses it)."""
        if self.name == 'current_direction':
            value = math.remainder(value, 360.0)
        return MooringSystem(self.scenario.with_values(**{self.name: value}))

    def point(self, value, near, guess=None):
        """Return (point, reason): the equilibrium at ``value`` on the branch through ``near``.

        Found by Newton from ``guess`` (default: ``near``'s state).
        """
        if self.stop is not None and self.stop():
            raise DistanceCancelled('distances: cancelled')
        try:
            system = self.system(value)
        except (ModelError, ValueError) as err:
            return None, f'no system at {self.name} = {value:.6g}: {one_line(err)}'
        eq = newton(system, near.state if guess is None else guess)
        if not eq.converged:
            return None, f'Newton failed at {self.name} = {value:.6g}: {eq.message}'
        s0, s1 = near.state, eq.state
        if (math.hypot(s1[3] - s0[3], s1[4] - s0[4]) > MAX_JUMP
                or abs(s1[5] - s0[5]) > MAX_TURN):
            return None, f'the equilibrium jumped at {self.name} = {value:.6g}'
        return _classify(system, eq.state, value), ''

    def run(self, start, bound, direction, hint=None):
        """Continue from ``start`` toward ``bound``; the :class:`Distance` found."""
        sign = 1.0 if bound >= start.value else -1.0
        step, here, reason = self.max_step / 4.0, start, ''
        target = getattr(hint, 'bracket', None)
        if hint is not None:
            step = self.max_step  # the branch was walked before
        if target is not None and not (sign * (target.lo_value - start.value) > 0.0
                                       and sign * (bound - target.hi_value) >= 0.0):
            target = None  # the present value moved past it, or the range changed
        while sign * (bound - here.value) > 1e-12:
            value = here.value + sign * min(step, sign * (bound - here.value))
            if target is not None and sign * (value - target.lo_value) >= 0.0:
                value = target.lo_value  # land on the previous bracket
            there, why = self.point(value, here)
            if there is None:
                if step <= self.max_step / 2 ** MAX_HALVINGS:
                    reason = why
                    break
                step *= 0.5
                continue
            if there.counts != here.counts:
                return self.crossing(start, here, there, direction)
            here, step = there, min(1.5 * step, self.max_step)
            if target is not None and here.value == target.lo_value:
                hi, _ = self.point(target.hi_value, here, guess=target.hi_state)
                target = None
                if hi is not None and hi.counts != here.counts:
                    return self.crossing(start, here, hi, direction)
        unit = self._unit
        message = (f'branch ends before any region change: {reason}' if reason else
                   f'none within the physical range (to {bound:.6g} {unit})')
        return Distance(self.name, direction, None, None, None, None, message,
                        searched_to=here.value)

    def crossing(self, start, lo, hi, direction):
        """Bisect the bracket [lo, hi] of a change in unstable counts to the tolerance."""
        while abs(hi.value - lo.value) > self.tolerance:
            mid, _ = self.point(0.5 * (lo.value + hi.value), lo)
            if mid is None:
                break
            if mid.counts == lo.counts:
                lo = mid
            else:
                hi = mid
        kind = 'static' if hi.counts[0] != lo.counts[0] else 'dynamic'
        test = static_test if kind == 'static' else hopf_test
        g_lo = test(lo.jacobian, lo.eigenvalues)
        g_hi = test(hi.jacobian, hi.eigenvalues)
        tau = g_lo / (g_lo - g_hi) if g_lo * g_hi < 0.0 else 0.5
        value = lo.value + tau * (hi.value - lo.value)
        near = hi if tau > 0.5 else lo
        mode = describe_mode(self.system(near.value), near.state,
                             _critical_vector(near, kind))
        gained = sum(hi.counts) > sum(lo.counts)
        what = (f'{kind} loss' if gained and lo.region == 'I' else
                f'{kind} change, region {lo.region} -> {hi.region}')
        unit = self._unit
        delta = value - start.value
        message = (f'{what} at {value:.6g} {unit} ({delta:+.4g} {unit}); '
                   f'critical mode: {mode}')
        return Distance(self.name, direction, float(value), float(delta), kind, mode, message,
                        region=hi.region, searched_to=float(hi.value),
                        bracket=Bracket(lo.value, lo.state, hi.value, hi.state))


def _classify(system, state, value):
    jac = system.jacobian(state)
    stability = analyse(jac)  # one eigenvalue solve serves the counts and the region
    return _Point(float(value), state, jac, stability.eigenvalues,
                  unstable_counts(stability.eigenvalues), stability.region)


def _critical_vector(point, kind):
    """Eigenvector of the eigenvalue of ``kind`` nearest the imaginary axis."""
    values, vectors = np.linalg.eig(point.jacobian)
    real = np.array([is_real(v) for v in values])
    pool = np.nonzero(real if kind == 'static' else ~real)[0]
    if not len(pool):
        pool = np.arange(len(values))
    k = pool[np.argmin(np.abs(values[pool].real))]
    return vectors[:, k]


def describe_mode(system: MooringSystem, state: np.ndarray, vector: np.ndarray,
                  share: float = 0.3) -> str:
    """Short text naming the DOFs that take part in an eigenvector.

    Displacements only (the position entries): vessel surge/sway in the body frame [m], yaw
    as the displacement of the bow, half the waterline length times the angle [m]; each buoy's
    displacement split into along its line (horizontal, toward the anchor), sideways and
    vertical. A DOF takes part when its amplitude is at least ``share`` of the largest.

    Args:
        system: the moored system.
        state: the equilibrium state.
        vector: eigenvector (real or complex) of the Jacobian there.
        share: threshold relative to the largest amplitude [-].

    Returns:
        E.g. ``'vessel sway/yaw, buoys line1..line4 sideways'``.
    """
    v = np.asarray(vector)
    psi = state[5]
    c, s = math.cos(psi), math.sin(psi)
    half = 0.5 * system.scenario.vessel.hull.length
    vessel = {'surge': np.abs(c * v[3] + s * v[4]), 'sway': np.abs(-s * v[3] + c * v[4]),
              'yaw': half * np.abs(v[5])}
    buoys = []
    names = [label.rpartition('.')[0] for label in system.labels()[6::6]]  # line1.buoy2
    for i, line in enumerate(system.lines):
        for k in range(len(line.buoys)):
            j = system.buoy_start[i] + k
            d = v[system.buoy_columns(j)]
            pos = state[system.buoy_columns(j)]
            axis = np.array(line.anchor[:2]) - pos[:2]
            axis = axis / max(np.linalg.norm(axis), 1e-9)
            parts = {'along': np.abs(axis[0] * d[0] + axis[1] * d[1]),
                     'sideways': np.abs(-axis[1] * d[0] + axis[0] * d[1]),
                     'vertical': np.abs(d[2])}
            label = line.name if len(line.buoys) == 1 else names[j]
            buoys.append((label, parts))
    biggest = max([max(vessel.values())] + [max(p.values()) for _, p in buoys] + [1e-300])
    texts = []
    moving = [n for n in ('surge', 'sway', 'yaw') if vessel[n] >= share * biggest]
    if moving:
        texts.append('vessel ' + '/'.join(moving))
    groups = {}
    for label, parts in buoys:
        if max(parts.values()) >= share * biggest:
            way = '+'.join(n for n in ('along', 'sideways', 'vertical')
                           if parts[n] >= 0.5 * max(parts.values()))
            groups.setdefault(way, []).append(label)
    for way, labels in groups.items():
        texts.append(f"buoy{'s' if len(labels) > 1 else ''} {', '.join(labels)} "
                     f"{way.replace('+', '/')}")
    return ', '.join(texts) if texts else 'no dominant displacement'


def serve(connection) -> None:
    """Loop of a worker process: answer distance jobs received on a ``multiprocessing`` pipe.

    A job is ``(Scenario, equilibrium state, parameters, hints)`` (the scenario as the monitor
    analyses it: nothing is parsed again); the answer is
    ``('done', results, elapsed_s)``, ``('failed', reason, elapsed_s)`` or, when anything
    arrives on the pipe during a computation, ``('cancelled', None, elapsed_s)``
    (:func:`moor_ros.model.jobs.serve_jobs`).
    """
    serve_jobs(connection, _answer)


def _answer(job, connection):
    scenario, state, names, hints = job
    if not isinstance(scenario, Scenario):
        raise ValueError(f'distance job: a Scenario expected, got {type(scenario).__name__}')
    return distances(MooringSystem(scenario), state, names, hints=hints, stop=connection.poll)

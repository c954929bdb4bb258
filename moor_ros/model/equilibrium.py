# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Equilibria of the moored system: principal and mirror (docs/model.md §6).

At rest in the current the body velocities follow from the heading
(u = -U_c cos(alpha - psi), v = -U_c sin(alpha - psi), r = 0, buoys still); the unknowns are
the vessel's x, y, psi and every buoy position, solved by Newton on the analytic Jacobian with a
backtracking line search. If Newton fails from the given start, the current is ramped up from
zero (continuation), each step starting from the previous equilibrium.
"""

from dataclasses import dataclass, replace
import math
import time

from moor_ros.model.errors import LineSolveError
from moor_ros.model.lines.statics import solve_buoys
from moor_ros.model.stability import analyse, is_real, Stability
from moor_ros.model.system import MooringSystem
import numpy as np

MAX_EQUILIBRIUM_NEWTON = 60
"""Newton iterations of one start of the whole system's static balance (:func:`newton`).

The default of :func:`newton` and of the live monitor's
:func:`~moor_ros.model.assess.assess_near`. Not
:data:`moor_ros.model.lines.statics.MAX_BUOY_NEWTON`, the bound of one line's buoy balance: a
different solve with a different cost per step.
"""
FORCE_TOL = 1e-2  # [N] on every force balance
MOMENT_TOL = 1.0  # [N m] on the yaw moment


@dataclass(frozen=True)
class Equilibrium:
    """An equilibrium found (or not).

    Attributes:
        converged: whether the force balance was met within tolerance.
        message: what happened, for people.
        state: the full state vector at the equilibrium (or the last iterate).
        iterations: Newton iterations, all stages together.
        residual: largest remaining force [N] (moment in N m).
        stability: the linear stability there (None if not converged).
    """

    converged: bool
    message: str
    state: np.ndarray
    iterations: int
    residual: float
    stability: Stability = None


def _tables(system: MooringSystem):
    """Index arrays and scales of the static balance, built once per system."""
    tables = system.__dict__.get('_static_balance')
    if tables is None:
        nb = system.n_buoys
        cols = np.array([3, 4, 5] + [6 + 6 * j + k for j in range(nb) for k in (3, 4, 5)],
                        dtype=np.intp)
        rows = np.array([0, 1, 2] + [6 + 6 * j + k for j in range(nb) for k in (0, 1, 2)],
                        dtype=np.intp)
        masses = np.array([system.mass_surge, system.mass_sway, system.inertia]
                          + [m for m in system.buoy_mass for _ in range(3)])
        tol = np.full(len(rows), FORCE_TOL)
        tol[2] = MOMENT_TOL
        tables = system.__dict__['_static_balance'] = (cols, rows, masses, tol,
                                                       np.ix_(rows, cols))
    return tables


def _unknown_columns(system: MooringSystem):
    return _tables(system)[0].tolist()


def _balance_rows(system: MooringSystem):
    return _tables(system)[1].tolist()


def at_rest(system: MooringSystem, positions: np.ndarray) -> np.ndarray:
    """Full state at rest in the current for given (x, y, psi, buoy positions)."""
    x = np.zeros(system.dimension)
    x[_tables(system)[0]] = positions
    a = system.scenario.current_direction - x[5]  # system.relative_velocity(x[5])[0]
    speed = system.scenario.current_speed
    x[0] = -speed * math.cos(a)
    x[1] = -speed * math.sin(a)
    return x


def default_start(system: MooringSystem, pose=None) -> np.ndarray:
    """Vessel at its initial pose, each buoy where its line puts it with the vessel held there."""
    pose = system.scenario.vessel.initial_pose if pose is None else pose
    x = np.zeros(system.dimension)
    x[3:6] = pose
    fair = system.fairlead_positions(x)
    sc = system.scenario
    for i, line in enumerate(system.lines):
        if not line.buoys:
            continue
        pts, _ = solve_buoys(line, fair[i], system.seabed_z, sc.rho, sc.g)
        for k, p in enumerate(pts):
            j = system.buoy_start[i] + k
            x[system.buoy_columns(j)] = p + (0.0, 0.0, system.buoys[j].radius)
    return at_rest(system, x[_unknown_columns(system)])


def _scaled_forces(system, f):
    """Residual forces [N] (moment [N m]) from the accelerations f[rows]."""
    _, rows, masses, _, _ = _tables(system)
    return f[rows] * masses


def _merit(system, forces):
    return float((np.abs(forces) / _tables(system)[3]).max())


def newton(system: MooringSystem, start: np.ndarray, max_iter: int = MAX_EQUILIBRIUM_NEWTON,
           deadline: float = None) -> Equilibrium:
    """Newton's method on the static balance from ``start`` (a full state).

    ``deadline``: optional ``time.monotonic()`` value after which no further iteration starts
    (the live monitor's time budget); the result then says so and is not converged.
    """
    cols, rows, _, _, block = _tables(system)
    q = np.asarray(start, dtype=float)[cols].copy()
    x_q = at_rest(system, q)
    try:  # J is computed only where a step is taken, not at every line-search trial
        ev = system.evaluate(x_q, jacobian=False, static=True)
    except LineSolveError as err:
        return Equilibrium(False, f'start state has no line solution: {err}', x_q, 0, math.inf)
    forces = _scaled_forces(system, ev.rates)
    merit = _merit(system, forces)
    for it in range(max_iter):
        if merit <= 1.0:
            return Equilibrium(True, f'converged in {it} Newton iterations', x_q, it,
                               float(np.abs(forces).max()))
        if deadline is not None and it and time.monotonic() >= deadline:
            return Equilibrium(False, f'no convergence within the time budget ({it} Newton '
                                      f'iterations)', x_q, it, float(np.abs(forces).max()))
        _, d_rel = system.relative_velocity(q[2])
        full = system.evaluate(x_q, static=True).jacobian
        jac = full[block]
        jac[:, 2] += full[rows, 0] * d_rel[0] + full[rows, 1] * d_rel[1]
        try:
            step = -np.linalg.solve(jac, ev.rates[rows])
        except np.linalg.LinAlgError:
            return Equilibrium(False, 'singular Jacobian in Newton', x_q, it,
                               float(np.abs(forces).max()))
        if not np.isfinite(step).all():
            return Equilibrium(False, 'non-finite Newton step', x_q, it,
                               float(np.abs(forces).max()))
        limit = max(np.abs(step[0:2]).max() / 50.0, abs(step[2]) / 0.2,
                    np.abs(step[3:]).max() / 50.0 if len(step) > 3 else 0.0, 1.0)
        step /= limit  # at most 50 m / 0.2 rad per iteration
        scale, accepted = 1.0, False
        for _ in range(30):
            trial = q + scale * step
            x_trial = at_rest(system, trial)
            try:
                t_ev = system.evaluate(x_trial, jacobian=False, static=True)
            except LineSolveError:
                scale *= 0.5
                continue
            t_forces = _scaled_forces(system, t_ev.rates)
            t_merit = _merit(system, t_forces)
            if t_merit < merit * (1.0 - 1e-4 * scale) or scale < 1e-6:
                accepted = True
                break
            scale *= 0.5
        if not accepted:
            return Equilibrium(False, 'line search failed (no feasible step)', x_q, it,
                               float(np.abs(forces).max()))
        q, x_q, ev, forces, merit = trial, x_trial, t_ev, t_forces, t_merit
    return Equilibrium(False, f'no convergence in {max_iter} Newton iterations', x_q,
                       max_iter, float(np.abs(forces).max()))


def find_equilibrium(system: MooringSystem, start=None, steps: int = 8) -> Equilibrium:
    """Return the principal equilibrium (or the one near ``start``), with its stability.

    Args:
        system: the moored system.
        start: a full state to start from; default :func:`default_start`.
        steps: number of current-speed continuation steps of the fallback.
    """
    try:
        first = default_start(system) if start is None else np.asarray(start, dtype=float)
    except LineSolveError as err:
        return Equilibrium(False, f'no static line solution at the initial pose: {err}',
                           np.zeros(system.dimension), 0, math.inf)
    result = newton(system, first)
    total = result.iterations
    if not result.converged:
        state = first
        speed = system.scenario.current_speed
        for k in range(steps + 1):
            sub = MooringSystem(system.scenario.with_values(current_speed=speed * k / steps))
            stage = newton(sub, state)
            total += stage.iterations
            if not stage.converged:
                return replace(result, iterations=total,
                               message=f'{result.message}; continuation in current speed '
                                       f'failed at {speed * k / steps:.4g} m/s: '
                                       f'{stage.message}')
            state = stage.state
        result = replace(newton(system, state), message='converged by continuation in '
                                                        'current speed')
        total += result.iterations
    if not result.converged:
        return replace(result, iterations=total)
    stability = analyse(system.jacobian(result.state))
    return replace(result, iterations=total, stability=stability)


def mirror_equilibria(system: MooringSystem, principal: Equilibrium,
                      amplitudes=(10.0, 30.0, 100.0, 200.0, 400.0)) -> list:
    """Return the two equilibria that branch off a statically unstable principal one (pitchfork).

    Newton is started from the principal equilibrium displaced along the unstable real mode,
    both ways, with growing amplitude [m of the largest displacement], until it lands on an
    equilibrium distinct from the principal one. (The paper's mirror equilibria lie far out:
    G1 with D_B = 5 m settles about 210 m to the side, yawed 6 degrees.)

    Returns:
        A list of :class:`Equilibrium` (empty when the principal one is not statically
        unstable or none was found).
    """
    st = principal.stability
    if st is None or not st.static_loss:
        return []
    k = next(i for i, v in enumerate(st.eigenvalues) if v.real > 0.0 and is_real(v))
    values, vectors = np.linalg.eig(system.jacobian(principal.state))
    mode = np.real(vectors[:, int(np.argmin(np.abs(values - st.eigenvalues[k])))])
    cols = _unknown_columns(system)
    spatial = [0, 1] + list(range(3, len(cols)))
    shape = mode[cols] / np.abs(mode[cols][spatial]).max()
    base = principal.state[cols]
    found = []
    for sign in (1.0, -1.0):
        for amp in amplitudes:
            result = newton(system, at_rest(system, base + sign * amp * shape))
            known = [principal.state] + [m.state for m in found]
            if result.converged and all(np.abs(result.state[cols] - kn[cols]).max() > 1e-2
                                        for kn in known):
                stability = analyse(system.jacobian(result.state))
                found.append(replace(result, stability=stability,
                                     message=f'mirror equilibrium ({result.message})'))
                break
    return found

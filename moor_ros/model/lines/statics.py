# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Statics of one line with its fairlead held fixed: buoy positions, anchor placement."""

import math

from moor_ros.model.errors import LineSolveError, ScenarioError
from moor_ros.model.lines.line import Line, solve_line
import numpy as np

MAX_BUOY_NEWTON = 100
"""Newton steps of one line's buoy balance with its fairlead held (:func:`solve_buoys`).

Not :data:`moor_ros.model.equilibrium.MAX_EQUILIBRIUM_NEWTON`: this is a small solve (a few
unknowns per line, cheap steps) for the anchor placement and the buoys of the equilibrium
searches' starts, given room to converge from a poor guess; that one bounds each start of the
whole system's static balance.
"""


def initial_attachments(line: Line, fairlead_position, seabed_z: float) -> np.ndarray:
    """Return a feasible first guess of the buoy attachment points [m], anchor to fairlead.

    Each buoy is put on the straight anchor-fairlead chord at the fraction of the line's length
    it sits at: every segment's chord is then that fraction of the whole chord, so no segment
    is taut unless the whole line is.
    """
    anchor = np.asarray(line.anchor, dtype=float)
    fair = np.asarray(fairlead_position, dtype=float)
    cuts = np.cumsum(line.segment_lengths[:-1]) / line.length
    return (anchor + cuts[:, None] * (fair - anchor)).reshape(-1, 3)


def solve_buoys(line: Line, fairlead_position, seabed_z: float, rho: float, g: float,
                guess=None, tol: float = 1e-6):
    """Return static buoy attachment points of one line with the fairlead held [m].

    Newton on the buoys' force balance (chain pulls and net buoyancy) with the analytic segment
    stiffness, the step halved whenever a trial position makes a segment taut.

    Args:
        line: the line.
        fairlead_position: inertial fairlead (x, y, z) [m].
        seabed_z: seabed height [m].
        rho: water density [kg/m^3].
        g: gravity [m/s^2].
        guess: starting attachment points, shape (n_buoys, 3); default
            :func:`initial_attachments`.
        tol: convergence tolerance on the residual force [N].

    Returns:
        (attachments, LineSolution).

    Raises:
        LineSolveError: no static solution was found.
    """
    n = len(line.buoys)
    default = initial_attachments(line, fairlead_position, seabed_z)
    pts = np.array(default if guess is None else guess, dtype=float).reshape(n, 3)
    if n == 0:
        return pts, solve_line(line, pts, fairlead_position, seabed_z)
    lift = np.array([[0.0, 0.0, b.net_buoyancy(rho, g)] for b in line.buoys])

    def residual(points):
        sol = solve_line(line, points, fairlead_position, seabed_z)
        return sol, (sol.node_forces()[1:-1] + lift).ravel()

    try:
        sol, res = residual(pts)
    except LineSolveError:  # an infeasible warm start: begin again from the safe guess
        pts = default
        sol, res = residual(pts)
    for _ in range(MAX_BUOY_NEWTON):
        norm = np.abs(res).max()
        if norm <= tol:
            return pts, sol
        k = sol.node_stiffness()[3:3 + 3 * n, 3:3 + 3 * n]
        try:
            step = -np.linalg.solve(k, res)
        except np.linalg.LinAlgError:
            step = -res / max(np.abs(np.diag(k)).max(), 1.0)
        biggest = np.abs(step).max()
        if biggest > 50.0:  # [m] keep the first steps of a poor guess short
            step *= 50.0 / biggest
        scale = 1.0
        for _ in range(40):
            trial = pts + scale * step.reshape(n, 3)
            try:
                t_sol, t_res = residual(trial)
            except LineSolveError:
                scale *= 0.5
                continue
            if np.abs(t_res).max() < norm or scale < 1e-3:
                break
            scale *= 0.5
        else:
            raise LineSolveError(f'{line.name}: buoy statics found no feasible step')
        pts, sol, res = trial, t_sol, t_res
    raise LineSolveError(f'{line.name}: buoy statics did not converge in {MAX_BUOY_NEWTON} steps')


def place_anchor(line: Line, fairlead_position, orientation: float, pretension: float,
                 seabed_z: float, rho: float, g: float):
    """Anchor position [m] at which the line carries ``pretension`` at the fairlead.

    The pretension rule of docs/model.md §8.

    The anchor lies on the seabed along ``orientation`` (inertial, [rad]) from the fairlead, at
    the horizontal distance where the fairlead's horizontal tension equals ``pretension`` [N],
    with the fairlead held, no current and no drag. ``line.buoys`` and ``segment_lengths`` must
    be the reference design the pretension was given for.

    Raises:
        ScenarioError: no such distance exists (the line cannot reach the seabed, or never
            carries that tension).
    """
    fair = np.asarray(fairlead_position, dtype=float)
    heading = np.array([math.cos(orientation), math.sin(orientation), 0.0])
    height = fair[2] - seabed_z
    if height >= line.length:
        raise ScenarioError(
            f'{line.name}: a {line.length:g} m line cannot reach the seabed {height:g} m '
            f'below its fairlead')
    guess = [None]

    def tension_at(distance):
        anchor = fair + distance * heading
        anchor[2] = seabed_z
        trial = Line(line.name, tuple(anchor), line.fairlead, line.chain, line.segment_lengths,
                     line.buoys)
        try:
            pts, sol = solve_buoys(trial, fair, seabed_z, rho, g, guess[0])
        except LineSolveError:
            return math.inf, trial
        guess[0] = pts
        return sol.fairlead_segment.horizontal_tension, trial

    reach = math.sqrt(line.length ** 2 - height ** 2)
    lo, hi = 0.0, None
    distance = 0.5 * reach
    for _ in range(60):  # bracket
        value, _ = tension_at(distance)
        if value < pretension:
            lo = distance
            distance = 0.5 * (distance + reach) if hi is None else 0.5 * (lo + hi)
        else:
            hi = distance
            break
        if reach - lo < 1e-6:
            break
    if hi is None:
        raise ScenarioError(
            f'{line.name}: no anchor distance gives a horizontal pretension of '
            f'{pretension:g} N at water depth {-seabed_z:g} m')
    guess[0] = None
    for _ in range(200):  # bisection: robust against the taut end of the bracket
        mid = 0.5 * (lo + hi)
        value, trial = tension_at(mid)
        if value < pretension:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-7:
            break
    return tension_at(0.5 * (lo + hi))[1].anchor

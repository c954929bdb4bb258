# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""What the stability monitor computes for one live state (no ROS here)."""

from dataclasses import dataclass, replace
import math
import time

from moor_ros.model.equilibrium import (Equilibrium, find_equilibrium, MAX_EQUILIBRIUM_NEWTON,
                                        newton)
from moor_ros.model.errors import LineSolveError
from moor_ros.model.lines.statics import solve_buoys
from moor_ros.model.stability import analyse, Stability
from moor_ros.model.system import MooringSystem
import numpy as np

MIN_BUDGET = 0.25  # [s] wall time a live update may always spend looking for the equilibrium


@dataclass(frozen=True)
class Assessment:
    """The equilibrium a live state is near, and its stability.

    Attributes:
        ok: an equilibrium was found.
        message: what happened.
        equilibrium: the equilibrium (None when none was found).
        stability: its stability (None when none was found).
        offset: horizontal distance of the live vessel from that equilibrium [m].
    """

    ok: bool
    message: str
    equilibrium: Equilibrium = None
    stability: Stability = None
    offset: float = float('nan')


def assess(system: MooringSystem, state, previous: Equilibrium = None) -> Assessment:
    """Find the equilibrium near ``state`` and classify it.

    Newton starts from the live state's positions; if it fails, from the previous equilibrium
    (warm start), and last from the default start with continuation in current speed.
    """
    state = np.asarray(state, dtype=float)
    if state.shape != (system.dimension,) or not np.all(np.isfinite(state)):
        return Assessment(False, 'state is malformed or not finite')
    result = newton(system, state)
    if not result.converged and previous is not None:
        result = newton(system, previous.state)
    if not result.converged:
        result = find_equilibrium(system, start=state)
    if not result.converged:
        return Assessment(False, f'no equilibrium found: {result.message}')
    stability = result.stability or analyse(system.jacobian(result.state))
    offset = float(np.hypot(*(state[3:5] - result.state[3:5])))
    return Assessment(True, result.message, result, stability, offset)


def assess_near(system: MooringSystem, state, previous=None, budget: float = MIN_BUDGET,
                max_iter: int = MAX_EQUILIBRIUM_NEWTON) -> Assessment:
    """Find the equilibrium near a live state within a wall-time budget, and classify it.

    Newton starts from the live state; if it fails there although the live state has a line
    solution, it starts again from the previous equilibrium (warm start). Unlike
    :func:`moor_ros.model.assess.assess`, there is no last resort of
    :func:`~moor_ros.model.equilibrium.find_equilibrium` with continuation in current speed:
    when no equilibrium exists that costs seconds, and the monitor must keep its update rate.
    A live state that has no line solution (a segment would be taut) is far from any
    equilibrium by definition, and the previous equilibrium is not reported for it.

    Newton starts no iteration after its deadline, so the work is bounded by ``budget`` [s] plus
    one iteration (at most 31 model evaluations with its line search) and by ``max_iter``
    iterations per start; the live start gets two thirds of the budget, the warm start the
    rest.

    Args:
        system: the moored system.
        state: the live state vector.
        previous: the last equilibrium found (an :class:`~moor_ros.model.equilibrium.Equilibrium`),
            or None.
        budget: wall time the search may take [s].
        max_iter: Newton iterations per start.

    Returns:
        An :class:`~moor_ros.model.assess.Assessment`; ``ok`` False with the reason, starting
        ``no equilibrium near the state``, when none was found.
    """
    state = np.asarray(state, dtype=float)
    if state.shape != (system.dimension,) or not np.all(np.isfinite(state)):
        return Assessment(False, 'state is malformed or not finite')
    start = time.monotonic()
    try:
        system.check_lines(state)
    except LineSolveError as err:
        return Assessment(False, f'no equilibrium near the state: it has no line solution '
                                 f'({err})')
    result = newton(system, state, max_iter, deadline=start + 2.0 * budget / 3.0)
    reasons = [f'from the live state: {result.message}']
    if not result.converged and previous is not None:
        result = newton(system, previous.state, max_iter, deadline=start + budget)
        reasons.append(f'from the previous equilibrium: {result.message}')
    if not result.converged:
        return Assessment(False, f'no equilibrium near the state ({"; ".join(reasons)})')
    stability = analyse(system.jacobian(result.state))
    offset = float(np.hypot(*(state[3:5] - result.state[3:5])))
    return Assessment(True, result.message, replace(result, stability=stability), stability,
                      offset)


def state_from_pose(system: MooringSystem, pose, velocity=(0.0, 0.0, 0.0),
                    previous=None) -> np.ndarray:
    """Return a full state from what a vessel's navigation gives, with the buoys from the model.

    Nobody measures subsurface buoys: each line's buoys are put where the line holds them
    statically with its fairlead at the measured pose (chain pulls and net buoyancy; no drag),
    starting from their positions in ``previous`` when given. The equilibrium search that
    follows (:func:`assess_near`) then moves vessel and buoys together, drag included.

    Args:
        system: the moored system.
        pose: vessel (x [m], y [m], heading [rad]) in the model's inertial frame.
        velocity: vessel velocity over ground (u [m/s], v [m/s], r [rad/s]) in the body frame.
        previous: a state of the same system to start the buoys from (e.g. the last
            equilibrium), or None.

    Raises:
        LineSolveError: a line cannot hold its buoys with the fairlead there (e.g. taut).
    """
    x = np.zeros(system.dimension)
    x[3:6] = pose
    heading = float(pose[2])
    c, s = math.cos(heading), math.sin(heading)
    cx, cy = float(system.current[0]), float(system.current[1])
    x[0] = velocity[0] - (c * cx + s * cy)  # over ground -> relative to the water
    x[1] = velocity[1] - (-s * cx + c * cy)
    x[2] = velocity[2]
    fair = system.fairlead_positions(x)
    sc = system.scenario
    for i, line in enumerate(system.lines):
        if not line.buoys:
            continue
        first = system.buoy_start[i]
        guess = None
        if previous is not None:
            guess = np.array([previous[system.buoy_columns(first + k)] - (0.0, 0.0, b.radius)
                              for k, b in enumerate(line.buoys)])
        points, _ = solve_buoys(line, fair[i], system.seabed_z, sc.rho, sc.g, guess=guess)
        for k, point in enumerate(points):
            x[system.buoy_columns(first + k)] = point + (0.0, 0.0, line.buoys[k].radius)
    return x

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""What the stability monitor computes for one live state (no ROS here)."""

from dataclasses import dataclass, replace
import time

import numpy as np

from .equilibrium import Equilibrium, find_equilibrium, MAX_NEWTON, newton
from .errors import LineSolveError
from .stability import analyse, Stability
from .system import MooringSystem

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
                max_iter: int = MAX_NEWTON) -> Assessment:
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

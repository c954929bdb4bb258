# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""What the stability monitor computes for one live state (no ROS here)."""

from dataclasses import dataclass

import numpy as np

from .equilibrium import Equilibrium, find_equilibrium, newton
from .stability import analyse, Stability
from .system import MooringSystem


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

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Lines with the vessel held: every line and free point at rest, the vessel at a given pose.

How MoorPy and MoorDyn users compare line statics (docs/moordyn.md §4): with the vessel held
the lines are independent, and each is solved on its own with its fairlead fixed
(:func:`~moor_ros.model.lines.statics.solve_buoys`), at rest: without current (a current
would need the vessel's balance too), whatever the scenario's current is.
"""

from dataclasses import dataclass
import math

from moor_ros.model.equilibrium import default_start
from moor_ros.model.errors import LineSolveError
from moor_ros.model.scenario import Scenario
from moor_ros.model.system import MooringSystem
import numpy as np


@dataclass(frozen=True)
class HeldVessel:
    """The lines' statics with the vessel held.

    Attributes:
        converged: every line was solved.
        message: what happened.
        pose: the vessel's (x [m], y [m], yaw [rad]).
        system: the system at rest (the scenario without current).
        state: the state, vessel at the pose, free points at rest [m]; with
            ``converged`` False the vessel at the pose and the free points unsolved (zero).
    """

    converged: bool
    message: str
    pose: tuple
    system: MooringSystem
    state: np.ndarray


def hold_vessel(scenario: Scenario, pose=None) -> HeldVessel:
    """Solve every line and free point with the vessel held at a pose, without current.

    Args:
        scenario: the scenario (its current is not applied).
        pose: the vessel's (x [m], y [m], yaw [rad]); default the scenario's initial pose.
    """
    at_rest = scenario.with_values(current_speed=0.0) if scenario.current_speed else scenario
    system = MooringSystem(at_rest)
    pose = tuple(float(v) for v in (scenario.vessel.initial_pose if pose is None else pose))
    where = (f'vessel held at x = {pose[0]:g} m, y = {pose[1]:g} m, yaw = '
             f'{math.degrees(pose[2]):g} deg, lines at rest')
    try:
        state = default_start(system, pose)
    except LineSolveError as err:
        state = np.zeros(system.dimension)
        state[3:6] = pose
        return HeldVessel(False, f'{where}: {err}', pose, system, state)
    return HeldVessel(True, where, pose, system, state)


def attachment_points(system: MooringSystem, state) -> list:
    """Return per line, anchor -> fairlead, its points ``{'kind', 'label', 'position'}`` [m].

    :meth:`MooringSystem.points` where the system has it; otherwise the anchor, the buoys'
    attachment (lowest) points and the fairlead.
    """
    if hasattr(system, 'points'):
        return system.points(state)
    fairleads = system.fairlead_positions(state)
    attachments = system.attachments(state)
    out = []
    for i, line in enumerate(system.lines):
        points = [{'kind': 'anchor', 'label': f'{line.name}.anchor',
                   'position': [float(c) for c in line.anchor]}]
        for k in range(len(line.buoys)):
            points.append({'kind': 'buoy', 'label': f'{line.name}.buoy{k + 1}',
                           'position': [float(c) for c in
                                        attachments[system.buoy_start[i] + k]]})
        points.append({'kind': 'fairlead', 'label': f'{line.name}.fairlead',
                       'position': [float(c) for c in fairleads[i]]})
        out.append(points)
    return out

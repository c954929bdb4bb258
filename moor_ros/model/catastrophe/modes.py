# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The critical mode of a region change: which degrees of freedom take part in it.

Used by the distances (:mod:`moor_ros.model.catastrophe.distances`) to name the mode of each
region change they locate.
"""

import math

from moor_ros.model.stability import is_real
from moor_ros.model.system import MooringSystem
import numpy as np


def critical_vector(jacobian: np.ndarray, kind: str) -> np.ndarray:
    """Return the eigenvector of the eigenvalue of ``kind`` nearest the imaginary axis.

    ``kind``: 'static' (a real eigenvalue) or 'dynamic' (a complex one).
    """
    values, vectors = np.linalg.eig(jacobian)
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

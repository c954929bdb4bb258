# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Two diagnostics of an equilibrium: drag dissipativity and mode participation.

See docs/model.md §10.

Dissipativity: the drag (line and buoy) linearised about a state is a force -C q' on the
generalised velocities q' = (u, v, r L, buoy velocities); the power it takes out of a small
motion is q'^T C q' = q'^T sym(C) q'. With sym(C) positive semi-definite no motion can gain
energy from the drag; a negative eigenvalue means the formulation can inject energy, so it can
destabilise modes that the conservative catenary stiffness alone leaves neutral. The yaw rate
is scaled by the vessel length L so that every entry is in kg/s (a congruence: the sign of the
eigenvalues does not depend on the scale).
"""

from dataclasses import dataclass, replace

from moor_ros.model.system import MooringSystem
import numpy as np


@dataclass(frozen=True)
class Dissipativity:
    """The smallest eigenvalue of the symmetric part of the linearised drag damping.

    Attributes:
        minimum: smallest eigenvalue of sym(C) [kg/s]; < 0: the drag can inject energy.
        maximum: largest eigenvalue of sym(C) [kg/s].
        relative: minimum / maximum [-] (0 when there is no drag).
        dissipative: minimum >= -tolerance * maximum (to rounding).
        skew: largest |entry| of the antisymmetric part of C [kg/s] (0 for reciprocal drag).
    """

    minimum: float
    maximum: float
    relative: float
    dissipative: bool
    skew: float


def _without_drag(system: MooringSystem) -> MooringSystem:
    """Return the same system with no line and no buoy drag (kept on the system)."""
    bare = system.__dict__.get('_without_drag')
    if bare is None:
        sc = replace(system.scenario, line_drag='off', line_drag_options=(), buoy_drag=False)
        bare = system.__dict__['_without_drag'] = MooringSystem(sc)
    return bare


def _velocity_indices(system: MooringSystem):
    """Force rows and velocity columns of the state: vessel (u, v, r), buoys (vx, vy, vz)."""
    buoys = [6 + 6 * j + k for j in range(system.n_buoys) for k in range(3)]
    return np.array([0, 1, 2] + buoys, dtype=np.intp)


def drag_damping(system: MooringSystem, state, jacobian=None) -> np.ndarray:
    """C = -d(drag forces)/d(velocities) at a state, (3 + 3 n_B) square [kg/s].

    Rows and columns: vessel surge, sway, yaw (yaw scaled by L: force N/L, velocity r L), then
    each buoy's x, y, z. The drag is the difference of the system's Jacobian and that of the
    same system without drag (hull and Coriolis terms cancel); ``jacobian``, the system's J at
    ``state`` if already known, saves one evaluation.
    """
    state = np.asarray(state, dtype=float)
    index = _velocity_indices(system)
    full = (system.jacobian(state) if jacobian is None else np.asarray(jacobian))
    full = full[np.ix_(index, index)]
    bare = _without_drag(system).jacobian(state)[np.ix_(index, index)]
    masses = np.concatenate(([system.mass_surge, system.mass_sway, system.inertia],
                             np.repeat(system.buoy_mass, 3)))
    damping = -(full - bare) * masses[:, None]
    length = system.hull.length
    damping[2, :] /= length
    damping[:, 2] /= length
    return damping


def dissipativity(system: MooringSystem, state, tolerance: float = 1e-9,
                  jacobian=None) -> Dissipativity:
    """Return the drag dissipativity at a state (the monitor's entry point).

    A :class:`Dissipativity`.

    Args:
        system: the moored system.
        state: a full state (usually an equilibrium).
        tolerance: relative rounding allowance of ``dissipative``.
        jacobian: the system's J at ``state`` if already known (e.g. ``Stability.jacobian``).
    """
    damping = drag_damping(system, state, jacobian)
    values = np.linalg.eigvalsh(0.5 * (damping + damping.T))
    low, high = float(values[0]), float(values[-1])
    scale = max(abs(low), abs(high))
    return Dissipativity(minimum=low, maximum=high, relative=low / scale if scale else 0.0,
                         dissipative=low >= -tolerance * scale,
                         skew=float(np.abs(0.5 * (damping - damping.T)).max()))


@dataclass(frozen=True)
class Participation:
    """Where a mode's motion is: shares of the displacement amplitude (sum 1).

    Attributes:
        vessel: share of the vessel (x, y, psi L/2).
        buoys: share per buoy (x, y, z), in state order.
        heave: share of the buoys' vertical motion.
    """

    vessel: float
    buoys: tuple
    heave: float


def participation(system: MooringSystem, vector) -> Participation:
    """Return the displacement shares of an eigenvector (positions only; yaw times L/2)."""
    v = np.asarray(vector)
    vessel = np.abs(v[3:6]) ** 2
    vessel[2] *= (0.5 * system.hull.length) ** 2
    buoys = np.abs(v[6:].reshape(-1, 6)[:, 3:]) ** 2
    total = vessel.sum() + buoys.sum()
    return Participation(vessel=float(vessel.sum() / total),
                         buoys=tuple(float(b) for b in buoys.sum(axis=1) / total),
                         heave=float(buoys[:, 2].sum() / total))


def unstable_modes(system: MooringSystem, jacobian):
    """Eigenvalues with Re > 0 and Im > 0 (one per unstable pair) with their participation."""
    values, vectors = np.linalg.eig(jacobian)
    keep = [k for k in np.argsort(-values.real) if values[k].real > 0.0 and values[k].imag > 0.0]
    return [(complex(values[k]), participation(system, vectors[:, k])) for k in keep]

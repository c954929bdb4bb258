# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The moored system: state layout, right-hand side f(x) and its analytic Jacobian.

State (MODEL §6): ``[u, v, r, x, y, psi]`` for the vessel (water-relative body velocities
[m/s, m/s, rad/s], inertial position [m] and heading [rad]) followed, per buoy, by
``[vx, vy, vz, x, y, z]`` (inertial velocity [m/s] and centre position [m]).
"""

from dataclasses import dataclass
import functools
import math

import numpy as np

from .drag import quadratic_drag, segment_drag
from .hull import hull_forces, hull_forces_jacobian
from .line import Line, solve_line
from .scenario import Scenario
from .statics import place_anchor

VESSEL_LABELS = ('u', 'v', 'r', 'x', 'y', 'psi')
BUOY_LABELS = ('vx', 'vy', 'vz', 'x', 'y', 'z')


def _line_nodes(length, buoys, distances):
    """Segment lengths and buoys ordered from the anchor to the fairlead."""
    cuts = [length] + list(reversed(distances)) + [0.0]
    lengths = tuple(cuts[k] - cuts[k + 1] for k in range(len(cuts) - 1))
    return lengths, tuple(reversed(buoys))


def _placed_anchor(spec, depth, rho, g, pose):
    """Anchor of a pretension-defined line; cached on what the rule depends on only."""
    return _anchor_by_rule(spec.name, spec.fairlead, spec.orientation, spec.length, spec.chain,
                           spec.reference_buoys, spec.reference_distances, spec.pretension,
                           depth, rho, g, pose)


@functools.lru_cache(maxsize=1024)
def _anchor_by_rule(name, fairlead, orientation, length, chain, buoys, distances, pretension,
                    depth, rho, g, pose):
    lengths, ordered = _line_nodes(length, buoys, distances)
    ref = Line(name, (0.0, 0.0, -depth), fairlead, chain, lengths, ordered)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    fx, fy, fz = fairlead
    fair = (pose[0] + c * fx - s * fy, pose[1] + s * fx + c * fy, fz)
    return place_anchor(ref, fair, pose[2] + orientation, pretension, -depth, rho, g)


def build_lines(scenario: Scenario) -> tuple:
    """The scenario's lines with their anchors resolved (MODEL §8 pretension rule)."""
    lines = []
    for spec in scenario.lines:
        if spec.anchor is not None:
            anchor = spec.anchor
        else:
            anchor = _placed_anchor(spec, scenario.water_depth, scenario.rho, scenario.g,
                                    scenario.vessel.initial_pose)
        lengths, buoys = _line_nodes(spec.length, spec.buoys, spec.buoy_distances)
        lines.append(Line(spec.name, tuple(anchor), spec.fairlead, spec.chain, lengths, buoys))
    return tuple(lines)


@dataclass(frozen=True)
class Evaluation:
    """Everything computed at one state: f(x), optionally J, and the line solutions."""

    rates: np.ndarray
    jacobian: np.ndarray
    lines: tuple  # LineSolution per line
    fairleads: np.ndarray  # inertial fairlead positions (n_lines, 3) [m]


class MooringSystem:
    """The vessel, its lines and buoys as a first-order system x' = f(x)."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.lines = build_lines(scenario)
        self.seabed_z = -scenario.water_depth
        self.rho, self.g = scenario.rho, scenario.g
        alpha = scenario.current_direction
        self.current = scenario.current_speed * np.array([math.cos(alpha), math.sin(alpha),
                                                          0.0])
        self.buoys = [b for line in self.lines for b in line.buoys]
        self.n_buoys = len(self.buoys)
        self.dimension = 6 * (1 + self.n_buoys)
        self.buoy_mass = np.array([b.mass(self.g) + b.added_mass(self.rho) for b in self.buoys])
        self.net_buoyancy = np.array([b.net_buoyancy(self.rho, self.g) for b in self.buoys])
        self.buoy_drag = np.array([0.5 * self.rho * b.drag_coefficient * math.pi * b.radius ** 2
                                   if scenario.buoy_drag else 0.0 for b in self.buoys])
        self.radii = np.array([b.radius for b in self.buoys])
        v = scenario.vessel
        self.mass_surge = v.mass + v.added_mass_surge
        self.mass_sway = v.mass + v.added_mass_sway
        self.inertia = v.inertia_yaw + v.added_inertia_yaw
        self.hull = v.hull
        self.external = np.array(v.external_load)
        # global index of the first buoy of each line
        starts = np.cumsum([0] + [len(line.buoys) for line in self.lines])
        self.buoy_start = [int(k) for k in starts[:-1]]

    # --- layout -----------------------------------------------------------------------------

    def labels(self) -> list:
        """Names of the state entries, e.g. ``vessel.u``, ``line1.buoy1.z``."""
        names = [f'vessel.{n}' for n in VESSEL_LABELS]
        for line in self.lines:
            for k in range(len(line.buoys)):
                names += [f'{line.name}.buoy{k + 1}.{n}' for n in BUOY_LABELS]
        return names

    def buoy_columns(self, j: int) -> slice:
        """Slice of buoy j's position in the state."""
        return slice(6 + 6 * j + 3, 6 + 6 * j + 6)

    def relative_velocity(self, heading: float):
        """Body-frame (u, v) [m/s] of a vessel at rest in the current, and d/dheading."""
        a = self.scenario.current_direction - heading
        speed = self.scenario.current_speed
        return (np.array([-speed * math.cos(a), -speed * math.sin(a)]),
                np.array([-speed * math.sin(a), speed * math.cos(a)]))

    def fairlead_positions(self, x: np.ndarray) -> np.ndarray:
        """Inertial fairlead positions (n_lines, 3) [m]."""
        c, s = math.cos(x[5]), math.sin(x[5])
        return np.array([(x[3] + c * fx - s * fy, x[4] + s * fx + c * fy, fz)
                         for fx, fy, fz in (line.fairlead for line in self.lines)])

    def attachments(self, x: np.ndarray) -> np.ndarray:
        """Buoy attachment (lowest) points (n_buoys, 3) [m]."""
        pos = x[6:].reshape(-1, 6)[:, 3:].copy()
        pos[:, 2] -= self.radii
        return pos

    # --- f(x) and J -------------------------------------------------------------------------

    def rates(self, x) -> np.ndarray:
        """f(x), the state derivative."""
        return self.evaluate(np.asarray(x, dtype=float), jacobian=False).rates

    def jacobian(self, x) -> np.ndarray:
        """J = df/dx at x (analytic; line drag's shape dependence by central differences)."""
        return self.evaluate(np.asarray(x, dtype=float), jacobian=True).jacobian

    def solve_lines(self, x: np.ndarray):
        """Line solutions at state x; raises LineSolveError when a segment cannot be solved."""
        fair = self.fairlead_positions(x)
        att = self.attachments(x)
        return tuple(solve_line(line, att[self.buoy_start[i]:self.buoy_start[i]
                                          + len(line.buoys)], fair[i], self.seabed_z)
                     for i, line in enumerate(self.lines)), fair

    def evaluate(self, x: np.ndarray, jacobian: bool = True, static: bool = False) -> Evaluation:
        """Compute f(x) and, if asked, J(x).

        Args:
            x: state.
            jacobian: also compute J.
            static: x is at rest in the current and only the static balance is wanted (its
                value, and J along at-rest states). In ``motion`` line-drag mode the line drag
                then vanishes identically, so it is skipped; J's velocity columns are then
                incomplete, so do not use it for stability.
        """
        n = self.dimension
        u, v, r, _, _, psi = x[:6]
        c, s = math.cos(psi), math.sin(psi)
        sols, fair = self.solve_lines(x)
        f = np.zeros(n)
        jac = np.zeros((n, n)) if jacobian else None
        body = np.array(self.external, dtype=float)  # (X, Y, N) on the vessel
        dbody = np.zeros((3, n)) if jacobian else None
        buoy_force = np.zeros((self.n_buoys, 3))
        dbuoy = np.zeros((self.n_buoys, 3, n)) if jacobian else None
        self._add_line_forces(sols, fair, x, body, dbody, buoy_force, dbuoy)
        if self.scenario.line_drag == 'current' or (self.scenario.line_drag == 'motion'
                                                      and not static):
            self._add_line_drag(sols, x, body, dbody, buoy_force, dbuoy)
            if jacobian:
                self._add_line_drag_shape_partials(x, dbody, dbuoy, self._line_drag_moves(x))
        # hull
        hx, hy, hn = hull_forces(u, v, r, self.hull)
        body += (hx, hy, hn)
        f[0] = (body[0] + self.mass_sway * v * r) / self.mass_surge
        f[1] = (body[1] - self.mass_surge * u * r) / self.mass_sway
        f[2] = body[2] / self.inertia
        f[3] = u * c - v * s + self.current[0]
        f[4] = u * s + v * c + self.current[1]
        f[5] = r
        vel = x[6:].reshape(-1, 6)[:, :3]
        for j in range(self.n_buoys):
            drag, ddrag = quadratic_drag(self.buoy_drag[j], self.current - vel[j])
            total = buoy_force[j] + drag
            total[2] += self.net_buoyancy[j]
            row = 6 + 6 * j
            f[row:row + 3] = total / self.buoy_mass[j]
            f[row + 3:row + 6] = vel[j]
            if jacobian:
                dbuoy[j][:, row:row + 3] -= ddrag
                jac[row:row + 3] = dbuoy[j] / self.buoy_mass[j]
                jac[row + 3:row + 6, row:row + 3] = np.eye(3)
        if jacobian:
            dbody[:, 0:3] += hull_forces_jacobian(u, v, r, self.hull)
            jac[0] = dbody[0] / self.mass_surge
            jac[0, 1] += self.mass_sway * r / self.mass_surge
            jac[0, 2] += self.mass_sway * v / self.mass_surge
            jac[1] = dbody[1] / self.mass_sway
            jac[1, 0] -= self.mass_surge * r / self.mass_sway
            jac[1, 2] -= self.mass_surge * u / self.mass_sway
            jac[2] = dbody[2] / self.inertia
            jac[3, 0:2] = (c, -s)
            jac[3, 5] = -u * s - v * c
            jac[4, 0:2] = (s, c)
            jac[4, 5] = u * c - v * s
            jac[5, 2] = 1.0
        return Evaluation(f, jac, sols, fair)

    # --- pieces -----------------------------------------------------------------------------

    def _body_map(self, psi, fairlead):
        """B with (X, Y, N) = B F for an inertial force F at a body-frame fairlead; and dB/dpsi."""
        c, s = math.cos(psi), math.sin(psi)
        fx, fy = fairlead[0], fairlead[1]
        b = np.array([[c, s, 0.0], [-s, c, 0.0], [-fx * s - fy * c, fx * c - fy * s, 0.0]])
        db = np.array([[-s, c, 0.0], [-c, -s, 0.0], [-fx * c + fy * s, -fx * s - fy * c, 0.0]])
        return b, db

    def _fairlead_partials(self, psi, fairlead):
        """d(inertial fairlead position)/d(x, y, psi), 3x3."""
        c, s = math.cos(psi), math.sin(psi)
        fx, fy = fairlead[0], fairlead[1]
        return np.array([[1.0, 0.0, -fx * s - fy * c], [0.0, 1.0, fx * c - fy * s],
                         [0.0, 0.0, 0.0]])

    def _node_columns(self, i, line):
        """State columns of the positions of each node of line i (None for the anchor)."""
        cols = [None]
        for k in range(len(line.buoys)):
            j = self.buoy_start[i] + k
            cols.append(self.buoy_columns(j))
        cols.append('vessel')
        return cols

    def _add_line_forces(self, sols, fair, x, body, dbody, buoy_force, dbuoy):
        psi = x[5]
        for i, (line, sol) in enumerate(zip(self.lines, sols)):
            forces = sol.node_forces()
            b, db = self._body_map(psi, line.fairlead)
            body += b @ forces[-1]
            nb = len(line.buoys)
            start = self.buoy_start[i]
            buoy_force[start:start + nb] += forces[1:-1]
            if dbody is None:
                continue
            k = sol.node_stiffness()
            pf = self._fairlead_partials(psi, line.fairlead)
            cols = self._node_columns(i, line)
            for m in range(1, nb + 2):  # force on node m
                rows = k[3 * m:3 * m + 3]
                d = np.zeros((3, self.dimension))
                for mm, col in enumerate(cols):
                    if col is None:
                        continue
                    block = rows[:, 3 * mm:3 * mm + 3]
                    if col == 'vessel':
                        d[:, 3:6] += block @ pf
                    else:
                        d[:, col] += block
                if m == nb + 1:
                    dbody += b @ d
                    dbody[:, 5] += db @ forces[-1]
                else:
                    dbuoy[start + m - 1] += d

    def _node_velocities(self, x, line, i):
        """Velocities of the nodes of line i [m/s] and d(fairlead velocity)/d(u, v, r)."""
        u, v, r, _, _, psi = x[:6]
        c, s = math.cos(psi), math.sin(psi)
        fx, fy, _ = line.fairlead
        rel = np.array([u - r * fy, v + r * fx])
        rot = np.array([[c, -s], [s, c]])
        v_fair = self.current + np.append(rot @ rel, 0.0)
        dv_fair = np.zeros((3, 3))
        dv_fair[0:2, 0] = rot[:, 0]
        dv_fair[0:2, 1] = rot[:, 1]
        dv_fair[0:2, 2] = rot @ np.array([-fy, fx])
        vel = x[6:].reshape(-1, 6)[:, :3]
        start = self.buoy_start[i]
        nodes = [np.zeros(3)] + [vel[start + k] for k in range(len(line.buoys))] + [v_fair]
        return nodes, dv_fair

    def _add_line_drag(self, sols, x, body, dbody, buoy_force, dbuoy):
        psi = x[5]
        mode = self.scenario.line_drag
        for i, (line, sol) in enumerate(zip(self.lines, sols)):
            nodes, dv_fair = self._node_velocities(x, line, i)
            nb = len(line.buoys)
            start = self.buoy_start[i]
            b, _ = self._body_map(psi, line.fairlead)
            # velocity columns of each node: None (anchor), a buoy's velocity, or the vessel
            vcols = [None] + [slice(6 + 6 * (start + k), 6 + 6 * (start + k) + 3)
                              for k in range(nb)] + ['vessel']
            for k, seg in enumerate(sol.segments):
                f_a, f_b, dd = segment_drag(seg, line.segment_lengths[k], line.chain, self.rho,
                                            self.current, nodes[k], nodes[k + 1], mode,
                                            derivative=dbody is not None)
                for end, force in ((k, f_a), (k + 1, f_b)):
                    d = None
                    if dbody is not None:
                        d = np.zeros((3, self.dimension))
                        for other, block in ((k, dd[end - k][0]), (k + 1, dd[end - k][1])):
                            col = vcols[other]
                            if col is None:
                                continue
                            if col == 'vessel':
                                d[:, 0:3] += block @ dv_fair
                            else:
                                d[:, col] += block
                    if end == nb + 1:
                        body += b @ force
                        if d is not None:
                            dbody += b @ d
                    elif end > 0:
                        buoy_force[start + end - 1] += force
                        if d is not None:
                            dbuoy[start + end - 1] += d

    def _line_drag_moves(self, x):
        """False in ``motion`` mode when no node moves relative to the ground."""
        if self.scenario.line_drag == 'current':
            return True
        return bool(np.any(x[0:3] != self._still_velocity(x)) or
                    np.any(x[6:].reshape(-1, 6)[:, :3] != 0.0))

    def _still_velocity(self, x):
        rel, _ = self.relative_velocity(x[5])
        return np.array([rel[0], rel[1], 0.0])

    def _line_drag_only(self, x):
        body = np.zeros(3)
        buoy_force = np.zeros((self.n_buoys, 3))
        sols, _ = self.solve_lines(x)
        self._add_line_drag(sols, x, body, None, buoy_force, None)
        return body, buoy_force

    def _add_line_drag_shape_partials(self, x, dbody, dbuoy, moving):
        """Central differences of the line drag in the position columns (shape dependence).

        When nothing moves relative to the ground in ``motion`` mode the drag is zero for every
        shape, so only the heading column (which turns the water-relative velocity) is left.
        """
        cols = [5]
        if moving:
            cols += [3, 4] + [6 + 6 * j + k for j in range(self.n_buoys) for k in (3, 4, 5)]
        for col in cols:
            step = 1e-4 if col == 5 else 1e-2
            xp, xm = x.copy(), x.copy()
            xp[col] += step
            xm[col] -= step
            bp, fp = self._line_drag_only(xp)
            bm, fm = self._line_drag_only(xm)
            dbody[:, col] += (bp - bm) / (2.0 * step)
            dbuoy[:, :, col] += (fp - fm) / (2.0 * step)

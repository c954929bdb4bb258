# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""An independent truth: the mooring in MoorDyn 2.7, the vessel on a hull that is not ours.

Test-side only (never imported by the package). :func:`run_case` simulates a scenario's
mooring in MoorDyn-C 2.7 (the ``moordyn`` wheel: lumped-mass elastic chain lines with seabed
contact, each buoy a buoyant point on a short pendant) coupled to a 3-DOF vessel (surge, sway,
yaw) integrated here with the OCIMF-style hull of ``tanker_hull.yaml`` (current coefficient
tables, linear and quadratic damping, added masses), fails a line or detaches a buoy at a given
time, and returns what the vessel's sensors read (:class:`SensorSample`, seeded noise as the
package's :class:`~moor_ros.model.integrity.field.SensorNoise` defaults: DGPS 1 m, heading
0.2 deg, current 0.05 m/s, load cells 2 % of the intact fairlead tension).

What is the package's and what is not:

- The MoorDyn file is the package's export (:func:`moor_ros.model.moordyn_scenario.from_system`
  of the scenario at the package's equilibrium; the free points' positions are only MoorDyn's
  first guesses), changed here: every infinitely stiff line type gets ``chain_ea`` (MoorDyn needs
  an elastic line), segments of ``segment_length``, and each buoy moved onto its own point tied
  by a ``pendant_length`` pendant to a joint on the line, so that a lost buoy is the pendant
  broken (``moordyn.BreakLine``) and the buoy floats away with it.
- A failed line is ``moordyn.BreakLine`` of its last MoorDyn line at the fairlead: the lines'
  state at the failure instant is MoorDyn's own, no approximation.
- The hull, added masses, damping and the coupling are this module's only. The current acts on
  the hull only (MoorDyn is given still water), as in the issue's first truth.

Time: the vessel starts at the package's equilibrium pose under the current, then settles for
``settle_s`` creeping to its own equilibrium (not sensed); sensor time 0 is the end of that.
"""

import contextlib
import copy
from dataclasses import dataclass, replace
import hashlib
import math
import os
from pathlib import Path
import tempfile

from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.integrity.conditions import Condition, INTACT
from moor_ros.model.integrity.field import noisy_sample, SensorNoise
from moor_ros.model.integrity.lowpass import LowPass
from moor_ros.model.integrity.sample import filter_current
from moor_ros.model.moordyn import LineRow, write
from moor_ros.model.moordyn_scenario import from_system
from moor_ros.model.scenario import load_raw, parse
from moor_ros.model.system import MooringSystem
from moor_ros.monitor.current import CURRENT_TIME_CONSTANT
import moordyn
import numpy as np
import yaml

HULL_FILE = Path(__file__).with_name('tanker_hull.yaml')


@dataclass(frozen=True)
class TruthSettings:
    """How the truth is discretised and run (the defaults: a 30-min case in about a minute).

    Attributes:
        rate: sensor sampling rate [Hz]; also the coupling step is 1 / rate.
        dt_moordyn: MoorDyn's internal time step (dtM) [s].
        segment_length: target MoorDyn segment length [m] (at least 2 segments a line).
        chain_ea: EA given to a line type the scenario calls inextensible [N] (the paper's
            84 mm stud-link chain: 7.1e8 N, the scenario file's comment).
        pendant_length: length of a buoy's pendant [m].
        pendant_ea: the pendant's EA [N] (it stretches about 0.24 m under the buoy's lift).
        pendant_mass_density: the pendant's mass per metre [kg/m]; it is neutrally buoyant
            and has no drag (a numerical device: its free end, once broken, must stay stable
            at ``dt_moordyn``; 10 kg/m with EA 2e7 N did not).
        settle_s: settling time before sensor time 0 [s], from the truth's static
            equilibrium (:func:`truth_equilibrium`) with extra damping.
        settle_damping: the extra linear damping while settling (surge, sway [N s/m],
            yaw [N m s/rad]), about critical.
        noise: the sensors' noise levels.
    """

    rate: float = 10.0
    dt_moordyn: float = 0.005
    segment_length: float = 50.0
    chain_ea: float = 7.1e8
    pendant_length: float = 1.0
    pendant_ea: float = 5.0e6
    pendant_mass_density: float = 1000.0
    settle_s: float = 300.0
    settle_damping: tuple = (2.0e6, 3.0e6, 1.0e11)
    noise: SensorNoise = SensorNoise()


@dataclass(frozen=True)
class Hull:
    """The truth's hull (``tanker_hull.yaml``), see that file for every number's source."""

    length: float
    draft: float
    mass: float
    inertia_yaw: float
    added_mass_surge: float
    added_mass_sway: float
    added_inertia_yaw: float
    linear_damping: tuple
    quadratic_damping: tuple
    angles: tuple
    cx: tuple
    cy: tuple
    cn: tuple

    @classmethod
    def load(cls, path=HULL_FILE) -> 'Hull':
        """Read the hull file."""
        doc = yaml.safe_load(Path(path).read_text())
        names = cls.__dataclass_fields__
        return cls(**{k: tuple(float(x) for x in v) if isinstance(v, list) else float(v)
                      for k, v in doc.items() if k in names})

    def coefficients(self, alpha: float) -> tuple:
        """Return (Cx, Cy, Cn) at the relative flow angle ``alpha`` [rad] (toward, body)."""
        a = math.degrees(math.atan2(math.sin(alpha), math.cos(alpha)))
        sign = 1.0 if a >= 0.0 else -1.0
        a = abs(a)
        return (float(np.interp(a, self.angles, self.cx)),
                sign * float(np.interp(a, self.angles, self.cy)),
                sign * float(np.interp(a, self.angles, self.cn)))


@contextlib.contextmanager
def _quiet():
    """Silence MoorDyn-C's banner and log on the process's stdout (fd 1)."""
    saved = os.dup(1)
    try:
        with open(os.devnull, 'w') as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def truth_scenario(name: str, current=None):
    """Return the parsed scenario (built-in name or YAML) with the current (speed, deg) set."""
    raw = load_raw(name)
    if current is not None:
        raw['current'] = dict(raw.get('current') or {}, speed=float(current[0]),
                              direction=float(current[1]))
    return raw, parse(raw)


def truth_equilibrium(scenario, hull: Hull, settings: TruthSettings, iterations: int = 4):
    """Return (scenario, state): the truth's static equilibrium, approximately.

    The package's line statics (elastic chain of ``chain_ea``) with no current on the lines,
    the truth hull's current load at rest as a steady external load, iterated on the heading
    (the load depends on it). MoorDyn's lumped-mass statics differ by a few per cent; the
    settling removes the rest.
    """
    raw = copy.deepcopy(scenario.source)
    for chain in (raw.get('chains') or {}).values():
        stiffness = float(chain.get('axial_stiffness', math.inf)) if isinstance(chain, dict) \
            else 0.0
        if not math.isfinite(stiffness):
            chain['axial_stiffness'] = settings.chain_ea
    a = scenario.current_direction
    current = (scenario.current_speed * math.cos(a), scenario.current_speed * math.sin(a))
    raw['current'] = dict(raw.get('current') or {}, speed=0.0)
    psi = float(find_equilibrium(MooringSystem(scenario)).state[5])
    state = None
    for _ in range(iterations):
        load = _hull_load(hull, scenario.rho, psi, current)
        raw['vessel']['external_load'] = {'surge': load[0], 'sway': load[1], 'yaw': load[2]}
        sc = parse(raw)
        eq = find_equilibrium(MooringSystem(sc), start=state)
        if not eq.converged:
            raise RuntimeError(f'{scenario.name}: no truth equilibrium: {eq.message}')
        state, psi = eq.state, float(eq.state[5])
    return sc, state


def _hull_load(hull: Hull, rho: float, psi: float, current) -> tuple:
    """Return the truth hull's current load at rest (surge, sway [N], yaw [N m]), body frame."""
    c, s = math.cos(psi), math.sin(psi)
    wx, wy = c * current[0] + s * current[1], -s * current[0] + c * current[1]
    q = 0.5 * rho * (wx * wx + wy * wy)
    cx, cy, cn = hull.coefficients(math.atan2(wy, wx))
    lt = hull.length * hull.draft
    return float(q * lt * cx), float(q * lt * cy), float(q * lt * hull.length * cn)


@dataclass
class Layout:
    """Where the scenario's lines and buoys are in the MoorDyn file (1-based numbers)."""

    fairlead_line: dict  # line name -> MoorDyn line ending at the fairlead
    fairlead_point: dict  # line name -> its fairlead point
    pendant: dict  # buoy name (line1.buoy1) -> (joint point, pendant line)


def moordyn_text(scenario, state, settings: TruthSettings) -> tuple:
    """Return (the MoorDyn file's text, :class:`Layout`) of a scenario at a state."""
    md = from_system(MooringSystem(scenario), state, f'{scenario.name}: MoorDyn truth')
    types = []
    for row in md.line_types:
        if row.axial_stiffness >= 1e15:
            row = replace(row, axial_stiffness=settings.chain_ea)
        types.append(row)
    ref = types[0]
    # neutrally buoyant and without drag (only the buoy's own loads count), heavy enough that
    # its free end after the break stays stable at dtM
    m = settings.pendant_mass_density
    pendant = replace(ref, name='pendant', axial_stiffness=settings.pendant_ea,
                      diameter=math.sqrt(4.0 * m / (math.pi * scenario.rho)), mass_density=m,
                      damping=-1.0, cd=0.0, ca=0.0, cd_axial=0.0, ca_axial=0.0, notes=())
    types.append(pendant)
    points, label_of = [], {}
    extra_points = []
    for p in md.points:
        label = dict(p.notes).get('label', '')
        label_of[p.number] = label
        if '.buoy' in label:
            buoy = replace(p, number=0, position=(p.position[0], p.position[1],
                                                  p.position[2] + settings.pendant_length))
            extra_points.append((label, buoy))
            p = replace(p, mass=0.0, volume=0.0, cda=0.0, ca=0.0,
                        notes=(('label', label + '.joint'),))
        points.append(p)
    lines = []
    for row in md.lines:
        n = max(2, math.ceil(row.length / settings.segment_length))
        lines.append(replace(row, segments=n))
    layout = Layout({}, {}, {})
    for row in lines:
        label = label_of[row.end_b]
        if label.endswith('.fairlead'):
            name = label[:-len('.fairlead')]
            layout.fairlead_line[name] = row.number
            layout.fairlead_point[name] = row.end_b
    joint_of = {label_of[p.number]: p.number for p in points}
    for label, buoy in extra_points:
        number = len(points) + 1
        points.append(replace(buoy, number=number))
        line_number = len(lines) + 1
        lines.append(LineRow(line_number, 'pendant', joint_of[label], number,
                             settings.pendant_length, 1))
        layout.pendant[label] = (joint_of[label], line_number)
    options = tuple(md.options) + (('dtM', repr(settings.dt_moordyn), 0),
                                   ('TmaxIC', '200', 0), ('threshIC', '0.001', 0),
                                   ('CdScaleIC', '2', 0), ('disableOutTime', '1', 0))
    md = replace(md, line_types=tuple(types), points=tuple(points), lines=tuple(lines),
                 options=options)
    return write(md), layout


class TruthVessel:
    """The vessel on the truth's hull, moored by MoorDyn; :meth:`advance` one coupling step."""

    def __init__(self, scenario, settings: TruthSettings = TruthSettings(), hull: Hull = None,
                 workdir: str = None):
        self.scenario = scenario
        self.settings = settings
        self.hull = hull or Hull.load()
        self.rho = float(scenario.rho)
        start_scenario, state = truth_equilibrium(scenario, self.hull, settings)
        text, self.layout = moordyn_text(start_scenario, state, settings)
        self._dir = tempfile.TemporaryDirectory(prefix='moor-truth-', dir=workdir)
        self.path = Path(self._dir.name) / 'truth.dat'
        self.path.write_text(text)
        self.eta = np.array([state[3], state[4], state[5]], dtype=float)
        self.nu = np.zeros(3)
        self.t = -float(settings.settle_s)
        self.failed_lines, self.lost_buoys = set(), set()
        cwd = os.getcwd()
        try:
            os.chdir(self._dir.name)
            with _quiet():
                self.md = moordyn.Create(str(self.path))
                moordyn.SetVerbosity(self.md, moordyn.LEVEL_ERR)
                code = moordyn.Init(self.md, self._x6(), self._v6())
        finally:
            os.chdir(cwd)
        if code != 0:
            raise RuntimeError(f'MoorDyn Init failed (code {code})')
        self._lines = {k: moordyn.GetLine(self.md, n)
                       for k, n in self.layout.fairlead_line.items()}
        self.force = self._step(0.0)  # the lines' force at the start, body frame

    def close(self):
        """Free MoorDyn's system and the temporary directory."""
        if self.md is not None:
            moordyn.Close(self.md)
            self.md = None
        self._dir.cleanup()

    def _x6(self):
        return [float(self.eta[0]), float(self.eta[1]), 0.0, 0.0, 0.0, float(self.eta[2])]

    def _v6(self):
        c, s = math.cos(self.eta[2]), math.sin(self.eta[2])
        u, v, r = self.nu
        return [c * u - s * v, s * u + c * v, 0.0, 0.0, 0.0, float(r)]

    def _step(self, dt: float) -> np.ndarray:
        """Advance MoorDyn by ``dt`` with the vessel moving linearly; return its force (body)."""
        f = moordyn.Step(self.md, self._x6(), self._v6(), self.t, dt) if dt > 0 else \
            moordyn.GetBodyForce(moordyn.GetBody(self.md, 1))
        c, s = math.cos(self.eta[2]), math.sin(self.eta[2])
        return np.array([c * f[0] + s * f[1], -s * f[0] + c * f[1], f[5]])

    def _rates(self, eta, nu, current, moor, extra) -> tuple:
        """Return (eta', nu') of the 3-DOF hull (Fossen's form, the Munk moment in Cn)."""
        h = self.hull
        psi = eta[2]
        c, s = math.cos(psi), math.sin(psi)
        u, v, r = nu
        uc, vc = c * current[0] + s * current[1], -s * current[0] + c * current[1]
        ur, vr = u - uc, v - vc
        wx, wy = -ur, -vr  # the water relative to the hull
        q = 0.5 * self.rho * (wx * wx + wy * wy)
        cx, cy, cn = h.coefficients(math.atan2(wy, wx))
        lt = h.length * h.draft
        tau = np.array([q * lt * cx, q * lt * cy, q * lt * h.length * cn]) + moor
        lin, quad = h.linear_damping, h.quadratic_damping
        # damping on the velocity over ground (the current load is the tables' alone)
        tau -= np.array([(lin[0] + extra[0]) * u + quad[0] * abs(u) * u,
                         (lin[1] + extra[1]) * v + quad[1] * abs(v) * v,
                         (lin[2] + extra[2]) * r + quad[2] * abs(r) * r])
        m, mx, my = h.mass, h.added_mass_surge, h.added_mass_sway
        # rigid-body Coriolis on the ground velocity, added-mass Coriolis on the relative one
        # (surge/sway only: its yaw part, the Munk moment, is in Cn); the current's rotation
        # in the body frame (d/dt of (uc, vc) = (r vc, -r uc)) enters through the added mass.
        tau += np.array([m * r * v + my * r * vr, -m * r * u - mx * r * ur, 0.0])
        tau += np.array([mx * r * vc, -my * r * uc, 0.0])
        nu_dot = tau / np.array([m + mx, m + my, h.inertia_yaw + h.added_inertia_yaw])
        eta_dot = np.array([c * u - s * v, s * u + c * v, r])
        return eta_dot, nu_dot

    def advance(self, dt: float, current) -> None:
        """Advance by one coupling step: MoorDyn to t + dt, then the hull (RK4).

        While settling (t < 0) an extra linear damping on the velocity over ground
        (``settle_damping``, about critical) calms the start.
        """
        extra = self.settings.settle_damping if self.t < 0.0 else (0.0, 0.0, 0.0)
        f0 = self.force
        f1 = self._step(dt)
        eta, nu = self.eta.copy(), self.nu.copy()

        def rates(e, n, a):
            return self._rates(e, n, current, (1.0 - a) * f0 + a * f1, extra)

        k1 = rates(eta, nu, 0.0)
        k2 = rates(eta + 0.5 * dt * k1[0], nu + 0.5 * dt * k1[1], 0.5)
        k3 = rates(eta + 0.5 * dt * k2[0], nu + 0.5 * dt * k2[1], 0.5)
        k4 = rates(eta + dt * k3[0], nu + dt * k3[1], 1.0)
        self.eta = eta + dt / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        self.nu = nu + dt / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        self.t += dt
        self.force = f1
        if not np.all(np.isfinite(self.eta)):
            raise RuntimeError(f'the truth diverged at t = {self.t:.1f} s')

    def fail(self, condition: Condition) -> None:
        """Break the condition's lines at the fairlead and its buoys' pendants, now."""
        for name in condition.failed_lines:
            if name in self.failed_lines:
                continue
            moordyn.BreakLine(self.md, moordyn.GetPoint(self.md, self.layout.fairlead_point[name]),
                              self._lines[name])
            self.failed_lines.add(name)
        for name in condition.lost_buoys:
            if name in self.lost_buoys:
                continue
            joint, pendant = self.layout.pendant[name]
            moordyn.BreakLine(self.md, moordyn.GetPoint(self.md, joint),
                              moordyn.GetLine(self.md, pendant))
            self.lost_buoys.add(name)

    def tensions(self) -> dict:
        """Return the fairlead tension [N] of each scenario line (0 for a failed one)."""
        return {name: 0.0 if name in self.failed_lines else
                float(moordyn.GetLineFairTen(line)) for name, line in self._lines.items()}


@dataclass(frozen=True)
class SlowCurrent:
    """A seeded, slowly varying current: the steady current's speed and direction drifting.

    ``speed(t) = U (1 + speed_amplitude s(t))`` and ``direction(t) = D + direction_amplitude
    d(t)``, where ``s`` and ``d`` are each a sum of ``components`` sines with periods drawn
    uniformly in [``period_min_s``, ``period_max_s``], random phases and random weights that
    sum to 1 (so ``|s|, |d| <= 1``); everything drawn from ``numpy.random.default_rng(seed)``.
    A frozen value: its fields are part of the truth's cache key, so a drifting run is cached.

    The defaults (docs/validation.md §10): periods of 20-60 min, speed within ±12 %, direction
    within ±12°: the slow, sub-tidal variation of a current (eddies, internal tides and
    inertial motion, seen over tens of minutes), faster than the 12.4 h tide and slower than
    the monitor's 300 s current filter. They are this harness's assumption, not a measured
    spectrum; a wave-frequency or gust-like current is not modelled.
    """

    seed: int = 0
    speed_amplitude: float = 0.12
    direction_amplitude: float = 12.0
    period_min_s: float = 1200.0
    period_max_s: float = 3600.0
    components: int = 3

    def _terms(self) -> tuple:
        """Return (angular frequencies, phases, weights), each of shape (2, components)."""
        rng = np.random.default_rng(self.seed)
        shape = (2, self.components)
        omega = 2.0 * math.pi / rng.uniform(self.period_min_s, self.period_max_s, shape)
        phase = rng.uniform(0.0, 2.0 * math.pi, shape)
        weight = rng.uniform(0.5, 1.0, shape)
        return omega, phase, weight / weight.sum(axis=1, keepdims=True)

    def function(self, speed: float, direction: float):
        """Return t -> (speed [m/s], direction toward [deg]): a steady current, drifting."""
        omega, phase, weight = self._terms()

        def at(t):
            s, d = (weight * np.sin(omega * t + phase)).sum(axis=1)
            return (speed * (1.0 + self.speed_amplitude * float(s)),
                    direction + self.direction_amplitude * float(d))
        return at


def _drift_function(scenario_name: str, current, drift: SlowCurrent):
    """Return t -> (speed, deg): the scenario's or the (speed, deg) current, drifting."""
    if callable(current):
        raise ValueError('a drift applies to a steady current, not to a function')
    if current is None:
        _, scenario = truth_scenario(scenario_name)
        current = (scenario.current_speed, math.degrees(scenario.current_direction))
    return drift.function(*(float(v) for v in current))


def _current_function(scenario, current):
    """Return t -> (cx, cy) [m/s]: the scenario's, a (speed, deg) or a t -> (speed, deg)."""
    if current is None:
        a = scenario.current_direction
        c = (scenario.current_speed * math.cos(a), scenario.current_speed * math.sin(a))
        return lambda t: c
    if callable(current):
        def at(t):
            speed, direction = current(t)
            a = math.radians(direction)
            return speed * math.cos(a), speed * math.sin(a)
        return at
    speed, direction = (float(v) for v in current)
    c = (speed * math.cos(math.radians(direction)), speed * math.sin(math.radians(direction)))
    return lambda t: c


@dataclass(frozen=True)
class Trajectory:
    """The noise-free truth of one run, sampled at the sensor rate (sensor time from 0).

    Attributes:
        t: times [s], shape (n,).
        eta: pose (x [m], y [m], psi [rad]) in the mooring frame, (n, 3).
        nu: velocity over ground (u, v [m/s], r [rad/s]) in the body frame, (n, 3).
        current: the true current (cx, cy) [m/s], (n, 2).
        names: the scenario's line names.
        tensions: fairlead tensions [N] per line (0 once failed), (n, len(names)).
    """

    t: np.ndarray
    eta: np.ndarray
    nu: np.ndarray
    current: np.ndarray
    names: tuple
    tensions: np.ndarray


_TRAJECTORIES = {}
_CACHE_SIZE = 4  # trajectories kept in memory (a 30-min run is about 2 MB)


def trajectory(scenario_name: str, failure=None, at_s: float = 600.0,
               duration_s: float = 1800.0, current=None,
               settings: TruthSettings = TruthSettings(),
               drift: SlowCurrent = None) -> Trajectory:
    """Return the noise-free truth of one run (cached in memory: seeds and load cells share it).

    Arguments as :func:`run_case`. The failure is applied at the first sample at or after
    ``at_s``.
    """
    condition = _condition(failure)
    key = _key(scenario_name, condition, at_s, duration_s, current, settings, drift)
    hit = _TRAJECTORIES.get(key)
    if hit is not None:
        return hit
    cache = _cache_file(key)
    if cache is not None and cache.exists():
        with np.load(cache) as data:
            result = Trajectory(data['t'], data['eta'], data['nu'], data['current'],
                                tuple(str(n) for n in data['names']), data['tensions'])
        _TRAJECTORIES[key] = result
        return result
    if drift is not None:  # the drift around the scenario's or the given steady current
        current = _drift_function(scenario_name, current, drift)
    steady = current if current is not None and not callable(current) else None
    if callable(current):
        steady = current(-settings.settle_s)
    _, scenario = truth_scenario(scenario_name, steady)
    current_of = _current_function(scenario, current)
    dt = 1.0 / settings.rate
    names = tuple(spec.name for spec in scenario.lines)
    n = int(math.floor(duration_s * settings.rate + 1e-9)) + 1
    out_t, out_eta, out_nu = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3))
    out_c, out_f = np.zeros((n, 2)), np.zeros((n, len(names)))
    vessel = TruthVessel(scenario, settings)
    try:
        while vessel.t < -0.5 * dt:
            vessel.advance(dt, current_of(vessel.t))
        vessel.t = 0.0
        for k in range(n):
            t = k / settings.rate
            if k:
                vessel.advance(dt, current_of(t - dt))
                vessel.t = t
            if condition.damaged and t >= at_s and not (vessel.failed_lines or
                                                        vessel.lost_buoys):
                vessel.fail(condition)
            tensions = vessel.tensions()
            out_t[k], out_eta[k], out_nu[k] = t, vessel.eta, vessel.nu
            out_c[k] = current_of(t)
            out_f[k] = [tensions[name] for name in names]
    finally:
        vessel.close()
    result = Trajectory(out_t, out_eta, out_nu, out_c, names, out_f)
    if cache is not None:
        cache.parent.mkdir(parents=True, exist_ok=True)
        partial = cache.with_suffix('.part.npz')
        np.savez(partial, t=out_t, eta=out_eta, nu=out_nu, current=out_c,
                 names=np.array(names), tensions=out_f)
        partial.replace(cache)
    if len(_TRAJECTORIES) >= _CACHE_SIZE:
        _TRAJECTORIES.pop(next(iter(_TRAJECTORIES)))
    _TRAJECTORIES[key] = result
    return result


CACHE_ENV = 'MOOR_TRUTH_CACHE'
"""Environment variable naming a folder where trajectories are kept between processes."""


def _key(scenario_name, condition, at_s, duration_s, current, settings, drift=None) -> tuple:
    """Return a trajectory's key: what the truth depends on (not the sensors' noise).

    ``settings.noise`` is left out (None): the noise does not change the truth, and a new
    noise field would otherwise orphan every cached trajectory. A drift is appended only when
    there is one.
    """
    key = (scenario_name, condition, float(at_s), float(duration_s),
           current if callable(current) or current is None else tuple(current),
           replace(settings, noise=None))
    return key if drift is None else key + (drift,)


def cached(scenario_name: str, failure=None, at_s: float = 600.0, duration_s: float = 1800.0,
           current=None, settings: TruthSettings = TruthSettings(),
           drift: SlowCurrent = None) -> bool:
    """Return whether :func:`trajectory` of these arguments is in the disk cache already."""
    path = _cache_file(_key(scenario_name, _condition(failure), at_s, duration_s, current,
                            settings, drift))
    return path is not None and path.exists()


def _cache_file(key):
    """Return the cache file of a trajectory key, or None (no cache folder, or a function)."""
    folder = os.environ.get(CACHE_ENV)
    if not folder or callable(key[4]):
        return None
    digest = hashlib.sha256(repr(key).encode()).hexdigest()[:20]
    return Path(folder) / f'{key[0].replace("/", "_")}-{digest}.npz'


def sensed(truth: Trajectory, seed: int = 0, load_cells: bool = True,
           noise: SensorNoise = SensorNoise()) -> list:
    """Return the sensors' readings of a truth (raw :class:`SensorSample` list, seeded noise).

    The field vessel's noise model (:func:`moor_ros.model.integrity.field.noisy_sample`, as
    :meth:`~moor_ros.model.integrity.field.FieldVessel.sample`): one draw of 8 + lines normals
    per sample whether or not load cells are read; the load cells' noise is relative to each
    line's fairlead tension at t = 0 (a failed line reads 0 plus noise); no anemometer.
    """
    rng = np.random.default_rng(seed)
    names = truth.names
    ranges = dict(zip(names, truth.tensions[0].tolist()))
    tensions = truth.tensions.tolist()
    return [noisy_sample(noise, rng, t, pose, velocity, current, names,
                         dict(zip(names, tensions[k])) if load_cells else None, ranges)
            for k, (t, pose, velocity, current) in enumerate(zip(
                truth.t.tolist(), truth.eta.tolist(), truth.nu.tolist(),
                truth.current.tolist()))]


def _condition(failure) -> Condition:
    """Return the Condition of ``failure``: None, a Condition, or a spec (line3, line1.buoy1)."""
    if failure is None or failure == 'intact':
        return INTACT
    if isinstance(failure, Condition):
        return failure
    return Condition.from_spec(str(failure))


def run_case(scenario_name: str, failure=None, at_s: float = 600.0, duration_s: float = 1800.0,
             seed: int = 0, load_cells: bool = True, current=None, raw: bool = False,
             settings: TruthSettings = TruthSettings(), drift: SlowCurrent = None) -> list:
    """Return the sensor samples of one MoorDyn-truth run.

    Args:
        scenario_name: a built-in scenario (``paper-g2``, ``paper-g1``) or a scenario YAML.
        failure: None (intact), a damage spec (``line3``, ``line1.buoy1``) or a Condition.
        at_s: sensor time of the failure [s].
        duration_s: sensor time simulated [s] (samples at ``settings.rate``, t = 0 first).
        seed: noise seed.
        load_cells: fairlead tensions in the samples (else empty).
        current: None (the scenario's), (speed [m/s], direction toward [deg]), or a function
            t -> (speed, direction) for a varying current (sensor time; t < 0 while settling).
        raw: return the sensors' readings as they are (what the bag holds); by default the
            current is low-passed as the monitor does (``filter_current``, 300 s), which is what
            :func:`moor_ros.monitor.integrity.replay` must be given.
        settings: the discretisation (:class:`TruthSettings`).
        drift: a :class:`SlowCurrent`: the steady current (``current`` or the scenario's)
            drifts slowly in speed and direction (cacheable, unlike a function).
    """
    samples = sensed(trajectory(scenario_name, failure, at_s, duration_s, current, settings,
                                drift), seed, load_cells, settings.noise)
    if raw:
        return samples
    low = LowPass(CURRENT_TIME_CONSTANT)
    return [filter_current(s, low) for s in samples]

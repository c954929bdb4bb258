# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Scenario files: a spread mooring system in YAML, validated on load, with overrides.

A scenario is read with ``yaml.safe_load`` into a plain dictionary (:func:`load_raw`), the
canonical overrides are applied to that dictionary (:func:`apply_overrides`), and
:func:`parse` validates every field and returns a frozen :class:`Scenario`. Every error is a
:class:`ScenarioError` naming the field, its value and the allowed range.
"""

import copy
from dataclasses import dataclass, replace
from importlib import resources
import math
from pathlib import Path
import stat

from moor_ros.model.errors import ScenarioError
from moor_ros.model.hull import registry as hull_models
from moor_ros.model.hull.all_angle import HullCoefficients
from moor_ros.model.lines.drag import registry as line_drags
from moor_ros.model.lines.line import Buoy, Chain
from moor_ros.model.parameters import CANONICAL, CURRENT, PARAMETERS
import yaml


LINE_DRAG_MODES = line_drags.names()
"""The registered line-drag formulations (:data:`.lines.drag.registry.FORMULATIONS`)."""
CURRENT_PROFILES = ('uniform', 'linear')


@dataclass(frozen=True)
class Vessel:
    """Rigid-body and hull data of the moored vessel (SI units, body frame FLU)."""

    mass: float
    added_mass_surge: float
    added_mass_sway: float
    inertia_yaw: float
    added_inertia_yaw: float
    hull: HullCoefficients
    beam: float  # [m], for drawing
    external_load: tuple  # (X [N], Y [N], N [N m]) steady, body frame
    initial_pose: tuple  # (x [m], y [m], heading [rad])
    hull_model: str = hull_models.DEFAULT  # vessel.hull.model, a name of hull.registry.HULL_MODELS


@dataclass(frozen=True)
class LineSpec:
    """One line as the scenario gives it (anchor possibly still to be placed)."""

    name: str
    fairlead: tuple  # body frame [m]
    orientation: float  # [rad] from the vessel X axis
    length: float  # [m]
    chain: Chain
    buoy_distances: tuple  # [m] from the fairlead, nearest first
    buoys: tuple  # Buoy, nearest to the fairlead first
    anchor: tuple  # inertial [m], or None when placed by pretension
    pretension: float  # [N] horizontal, or None
    reference_buoys: tuple  # design buoys the pretension is given for
    reference_distances: tuple  # [m] their distances from the fairlead
    sections: tuple = None  # ((Chain, length [m]), ...) anchor -> fairlead; None: one chain
    clumps: tuple = ()  # Clump, nearest to the fairlead first
    clump_distances: tuple = ()  # [m] their distances from the fairlead


@dataclass(frozen=True)
class Scenario:
    """A validated scenario."""

    name: str
    water_depth: float  # [m]
    rho: float  # [kg/m^3]
    g: float  # [m/s^2]
    current_speed: float  # [m/s]
    current_direction: float  # [rad] the water flows toward, inertial
    vessel: Vessel
    lines: tuple
    buoy_drag: bool
    line_drag: str
    source: dict  # the (overridden) raw dictionary, for re-publishing
    line_drag_options: tuple = ()  # (key, value) pairs of the line-drag formulation
    buoy_drag_heave: bool = True  # False: buoy drag in surge and sway only
    current_profile: str = 'uniform'  # or 'linear': U_c (1 + z/h), zero at the seabed

    def with_values(self, **values) -> 'Scenario':
        """Return the scenario with other canonical values.

        The values of :mod:`.parameters`, in their units. Re-derived from :attr:`source`: the
        same as ``parse(apply_overrides(source, values))``, whose ``source`` it carries. A
        change of the current alone is not parsed again (the current enters nothing else of the
        scenario).

        Raises:
            ScenarioError: an unknown name or a value the scenario refuses.
        """
        if not values or not set(values) <= set(CURRENT):
            return parse(apply_overrides(self.source, values))
        current = dict(self.source.get('current') or {})
        for key, value in values.items():
            current[PARAMETERS[key].yaml_path.partition('.')[2]] = \
                float(value) if isinstance(value, (int, float)) and \
                not isinstance(value, bool) else value
        speed, direction = _current(_Fields(current, 'current'))
        return replace(self, current_speed=speed, current_direction=direction,
                       source=dict(self.source, current=current))


DEFAULT_SCENARIO = 'paper-g2'
"""The built-in scenario every command and node uses when none is given."""


def builtin_names():
    """Names of the built-in scenarios."""
    folder = resources.files('moor_ros.model') / 'scenarios'
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith('.yaml'))


def load_raw(name_or_path: str) -> dict:
    """Read a built-in scenario by name, or a YAML file by path, with a safe loader.

    Only plain YAML data is accepted (``yaml.safe_load``: no Python tags, nothing executed);
    the file is only read, never written, and a scenario names no other files.

    Raises:
        ScenarioError: unknown name, unreadable file, malformed or refused YAML, or not a
            mapping.
    """
    if name_or_path in builtin_names():
        text = (resources.files('moor_ros.model') / 'scenarios' /
                f'{name_or_path}.yaml').read_text(encoding='utf-8')
        origin = f'built-in scenario {name_or_path}'
    else:
        path = Path(name_or_path)
        if not path.suffix and not path.exists():
            raise ScenarioError(f'unknown scenario {name_or_path!r} (built-ins: '
                                f'{", ".join(builtin_names())}; or give a YAML file)')
        try:
            text = _read_capped(path)
        except OSError as err:
            raise ScenarioError(f'cannot read scenario file {name_or_path}: '
                                f'{err.strerror or err}') from None
        except UnicodeDecodeError as err:
            raise ScenarioError(f'cannot read scenario file {name_or_path}: not UTF-8 text '
                                f'(byte {err.start}: {err.reason})') from None
        origin = str(path)
    try:
        data = yaml.safe_load(text)
    except RecursionError:
        raise ScenarioError(f'{origin}: malformed YAML: nested too deeply') from None
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' at line {mark.line + 1}' if mark is not None else ''
        problem = getattr(err, 'problem', None) or err
        if isinstance(err, yaml.constructor.ConstructorError):  # e.g. a !!python tag
            problem = f'{problem} (only plain YAML data is accepted: safe loader)'
        raise ScenarioError(f'{origin}: malformed YAML{where}: {problem}') from None
    if not isinstance(data, dict):
        raise ScenarioError(f'{origin}: a scenario must be a YAML mapping, got '
                            f'{type(data).__name__}')
    return data


MAX_SCENARIO_BYTES = 4 * 1024 * 1024
"""A scenario file larger than this is refused (a real one is a few kB)."""


def _read_capped(path: Path) -> str:
    """Return the text of a regular file of at most :data:`MAX_SCENARIO_BYTES`.

    Devices and FIFOs are refused, never read.
    """
    mode = path.stat().st_mode
    if not stat.S_ISREG(mode):
        raise ScenarioError(f'cannot read scenario file {path}: not a regular file')
    with open(path, 'rb') as handle:
        data = handle.read(MAX_SCENARIO_BYTES + 1)
    if len(data) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f'scenario file {path}: larger than {MAX_SCENARIO_BYTES} bytes')
    return data.decode('utf-8')


def load(name_or_path: str, overrides=None) -> Scenario:
    """Load, override and validate a scenario."""
    return parse(apply_overrides(load_raw(name_or_path), overrides or {}))


def parse_override(text: str):
    """Split a ``key=value`` override; the value must be a finite number."""
    key, sep, value = text.partition('=')
    key = key.strip()
    if not sep or not key:
        raise ScenarioError(f'malformed override {text!r}: expected key=value')
    if key not in CANONICAL:
        raise ScenarioError(f'unknown override key {key!r} (allowed: {", ".join(CANONICAL)})')
    try:
        number = float(value)
    except ValueError:
        raise ScenarioError(f'override {key}={value!r}: not a number') from None
    if not math.isfinite(number):
        raise ScenarioError(f'override {key}={value!r}: must be finite')
    return key, number


def apply_overrides(raw: dict, overrides: dict) -> dict:
    """Return a copy of the raw scenario with canonical overrides applied to all lines/buoys.

    ``suspended_length`` sets the distance of each line's fairlead-nearest buoy from the
    fairlead and moves the line's other buoys with it; ``buoy_diameter`` sets every buoy's
    diameter (their weight follows when given per diameter squared). The anchors placed by
    pretension depend only on the depth and the reference design, so they move only with
    ``water_depth``.
    """
    data = copy.deepcopy(raw)
    if any(key in PARAMETERS and PARAMETERS[key].moves_buoys for key in overrides):
        _freeze_reference_design(data)
    for key, value in overrides.items():
        if key not in PARAMETERS:
            raise ScenarioError(f'unknown override key {key!r} (allowed: '
                                f'{", ".join(CANONICAL)})')
        PARAMETERS[key].write(data, value)
    return data


def freeze_reference_design(raw: dict) -> dict:
    """Return a copy of the raw scenario whose anchors name the buoys they were placed for.

    Every pretension-placed anchor gets ``anchor.reference_buoys``, so that changing or removing
    the line's buoys leaves the anchor where it is.
    """
    data = copy.deepcopy(raw)
    _freeze_reference_design(data)
    return data


def _freeze_reference_design(data):
    """Keep the buoys a pretension was given for as the anchors' reference design."""
    for line in data.get('lines') or []:
        if not isinstance(line, dict) or not isinstance(line.get('anchor'), dict):
            continue
        anchor = line['anchor']
        if anchor.get('pretension') is not None and anchor.get('reference_buoys') is None:
            anchor['reference_buoys'] = copy.deepcopy(line.get('buoys') or [])


def _float_or_text(text, allow_inf):
    if allow_inf and text.strip().lower() in ('inf', '.inf'):
        return math.inf
    try:
        return float(text)
    except ValueError:
        return text


def _finite_float(value, allow_inf, name):
    """float(value); an integer too large for a float is refused like infinity."""
    try:
        return float(value)
    except OverflowError:
        if allow_inf:
            return math.inf if value > 0 else -math.inf
        raise ScenarioError(f'{name} = {str(value)[:20]}... ({len(str(value))} digits): must '
                            f'be finite') from None


class _Fields:
    """Typed, range-checked access to one mapping of the raw scenario."""

    def __init__(self, data, path):
        if not isinstance(data, dict):
            raise ScenarioError(f'{path or "scenario"}: expected a mapping, got '
                                f'{type(data).__name__} {data!r}')
        self.data = data
        self.path = path

    def name(self, key):
        return f'{self.path}.{key}' if self.path else key

    def has(self, key):
        return self.data.get(key) is not None

    def raw(self, key, default=...):
        if key not in self.data or self.data[key] is None:
            if default is ...:
                raise ScenarioError(f'{self.name(key)}: required field is missing')
            return default
        return self.data[key]

    def number(self, key, default=..., minimum=None, maximum=None, positive=False,
               allow_inf=False):
        value = self.raw(key, default)
        if isinstance(value, str):  # YAML 1.1 reads 1.5e8 (no exponent sign) as a string
            value = _float_or_text(value, allow_inf)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f'{self.name(key)} = {value!r}: must be a number')
        value = _finite_float(value, allow_inf, self.name(key))
        if math.isnan(value) or (math.isinf(value) and not allow_inf):
            raise ScenarioError(f'{self.name(key)} = {value!r}: must be finite')
        if positive and not value > 0.0:
            raise ScenarioError(f'{self.name(key)} = {value:g}: must be > 0')
        if minimum is not None and value < minimum:
            raise ScenarioError(f'{self.name(key)} = {value:g}: must be >= {minimum:g}')
        if maximum is not None and value > maximum:
            raise ScenarioError(f'{self.name(key)} = {value:g}: must be <= {maximum:g}')
        return value

    def vector(self, key, size, default=...):
        value = self.raw(key, default)
        if (not isinstance(value, (list, tuple)) or len(value) != size
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           for v in value)):
            raise ScenarioError(f'{self.name(key)} = {value!r}: must be a list of {size} '
                                f'numbers')
        numbers = tuple(_finite_float(v, False, self.name(key)) for v in value)
        if not all(math.isfinite(v) for v in numbers):
            raise ScenarioError(f'{self.name(key)} = {value!r}: must be finite')
        return numbers

    def section(self, key, default=...):
        return _Fields(self.raw(key, default), self.name(key))

    def choice(self, key, options, default=...):
        value = self.raw(key, default)
        if value is False:
            value = 'off'
        if value not in options:
            raise ScenarioError(f'{self.name(key)} = {value!r}: must be one of '
                                f'{", ".join(map(str, options))}')
        return value

    def flag(self, key, default=...):
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise ScenarioError(f'{self.name(key)} = {value!r}: must be true or false')
        return value


def parse(raw: dict) -> Scenario:
    """Validate a raw scenario dictionary and build the :class:`Scenario`."""
    top = _Fields(raw, '')
    name = str(top.raw('name', 'unnamed'))
    water = top.section('water')
    rho = water.number('density', positive=True, maximum=2000.0)
    g = water.number('gravity', positive=True, maximum=100.0)
    depth = water.number('depth', positive=True, maximum=PARAMETERS['water_depth'].high)
    current = top.section('current')
    speed, direction = _current(current)
    vessel = _parse_vessel(top.section('vessel'), rho)
    chains = top.section('chains')
    chain_types = {key: _parse_chain(chains.section(key)) for key in chains.data}
    lines_raw = top.raw('lines')
    if not isinstance(lines_raw, list) or not lines_raw:
        raise ScenarioError(f'lines = {lines_raw!r}: must be a non-empty list')
    lines = tuple(_parse_line(_Fields(item, f'lines[{i}]'), chain_types, rho, g, depth)
                  for i, item in enumerate(lines_raw))
    names = [line.name for line in lines]
    if len(set(names)) != len(names):
        raise ScenarioError(f'lines: names must be unique, got {names}')
    profile = current.choice('profile', CURRENT_PROFILES, 'uniform')
    drag = top.section('drag', {})
    buoy_drag = drag.raw('buoys', True)
    if not (isinstance(buoy_drag, bool) or buoy_drag == 'horizontal'):
        raise ScenarioError(f'drag.buoys = {buoy_drag!r}: must be true, false or horizontal '
                            f'(surge and sway only)')
    line_drag, options = line_drags.parse(drag.raw('lines', line_drags.DEFAULT))
    if profile != 'uniform' and line_drag in ('current', 'motion'):
        raise ScenarioError(f'current.profile = {profile!r}: the {line_drag!r} line drag '
                            f'assumes a uniform current (use published or off)')
    return Scenario(name=name, water_depth=depth, rho=rho, g=g, current_speed=speed,
                    current_direction=direction, vessel=vessel, lines=lines,
                    buoy_drag=buoy_drag is not False, line_drag=line_drag,
                    source=copy.deepcopy(raw), line_drag_options=options,
                    buoy_drag_heave=buoy_drag is True, current_profile=profile)


def _current(current: _Fields) -> tuple:
    """(speed [m/s], direction [rad]) of the scenario's ``current`` section."""
    speed, direction = PARAMETERS['current_speed'], PARAMETERS['current_direction']
    return (current.number('speed', minimum=speed.low, maximum=speed.high),
            math.radians(current.number('direction', minimum=direction.low,
                                        maximum=direction.high)))


def _parse_vessel(f: _Fields, rho: float) -> Vessel:
    hull = f.section('hull')
    try:
        coeffs = HullCoefficients(
            rho=rho, length=f.number('length', positive=True),
            draft=f.number('draft', positive=True), x0=hull.number('x0'),
            xvr=hull.number('xvr'), yv=hull.number('yv'), yr=hull.number('yr'),
            nv=hull.number('nv'), nr=hull.number('nr'),
            cross_flow_drag=hull.number('cross_flow_drag', minimum=0.0))
        model = hull.raw('model', hull_models.DEFAULT)
        hull_models.make(model, coeffs)  # validated by building it once
    except ScenarioError:
        raise
    except ValueError as err:
        raise ScenarioError(f'vessel.hull: {err}') from None
    load = f.section('external_load', {})
    pose = f.section('initial_pose', {})
    return Vessel(
        mass=f.number('mass', positive=True),
        added_mass_surge=f.number('added_mass_surge', minimum=0.0),
        added_mass_sway=f.number('added_mass_sway', minimum=0.0),
        inertia_yaw=f.number('inertia_yaw', positive=True),
        added_inertia_yaw=f.number('added_inertia_yaw', minimum=0.0),
        hull=coeffs,
        beam=f.number('beam', positive=True),
        external_load=(load.number('surge', 0.0), load.number('sway', 0.0),
                       load.number('yaw', 0.0)),
        initial_pose=(pose.number('x', 0.0), pose.number('y', 0.0),
                      math.radians(pose.number('heading', 0.0, -360.0, 360.0))),
        hull_model=model)


def _parse_chain(f: _Fields) -> Chain:
    return Chain(weight=f.number('weight', positive=True),
                 axial_stiffness=f.number('axial_stiffness', math.inf, positive=True,
                                          allow_inf=True),
                 diameter=f.number('diameter', positive=True, maximum=2.0),
                 cd_normal=f.number('cd_normal', minimum=0.0, maximum=10.0),
                 cd_tangential=f.number('cd_tangential', minimum=0.0, maximum=10.0),
                 breaking_strength=f.number('breaking_strength', None, positive=True)
                 if f.has('breaking_strength') else None)


def _parse_buoy(f: _Fields) -> Buoy:
    diameter = f.number('diameter', positive=True, maximum=PARAMETERS['buoy_diameter'].high)
    if f.has('weight') == f.has('weight_per_diameter_squared'):
        raise ScenarioError(f'{f.path}: give exactly one of weight [N] and '
                            f'weight_per_diameter_squared [N/m^2]')
    if f.has('weight'):
        weight = f.number('weight', minimum=0.0)
    else:
        weight = f.number('weight_per_diameter_squared', minimum=0.0) * diameter ** 2
    return Buoy(diameter=diameter, weight=weight,
                drag_coefficient=f.number('drag_coefficient', minimum=0.0, maximum=10.0))


def _parse_line(f: _Fields, chains: dict, rho: float, g: float, depth: float) -> LineSpec:
    name = str(f.raw('name'))
    chain_name = f.raw('chain')
    if not isinstance(chain_name, (str, int, float)) or chain_name not in chains:
        raise ScenarioError(f'{f.name("chain")} = {chain_name!r}: not one of the chains '
                            f'{sorted(map(str, chains))}')
    length = f.number('length', positive=True, maximum=1e5)
    fairlead = f.vector('fairlead', 3)
    if not -depth < fairlead[2] <= 0.0:
        raise ScenarioError(f'{f.name("fairlead")} z = {fairlead[2]:g}: must lie in the '
                            f'water column (-{depth:g} < z <= 0)')
    buoys, distances = _parse_buoys(f, 'buoys', length)
    anchor = f.section('anchor')
    if anchor.has('position') == anchor.has('pretension'):
        raise ScenarioError(f'{anchor.path}: give exactly one of position [x, y, z] and '
                            f'pretension [N]')
    position = pretension = None
    ref_buoys, ref_distances = buoys, distances
    if anchor.has('position'):
        position = anchor.vector('position', 3)
        if not -depth - 1e-9 <= position[2] < 0.0:
            raise ScenarioError(f'{anchor.name("position")} z = {position[2]:g}: must be on '
                                f'or above the seabed at -{depth:g} m')
    else:
        pretension = anchor.number('pretension', positive=True)
        if anchor.has('reference_buoys'):
            ref_buoys, ref_distances = _parse_buoys(anchor, 'reference_buoys', length)
    for buoy in buoys:
        if buoy.net_buoyancy(rho, g) <= 0.0:
            raise ScenarioError(f'{f.path}.buoys: a buoy of diameter {buoy.diameter:g} m is '
                                f'not buoyant (net buoyancy {buoy.net_buoyancy(rho, g):g} N)')
    return LineSpec(name=name, fairlead=fairlead,
                    orientation=math.radians(f.number('orientation', minimum=-360.0,
                                                      maximum=360.0)),
                    length=length, chain=chains[chain_name], buoy_distances=distances,
                    buoys=buoys, anchor=position, pretension=pretension,
                    reference_buoys=ref_buoys, reference_distances=ref_distances)


def _parse_buoys(f: _Fields, key: str, length: float):
    items = f.raw(key, [])
    if not isinstance(items, list):
        raise ScenarioError(f'{f.name(key)} = {items!r}: must be a list')
    buoys, distances = [], []
    for i, item in enumerate(items):
        b = _Fields(item, f'{f.name(key)}[{i}]')
        buoys.append(_parse_buoy(b))
        distances.append(b.number('distance_from_fairlead', positive=True))
    for i, dist in enumerate(distances):
        previous = distances[i - 1] if i else 0.0
        if dist <= previous or dist >= length:
            what = 'suspended_length' if i == 0 else 'distance_from_fairlead'
            raise ScenarioError(
                f'{f.name(key)}[{i}].distance_from_fairlead ({what}) = {dist:g} m: must lie '
                f'between {previous:g} m and the line length {length:g} m, increasing')
    return tuple(buoys), tuple(distances)

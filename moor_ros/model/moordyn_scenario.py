# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""What a MoorDyn file's rows mean here: the scenario a file describes, a solved system as rows.

:func:`to_scenario` walks the points and lines of a file (:mod:`moor_ros.model.moordyn`) from
each anchor to a fairlead and returns a raw scenario in the scenario syntax of line types,
sections and attachments at distances from the anchor (docs/moordyn.md §2).
:func:`from_system` turns a solved :class:`~moor_ros.model.system.MooringSystem` into rows
(docs/moordyn.md §3). What a MoorDyn file cannot hold (a line type's kind, nominal diameter
and breaking strength, the lines' names) rides in ``# moor: key=value`` comments, which
MoorDyn and MoorPy skip and :func:`to_scenario` reads back.
"""

import copy
import math
import re

from moor_ros.model.errors import ModelError, MoorDynFileError
from moor_ros.model.held import attachment_points
from moor_ros.model.moordyn import (attachment_kind, BodyRow, LineRow, LineTypeRow,
                                    MoorDynFile, PointRow)

EA_INEXTENSIBLE = 1.0e15
"""EA [N] written for an inextensible line (``axial_stiffness: .inf``); read back as ``.inf``
(any EA at or above it)."""
SEGMENT_LENGTH = 20.0
"""[m] the length of a MoorDyn segment the export aims at (NumSegs = length / this, rounded
up)."""
MIN_SEGMENTS = 10
"""The fewest segments an exported MoorDyn line gets."""
LINE_DAMPING = -1.0
"""BA/-zeta written: critical internal damping (MoorDyn's negative = damping ratio); no statics
depend on it."""
SPHERE_ADDED_MASS = 0.5
"""Ca written for a buoy (a sphere): its added mass is rho V / 2, as the model's
(docs/model.md §3)."""
DEFAULTS = {'g': 9.81, 'rho': 1025.0}
"""MoorDyn-C's defaults of the options a file may leave out."""
_KINDS = (('fibre', ('poly', 'fibre', 'fiber', 'nylon', 'rope', 'hmpe', 'dyneema', 'aramid',
                     'synthetic')),
          ('wire', ('wire', 'cable', 'spiral', 'strand')),
          ('chain', ('chain',)))
"""Words of a line type's name that tell its kind, the first found wins (else chain)."""


# --- the scenario a file describes -----------------------------------------------------------

def to_scenario(md: MoorDynFile, vessel: dict, name: str) -> tuple:
    """Return (raw scenario, notes) of the mooring a file describes (docs/moordyn.md §2).

    Each line of the scenario is a path anchor -> (lines and free points) -> fairlead of the
    file. Fixed points are anchors; Vessel/Coupled points and the points of the one coupled
    body are fairleads in the vessel's frame; free points with net buoyancy are buoys, with net
    weight clumps, and without mass and volume joints between sections.

    Args:
        md: the file's rows (:func:`moor_ros.model.moordyn.read`).
        vessel: the raw scenario the vessel's own data come from: its ``vessel`` section and,
            when there, ``current`` and ``drag``. Its ``initial_pose`` becomes the file's
            vessel pose (the body's, or the origin).
        name: the scenario's name.

    Returns:
        (the raw scenario dictionary, notes on what the file held that is not imported).

    Raises:
        MoorDynFileError: what has no equivalent here, one line naming the file's line.
    """
    notes = []
    depth, rho, g = _environment(md, notes)
    pose = _pose(md)
    points = {p.number: p for p in md.points}
    types = {t.name: t for t in md.line_types}
    paths = _paths(md, points)
    used = sorted({row.line_type for _, steps in paths for row, _ in steps},
                  key=[t.name for t in md.line_types].index)
    lines = [_line_dict(md, start, steps, points, pose, depth, rho, g, notes)
             for start, steps in paths]
    _name_lines(lines, [(points[start], points[steps[-1][1]]) for start, steps in paths])
    if not isinstance(vessel.get('vessel'), dict):
        raise MoorDynFileError(f'{md.origin}: the vessel data (--vessel) have no vessel section')
    own = copy.deepcopy(vessel['vessel'])
    own['initial_pose'] = {'x': pose[0], 'y': pose[1], 'heading': pose[2]}
    raw = {'name': name, 'description': f'imported from the MoorDyn file {md.origin}',
           'water': {'density': rho, 'gravity': g, 'depth': depth},
           'current': copy.deepcopy(vessel.get('current') or {'speed': 0.0, 'direction': 0.0}),
           'vessel': own,
           'line_types': {t: _type_dict(types[t], md.origin, rho, g, notes) for t in used}}
    if vessel.get('drag') is not None:
        raw['drag'] = copy.deepcopy(vessel['drag'])
    raw['lines'] = lines
    return raw, notes


def _environment(md: MoorDynFile, notes: list) -> tuple:
    """Return (depth [m], rho [kg/m^3], g [m/s^2]) from the OPTIONS."""
    values = {}
    for key in ('depth', 'rho', 'g'):
        text, row = md.option(key)
        if text is None:
            continue
        try:
            values[key] = float(text)
        except ValueError:
            raise MoorDynFileError(f'{md.origin} line {row}: OPTIONS: {key} {text!r} is not a '
                                   f'number (a bathymetry file has no equivalent here)') from None
        if not (math.isfinite(values[key]) and values[key] > 0.0):
            raise MoorDynFileError(f'{md.origin} line {row}: OPTIONS: {key} {text!r} must be '
                                   f'a positive number')
    for key in ('rho', 'g'):
        if key not in values:
            values[key] = DEFAULTS[key]
            notes.append(f"OPTIONS give no {key}: MoorDyn's default {DEFAULTS[key]:g} is used")
    if 'depth' not in values:
        values['depth'] = max(-p.position[2] for p in md.points if p.kind == 'anchor') \
            if any(p.kind == 'anchor' for p in md.points) else 0.0
        notes.append(f'OPTIONS give no WtrDpth: the deepest anchor\'s, {values["depth"]:g} m, '
                     f'is used (as MoorDyn does)')
        if not values['depth'] > 0.0:
            raise MoorDynFileError(f'{md.origin}: no WtrDpth option and no anchor below the '
                                   f'surface')
    return values['depth'], values['rho'], values['g']


def _pose(md: MoorDynFile) -> tuple:
    """Return the vessel's (x [m], y [m], heading [deg]): the coupled body's, or the origin."""
    if not md.bodies:
        return (0.0, 0.0, 0.0)
    body = md.bodies[0]
    x, y, _, roll, pitch, yaw = body.pose
    if roll or pitch:
        raise MoorDynFileError(f'{md.origin} line {body.row}: body {body.number}: roll and '
                               f'pitch must be 0 (the vessel moves in the horizontal plane)')
    return (x, y, yaw)


def _paths(md: MoorDynFile, points: dict) -> list:
    """Return each path anchor -> fairlead as (anchor point, [(line row, next point), ...])."""
    ends = {n: [] for n in points}
    for row in md.lines:
        ends[row.end_a].append(row)
        ends[row.end_b].append(row)
    for point in md.points:
        where = f'{md.origin} line {point.row}: point {point.number}'
        if not ends[point.number]:
            raise MoorDynFileError(f'{where} is attached to no line')
        if point.kind == 'free' and len(ends[point.number]) > 2:
            raise MoorDynFileError(
                f'{where} joins {len(ends[point.number])} lines: a free point with more than '
                f'two lines (a bridle or a junction) has no equivalent here')
    paths, seen = [], set()
    for first in md.lines:
        kinds = (points[first.end_a].kind, points[first.end_b].kind)
        if first.number in seen or 'anchor' not in kinds:
            continue
        where = f'{md.origin} line {first.row}: line {first.number}'
        if kinds == ('anchor', 'anchor'):
            raise MoorDynFileError(f'{where} runs between two anchors: no equivalent here')
        start = first.end_a if kinds[0] == 'anchor' else first.end_b
        here, row, steps = start, first, []
        while True:
            there = row.end_b if row.end_a == here else row.end_a
            steps.append((row, there))
            seen.add(row.number)
            kind = points[there].kind
            if kind in ('vessel', 'body'):
                break
            if kind == 'anchor':
                raise MoorDynFileError(
                    f'{where}: the path from anchor point {start} reaches anchor point {there}: '
                    f'a line between two anchors has no equivalent here')
            onward = [r for r in ends[there] if r is not row]
            if not onward:
                raise MoorDynFileError(
                    f'{md.origin} line {row.row}: line {row.number} ends at free point {there}: '
                    f'the path from anchor point {start} reaches no fairlead')
            here, row = there, onward[0]
        paths.append((start, steps))
    for row in md.lines:
        if row.number not in seen:
            raise MoorDynFileError(f'{md.origin} line {row.row}: line {row.number} is on no path '
                                   f'from an anchor to a fairlead')
    return paths


def _fairlead(md: MoorDynFile, point: PointRow) -> list:
    """Return a fairlead's position in the vessel's frame [m]."""
    x, y, z = point.position
    if point.kind == 'body':
        z += md.bodies[0].pose[2]
    return [x, y, z]


def _line_dict(md, start, steps, points, pose, depth, rho, g, notes) -> dict:
    """Return one line of the raw scenario from its path."""
    anchor, fair = points[start], points[steps[-1][1]]
    fairlead = _fairlead(md, fair)
    if not -depth < fairlead[2] <= 0.0:
        raise MoorDynFileError(f'{md.origin} line {fair.row}: fairlead point {fair.number} at '
                               f'z = {fairlead[2]:g} m: a fairlead must lie in the water '
                               f'column (-{depth:g} < z <= 0)')
    if not -depth - 1e-9 <= anchor.position[2] < 0.0:
        raise MoorDynFileError(f'{md.origin} line {anchor.row}: anchor point {anchor.number} at '
                               f'z = {anchor.position[2]:g} m: below the seabed or above the '
                               f'surface (water depth {depth:g} m)')
    sections, buoys, clumps, distance = [], [], [], 0.0
    for k, (row, there) in enumerate(steps):
        if sections and sections[-1]['type'] == row.line_type:
            sections[-1]['length'] += row.length
        else:
            sections.append({'type': row.line_type, 'length': row.length})
        distance += row.length
        if k < len(steps) - 1:
            _attachment_dict(md, points[there], distance, rho, g, buoys, clumps, notes)
    c, s = math.cos(math.radians(pose[2])), math.sin(math.radians(pose[2]))
    fx = pose[0] + c * fairlead[0] - s * fairlead[1]
    fy = pose[1] + s * fairlead[0] + c * fairlead[1]
    bearing = math.degrees(math.atan2(anchor.position[1] - fy, anchor.position[0] - fx))
    line = {'name': None, 'fairlead': fairlead,
            'orientation': (bearing - pose[2]) % 360.0, 'sections': sections}
    if buoys:
        line['buoys'] = buoys
    if clumps:
        line['clumps'] = clumps
    line['anchor'] = {'position': list(anchor.position)}
    return line


def _attachment_dict(md, point, distance, rho, g, buoys, clumps, notes):
    """Add a free point between two lines as a buoy or a clump (a joint adds nothing)."""
    net = point.volume * rho * g - point.mass * g
    where = f'point {point.number} (line {point.row})'
    if net > 0.0:
        diameter = (6.0 * point.volume / math.pi) ** (1.0 / 3.0)
        buoys.append({'distance_from_anchor': distance, 'diameter': diameter,
                      'weight': point.mass * g,
                      'drag_coefficient': point.cda / (0.25 * math.pi * diameter ** 2)})
    elif net < 0.0:
        clumps.append({'distance_from_anchor': distance, 'weight': -net})
        if point.cda:
            notes.append(f"{where}: the clump's CdA {point.cda:g} m^2 is not imported (clumps "
                         f'have no drag here)')
    elif point.mass or point.volume:
        notes.append(f'{where}: neutrally buoyant, imported as a plain joint')


def _name_lines(lines: list, ends: list):
    """Name the lines by the ``# moor: label=`` of their points, else line1, line2, ..."""
    names = []
    for anchor, fair in ends:
        labels = [dict(p.notes).get('label', '') for p in (fair, anchor)]
        names.append(next((lab.rpartition('.')[0] for lab in labels if lab), None))
    if None in names or len(set(names)) != len(names):
        names = [f'line{k}' for k in range(1, len(lines) + 1)]
    for line, name in zip(lines, names):
        line['name'] = name


def line_kind(name: str) -> str:
    """Guess a line type's kind from its name: fibre, wire or chain (the default)."""
    low = name.lower()
    return next((kind for kind, words in _KINDS if any(w in low for w in words)), 'chain')


def _type_dict(row: LineTypeRow, origin: str, rho: float, g: float, notes: list) -> dict:
    """Return one ``line_types`` entry of a LINE TYPES row."""
    weight = (row.mass_density - rho * math.pi / 4.0 * row.diameter ** 2) * g
    where = f'{origin} line {row.row}: line type {row.name}'
    if not weight > 0.0:
        raise MoorDynFileError(f'{where}: submerged weight {weight:g} N/m <= 0 (MassDen '
                               f'{row.mass_density:g} kg/m, Diam {row.diameter:g} m): a buoyant '
                               f'line has no equivalent here')
    if not row.diameter > 0.0 or not row.axial_stiffness > 0.0:
        raise MoorDynFileError(f'{where}: Diam and EA must be > 0')
    extra = dict(row.notes)
    kind = extra.get('kind') if extra.get('kind') in ('chain', 'wire', 'fibre') else \
        line_kind(row.name)
    out = {'kind': kind, 'weight': weight,
           'axial_stiffness': math.inf if row.axial_stiffness >= EA_INEXTENSIBLE
           else row.axial_stiffness,
           'nominal_diameter': _note_number(extra, 'nominal_diameter', row.diameter, where),
           'drag_diameter': row.diameter}
    if 'breaking_strength' in extra:
        out['breaking_strength'] = _note_number(extra, 'breaking_strength', None, where)
    out.update(cd_normal=row.cd, cd_tangential=row.cd_axial * math.pi, ca_normal=row.ca,
               ca_tangential=row.ca_axial)
    if row.bending_stiffness:
        notes.append(f'line type {row.name}: EI {row.bending_stiffness:g} N m^2 is not '
                     f'imported (no bending stiffness here)')
    return out


def _note_number(extra: dict, key: str, default, where: str) -> float:
    if key not in extra:
        return default
    try:
        return float(extra[key])
    except ValueError:
        raise MoorDynFileError(f'{where}: # moor: {key}={extra[key]!r} is not a '
                               f'number') from None


# --- a solved system as a file ---------------------------------------------------------------

def from_system(system, state, title: str = '') -> MoorDynFile:
    """Return the rows of a MoorDyn file of a system at a state (docs/moordyn.md §3).

    The vessel is one coupled body at the state's pose; each line is written anchor (end A)
    to fairlead (end B) as MoorDyn lines split at every section end and attachment, with a
    free point there at the state's position (a buoy at its attachment, lowest, point). Line
    types reproduce the model's submerged weight and drag exactly (:func:`type_row`).

    Args:
        system: a :class:`~moor_ros.model.system.MooringSystem`.
        state: its state [m, rad] (velocities are not written).
        title: the file's first line.

    Raises:
        ModelError: the system's points do not match its lines' attachments.
    """
    sc = system.scenario
    x = [float(v) for v in state]
    types, points, lines = {}, [], []
    free = _free_points(system, state)
    for i, (spec, line) in enumerate(zip(sc.lines, system.lines)):
        nodes = _nodes(system, spec, free[i])
        sections = _sections_of(spec)
        previous = _add_point(points, 'Fixed', line.anchor, f'{spec.name}.anchor')
        cuts = [distance for distance, *_ in nodes] + [spec.length]
        start = 0.0
        for k, end in enumerate(cuts):
            chain = _chain_at(sections, 0.5 * (start + end))
            type_name = _type_name(types, chain, spec, sc.source, i)
            if k < len(nodes):
                _, label, position, mass, volume, cda, ca = nodes[k]
                here = _add_point(points, 'Free', position, label, mass, volume, cda, ca)
            else:
                here = _add_point(points, 'Body1', spec.fairlead, f'{spec.name}.fairlead')
            length = end - start
            if not length > 0.0:
                raise ModelError(f'{spec.name}: two attachments at {end:g} m from the anchor')
            lines.append(LineRow(len(lines) + 1, type_name, previous, here, length,
                                 max(MIN_SEGMENTS, math.ceil(length / SEGMENT_LENGTH))))
            previous, start = here, end
    type_rows = tuple(type_row(chain, name, sc.rho, sc.g) for chain, name in types.items())
    body = BodyRow(1, 'Coupled', (x[3], x[4], 0.0, 0.0, 0.0, math.degrees(x[5])))
    options = (('WtrDpth', repr(float(sc.water_depth)), 0), ('g', repr(float(sc.g)), 0),
               ('rho', repr(float(sc.rho)), 0))
    return MoorDynFile('', type_rows, (body,), tuple(points), tuple(lines), options, title)


def type_row(chain, name: str, rho: float, g: float) -> LineTypeRow:
    """Return the LINE TYPES row of a line type whose MoorDyn weight and drag are the model's.

    Diam is the drag diameter, so MoorDyn's drag is the model's; MassDen = w / g + rho pi/4
    Diam^2, so MoorDyn's submerged weight (MassDen - rho pi/4 Diam^2) g is the model's w; EA
    is :data:`EA_INEXTENSIBLE` for an inextensible line; CdAx = cd_tangential / pi (MoorDyn's
    tangential drag is on the surface pi d l, the model's on d l).
    """
    d = float(chain.diameter)
    notes = [('kind', getattr(chain, 'kind', 'chain')),
             ('nominal_diameter', repr(float(getattr(chain, 'nominal_diameter', None) or d)))]
    if chain.breaking_strength is not None:
        notes.append(('breaking_strength', repr(float(chain.breaking_strength))))
    ea = float(chain.axial_stiffness)
    return LineTypeRow(name, d, chain.weight / g + rho * math.pi / 4.0 * d ** 2,
                       EA_INEXTENSIBLE if math.isinf(ea) else ea, LINE_DAMPING, 0.0,
                       float(chain.cd_normal), float(getattr(chain, 'ca_normal', 1.0)),
                       float(chain.cd_tangential) / math.pi,
                       float(getattr(chain, 'ca_tangential', 0.0)), tuple(notes))


def _sections_of(spec) -> tuple:
    """Return a line's sections ((type, length), ...) anchor -> fairlead."""
    return tuple(getattr(spec, 'sections', None) or ((spec.chain, spec.length),))


def _chain_at(sections, distance: float):
    """Return the line type at a distance from the anchor [m]."""
    start = 0.0
    for chain, length in sections:
        if distance < start + length:
            return chain
        start += length
    return sections[-1][0]


def _free_points(system, state) -> list:
    """Per line, ``{kind: [positions [m], anchor -> fairlead]}`` of its buoys, clumps, joints.

    From :func:`~moor_ros.model.held.attachment_points` (:meth:`MooringSystem.points` where
    the system has it); a buoy's position is its attachment point.
    """
    out = []
    for line_points in attachment_points(system, state):
        found = {}
        for point in line_points:
            found.setdefault(point['kind'], []).append(tuple(point['position']))
        out.append(found)
    return out


def _positions(found: dict, kind: str, count: int, name: str) -> list:
    """Return the ``count`` positions of one kind of a line's points, anchor -> fairlead."""
    positions = found.get(kind, [])
    if len(positions) != count:
        raise ModelError(f'{name}: {count} {kind}s on the line but {len(positions)} {kind} '
                         f'points of the system')
    return positions


def _nodes(system, spec, found) -> list:
    """Return the free points of a line, sorted from the anchor.

    Each (distance from the anchor [m], label, position [m], mass [kg], volume [m^3], CdA
    [m^2], Ca); ``found``: the line's :func:`_free_points`.
    """
    g = system.scenario.g
    nodes = []
    buoys = list(reversed(list(zip(spec.buoys, spec.buoy_distances))))  # from the anchor
    for k, ((buoy, from_fair), position) in enumerate(
            zip(buoys, _positions(found, 'buoy', len(buoys), spec.name))):
        nodes.append((spec.length - from_fair, f'{spec.name}.buoy{k + 1}', position,
                      buoy.weight / g, buoy.volume,
                      buoy.drag_coefficient * math.pi * buoy.radius ** 2, SPHERE_ADDED_MASS))
    clumps = list(reversed(list(zip(getattr(spec, 'clumps', ()),
                                    getattr(spec, 'clump_distances', ())))))
    for k, ((clump, from_fair), position) in enumerate(
            zip(clumps, _positions(found, 'clump', len(clumps), spec.name))):
        nodes.append((spec.length - from_fair, f'{spec.name}.clump{k + 1}', position,
                      clump.weight / g, 0.0, 0.0, 0.0))
    taken = [n[0] for n in nodes]
    joints, start = [], 0.0
    for _, length in _sections_of(spec)[:-1]:
        start += length
        if not any(abs(start - t) <= 1e-9 * spec.length for t in taken):
            joints.append(start)
    for k, (distance, position) in enumerate(
            zip(joints, _positions(found, 'joint', len(joints), spec.name))):
        nodes.append((distance, f'{spec.name}.joint{k + 1}', position, 0.0, 0.0, 0.0, 0.0))
    return sorted(nodes)


def _add_point(points, attachment, position, label, mass=0.0, volume=0.0, cda=0.0, ca=0.0):
    """Append a POINTS row; return its number."""
    kind, body = attachment_kind(attachment)
    points.append(PointRow(len(points) + 1, kind, tuple(float(c) for c in position),
                           float(mass), float(volume), float(cda), float(ca), body,
                           (('label', label),)))
    return len(points)


def _type_name(types: dict, chain, spec, source: dict, i: int) -> str:
    """Return the MoorDyn name of a line type (its own name, else the scenario's key)."""
    if chain in types:
        return types[chain]
    name = getattr(chain, 'name', None)
    if name is None:
        lines = source.get('lines') or []
        raw = lines[i] if i < len(lines) and isinstance(lines[i], dict) else {}
        name = raw.get('chain') if chain == spec.chain else None
    name = re.sub(r'[^A-Za-z0-9_.+-]', '_', str(name)) if name else f'type{len(types) + 1}'
    base, k = name, 1
    while name in types.values():
        k += 1
        name = f'{base}_{k}'
    types[chain] = name
    return name

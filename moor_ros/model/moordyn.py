# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""MoorDyn v2 input files: read and write the rows (the format MoorDyn and MoorPy read).

:func:`read` parses a file into rows (:class:`MoorDynFile`) as MoorDyn and MoorPy do
(docs/moordyn.md §1): sections found by a header line holding ``---`` and a key phrase, two
column-title lines, then one row per line up to the next ``---`` line; ``#``, ``!`` and ``%``
start a comment, and a ``# moor: key=value ...`` comment is kept as the row's ``notes``.
:func:`write` writes rows as a file MoorDyn 2 and MoorPy 1.3 read. What the rows mean here
(the scenario a file describes, a solved system as rows) is
:mod:`moor_ros.model.moordyn_scenario`.
"""

from dataclasses import dataclass
import math
import re

from moor_ros.model.errors import MoorDynFileError

_SECTIONS = (  # (key, header phrases), the first that a header line holds wins
    ('line_types', ('LINE DICTIONARY', 'LINE TYPES')),
    ('rod_types', ('ROD DICTIONARY', 'ROD TYPES')),
    ('bodies', ('BODIES', 'BODY LIST', 'BODY PROPERTIES')),
    ('rods', ('RODS', 'ROD LIST', 'ROD PROPERTIES')),
    ('points', ('POINTS', 'POINT LIST', 'POINT PROPERTIES', 'CONNECTION PROPERTIES',
                'NODE PROPERTIES')),
    ('lines', ('LINES', 'LINE LIST', 'LINE PROPERTIES')),
    ('options', ('OPTIONS',)),
    ('outputs', ('OUTPUT',)),
)
_POSE = ('X0', 'Y0', 'Z0', 'r0', 'p0', 'y0')
_COMMENT = re.compile(r'(^|\s)[#!%]')
_ATTACHMENTS = (('anchor', ('ANCHOR', 'FIXED', 'FIX')),
                ('vessel', ('VESSEL', 'VES', 'COUPLED', 'CPLD', 'FAIRLEAD')),
                ('free', ('POINT', 'CONNECT', 'CON', 'FREE')),
                ('body', ('BODY', 'TURBINE')))
_OPTION_NAMES = {'g': 'g', 'gravity': 'g', 'rho': 'rho', 'rhow': 'rho', 'wtrdnsty': 'rho',
                 'wtrdpth': 'depth', 'wtrdepth': 'depth', 'depth': 'depth'}


@dataclass(frozen=True)
class LineTypeRow:
    """One row of LINE TYPES (SI units as MoorDyn's; ``notes``: the ``# moor:`` pairs)."""

    name: str
    diameter: float  # Diam, volume-equivalent [m]
    mass_density: float  # MassDen [kg/m]
    axial_stiffness: float  # EA [N]
    damping: float  # BA [N s] or -zeta
    bending_stiffness: float  # EI [N m^2]
    cd: float  # normal drag on d l
    ca: float  # normal added mass
    cd_axial: float  # tangential drag on pi d l
    ca_axial: float  # tangential added mass
    notes: tuple = ()
    row: int = 0  # line number in the file


@dataclass(frozen=True)
class BodyRow:
    """One row of BODIES: attachment word, pose (x, y, z [m], roll, pitch, yaw [deg])."""

    number: int
    attachment: str
    pose: tuple
    row: int = 0


@dataclass(frozen=True)
class PointRow:
    """One row of POINTS.

    ``kind`` is anchor, vessel, free or body (``body`` its number); the position is global,
    or in the body's frame for a body's point.
    """

    number: int
    kind: str
    position: tuple  # [m]
    mass: float  # [kg]
    volume: float  # [m^3]
    cda: float  # C_D A [m^2]
    ca: float  # added-mass coefficient on V
    body: int = 0
    notes: tuple = ()
    row: int = 0


@dataclass(frozen=True)
class LineRow:
    """One row of LINES: its type, the points at ends A and B, UnstrLen [m], NumSegs."""

    number: int
    line_type: str
    end_a: int
    end_b: int
    length: float
    segments: int
    row: int = 0


@dataclass(frozen=True)
class MoorDynFile:
    """The rows of a MoorDyn v2 input file (``options``: (name, value, row) as written)."""

    origin: str
    line_types: tuple = ()
    bodies: tuple = ()
    points: tuple = ()
    lines: tuple = ()
    options: tuple = ()
    title: str = ''

    def option(self, key: str):
        """Return (value, row) of an option by meaning (g, rho, depth), or (None, 0)."""
        for name, value, row in self.options:
            if _OPTION_NAMES.get(name.lower()) == key:
                return value, row
        return None, 0


# --- reading ---------------------------------------------------------------------------------

def _split(text: str):
    """Return (tokens before any comment, the ``# moor:`` pairs of the comment)."""
    match = _COMMENT.search(text)
    body, comment = (text, '') if match is None else (text[:match.start()],
                                                      text[match.end():])
    notes = []
    comment = comment.strip()
    if comment.startswith('moor:'):
        for item in comment[5:].split():
            key, _, value = item.partition('=')
            notes.append((key, value))
    return body.split(), tuple(notes)


class _Reader:
    """Numbers and words of one row, errors naming the file and the line."""

    def __init__(self, origin, row, section, tokens, needed, columns):
        self.where = f'{origin} line {row}'
        self.section = section
        if len(tokens) < needed:
            raise MoorDynFileError(f'{self.where}: {section}: {len(tokens)} columns, '
                                   f'{needed} needed ({columns})')
        self.tokens = tokens

    def fail(self, reason):
        raise MoorDynFileError(f'{self.where}: {self.section}: {reason}')

    def number(self, k, name):
        text = self.tokens[k].split('|')[0]  # 'static|dynamic' values: the static one
        try:
            value = float(text)
        except ValueError:
            self.fail(f'{name} {self.tokens[k]!r} is not a number')
        if not math.isfinite(value):
            self.fail(f'{name} {self.tokens[k]!r} must be finite')
        return value

    def integer(self, k, name):
        text = self.tokens[k]
        if not text.isdigit() or int(text) < 1:
            self.fail(f'{name} {text!r} is not a number from 1')
        return int(text)


def attachment_kind(word: str):
    """Return (kind, number) of an attachment word (``Body1``, ``Fixed``); kind None if unknown.

    The kinds: anchor, vessel, free, body.
    """
    letters = word.rstrip('0123456789').upper()
    number = word[len(letters):]
    for kind, words in _ATTACHMENTS:
        if letters in words:
            return kind, int(number) if number else 0
    return None, 0


def _end(reader, k, name):
    """Return the point number of a line end (``3``, ``C3``, ``Point3``); rods refused."""
    word = reader.tokens[k]
    letters = word.rstrip('0123456789')
    digits = word[len(letters):]
    if letters.upper().startswith('R'):
        reader.fail(f'{name} {word!r} attaches to a rod: rods have no equivalent here')
    if letters.upper() not in ('', 'C', 'CON', 'P', 'POINT') or not digits or not int(digits):
        reader.fail(f'{name} {word!r} is not a point number')
    return int(digits)


def _line_type(reader, row, notes):
    if not re.fullmatch(r'[-+.0-9eE|]+', reader.tokens[3]):
        reader.fail(f'EA {reader.tokens[3]!r}: a nonlinear stiffness has no equivalent here')
    return LineTypeRow(reader.tokens[0], reader.number(1, 'Diam'),
                       reader.number(2, 'MassDen'), reader.number(3, 'EA'),
                       reader.number(4, 'BA/-zeta'), reader.number(5, 'EI'),
                       reader.number(6, 'Cd'), reader.number(7, 'Ca'),
                       reader.number(8, 'CdAx'), reader.number(9, 'CaAx'), notes, row)


def _body(reader, row, count):
    number = reader.integer(0, 'ID')
    kind, _ = attachment_kind(reader.tokens[1])
    if count:
        reader.fail(f'body {number}: a second body has no equivalent here (one body, the '
                    f'vessel)')
    if kind != 'vessel':
        reader.fail(f'body {number} is {reader.tokens[1]!r}: only a coupled body (the vessel) '
                    f'has an equivalent here')
    return BodyRow(number, reader.tokens[1],
                   tuple(reader.number(2 + i, name) for i, name in enumerate(_POSE)), row)


def _point(reader, row, notes, bodies):
    number = reader.integer(0, 'ID')
    kind, body = attachment_kind(reader.tokens[1])
    if kind is None:
        reader.fail(f'point {number}: unknown attachment {reader.tokens[1]!r} (Fixed, '
                    f'Coupled/Vessel, Free/Connect or Body1)')
    if kind == 'body' and not any(b.number == body for b in bodies):
        reader.fail(f'point {number}: {reader.tokens[1]!r} names no body of the BODIES section')
    position = tuple(reader.number(2 + i, 'XYZ'[i]) for i in range(3))
    if len(reader.tokens) >= 12:  # the MoorDyn v1 form with FX FY FZ
        if any(reader.number(7 + i, 'F' + 'XYZ'[i]) for i in range(3)):
            reader.fail(f'point {number}: a steady external force has no equivalent here')
        cda, ca = reader.number(10, 'CdA'), reader.number(11, 'Ca')
    else:
        cda, ca = reader.number(7, 'CdA'), reader.number(8, 'Ca')
    mass, volume = reader.number(5, 'Mass'), reader.number(6, 'Volume')
    if mass < 0.0 or volume < 0.0:
        reader.fail(f'point {number}: Mass and Volume must be >= 0')
    return PointRow(number, kind, position, mass, volume, cda, ca, body, notes, row)


def _line(reader, row):
    return LineRow(reader.integer(0, 'ID'), reader.tokens[1], _end(reader, 2, 'AttachA'),
                   _end(reader, 3, 'AttachB'), reader.number(4, 'UnstrLen'),
                   reader.integer(5, 'NumSegs'), row)


_TABLES = {  # key: (minimum columns, their names)
    'line_types': (10, 'Name Diam MassDen EA BA/-zeta EI Cd Ca CdAx CaAx'),
    'bodies': (14, 'ID Attachment X0 Y0 Z0 r0 p0 y0 Mass CG I Volume CdA Ca'),
    'points': (9, 'ID Attachment X Y Z Mass Volume CdA Ca'),
    'lines': (6, 'ID LineType AttachA AttachB UnstrLen NumSegs'),
}


def read(text: str, origin: str) -> MoorDynFile:
    """Parse the text of a MoorDyn v2 input file into its rows (v1 point rows too).

    Args:
        text: the file's text.
        origin: the file's name, for messages.

    Raises:
        MoorDynFileError: a malformed row, or rods, a second body, a free body, a nonlinear
            EA; the message names the line of the file.
    """
    rows = {'line_types': [], 'bodies': [], 'points': [], 'lines': [], 'options': []}
    section, skip, title = None, 0, ''
    for number, raw in enumerate(text.splitlines(), 1):
        if '---' in raw:
            upper = raw.upper()
            section = next((key for key, names in _SECTIONS
                            if any(name in upper for name in names)), 'other')
            skip = 0 if section in ('options', 'outputs', 'other') else 2
            continue
        if section is None:
            title = title or raw.strip()
            continue
        if skip:
            skip -= 1
            if section == 'lines' and 'NODEANCH' in raw.upper():
                raise MoorDynFileError(f'{origin} line {number}: LINES: a MoorDyn v1 table '
                                       f'(NodeAnch, NodeFair): write it as v2 (AttachA AttachB '
                                       f'UnstrLen NumSegs)')
            continue
        tokens, notes = _split(raw)
        if not tokens or section in ('outputs', 'other'):
            continue
        where = f'{origin} line {number}'
        if section in ('rod_types', 'rods'):
            raise MoorDynFileError(f'{where}: rods have no equivalent here')
        if section == 'options':
            if len(tokens) >= 2:
                rows['options'].append((tokens[1], tokens[0], number))
            continue
        reader = _Reader(origin, number, section.replace('_', ' ').upper(), tokens,
                         *_TABLES[section])
        if section == 'line_types':
            rows['line_types'].append(_line_type(reader, number, notes))
        elif section == 'bodies':
            rows['bodies'].append(_body(reader, number, len(rows['bodies'])))
        elif section == 'points':
            rows['points'].append(_point(reader, number, notes, rows['bodies']))
        else:
            rows['lines'].append(_line(reader, number))
    md = MoorDynFile(origin, title=title, **{k: tuple(v) for k, v in rows.items()})
    _check_numbering(md)
    return md


def _check_numbering(md: MoorDynFile):
    """Check the IDs run from 1, the line types and the line ends exist (as MoorDyn does)."""
    for what, items in (('point', md.points), ('line', md.lines)):
        for k, item in enumerate(items, 1):
            if item.number != k:
                raise MoorDynFileError(f'{md.origin} line {item.row}: {what} ID {item.number}: '
                                       f'IDs must run 1, 2, ... (expected {k})')
    names = {t.name for t in md.line_types}
    for line in md.lines:
        where = f'{md.origin} line {line.row}: line {line.number}'
        if line.line_type not in names:
            raise MoorDynFileError(f'{where}: unknown line type {line.line_type!r} (LINE TYPES: '
                                   f'{", ".join(sorted(names)) or "none"})')
        for end in (line.end_a, line.end_b):
            if end > len(md.points):
                raise MoorDynFileError(f'{where}: point {end} does not exist')
        if line.end_a == line.end_b:
            raise MoorDynFileError(f'{where}: both ends at point {line.end_a}')
        if not line.length > 0.0:
            raise MoorDynFileError(f'{where}: UnstrLen must be > 0')
    if not md.lines:
        raise MoorDynFileError(f'{md.origin}: no LINES section with a line')


# --- writing ---------------------------------------------------------------------------------

def _rule(title: str) -> str:
    return f'{"-" * 22} {title} '.ljust(79, '-')


def _notes(notes) -> str:
    """Return the ``# moor:`` comment of a row's notes (white space in a value becomes _)."""
    return ('  # moor: ' + ' '.join(f'{k}={"_".join(str(v).split())}' for k, v in notes)
            if notes else '')


def write(md: MoorDynFile) -> str:
    """Return the text of a MoorDyn v2 input file (MoorDyn 2 and MoorPy read it)."""
    title = re.sub('-{3,}', '--', md.title or 'written by moor export moordyn')  # no header
    out = [_rule('MoorDyn v2 input file'), title,
           _rule('LINE TYPES'), 'TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx',
           '(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)']
    for t in md.line_types:
        out.append(' '.join([t.name] + [repr(float(v)) for v in (
            t.diameter, t.mass_density, t.axial_stiffness, t.damping, t.bending_stiffness,
            t.cd, t.ca, t.cd_axial, t.ca_axial)]) + _notes(t.notes))
    if md.bodies:
        out += [_rule('BODIES'), 'ID Attachment X0 Y0 Z0 r0 p0 y0 Mass CG* I* Volume CdA* Ca*',
                '(#) (word) (m) (m) (m) (deg) (deg) (deg) (kg) (m) (kg-m^2) (m^3) (m^2) (-)']
        for b in md.bodies:
            out.append(f'{b.number} {b.attachment} ' + ' '.join(repr(float(v)) for v in b.pose)
                       + ' 0 0 0 0 0 0')
    out += [_rule('POINTS'), 'ID Attachment X Y Z Mass Volume CdA Ca',
            '(#) (word/ID) (m) (m) (m) (kg) (m^3) (m^2) (-)']
    words = {'anchor': 'Fixed', 'vessel': 'Coupled', 'free': 'Free'}
    for p in md.points:
        word = f'Body{p.body}' if p.kind == 'body' else words[p.kind]
        out.append(f'{p.number} {word} ' + ' '.join(repr(float(v)) for v in (
            *p.position, p.mass, p.volume, p.cda, p.ca)) + _notes(p.notes))
    out += [_rule('LINES'), 'ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs',
            '(#) (name) (#) (#) (m) (-) (-)']
    for row in md.lines:
        out.append(f'{row.number} {row.line_type} {row.end_a} {row.end_b} '
                   f'{float(row.length)!r} {row.segments} -')
    out.append(_rule('OPTIONS'))
    for name, value, _ in md.options:
        out.append(f'{value} {name}')
    out.append(_rule('END'))
    return '\n'.join(out) + '\n'

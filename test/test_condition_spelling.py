# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Only :class:`~moor_ros.model.integrity.conditions.Condition` spells the kinds of damage.

Its labels (``line3 failed``, ``line1.buoy2 lost``), keys (``line3_failed``,
``line1_buoy2_lost``), damage specs (``line1.buoy2``; the legacy ``buoy on line1 lost``,
``buoy_line1_lost``, ``buoy:line1`` too) and the simulator's damage parameters
(``failed_lines``, ``lost_buoys``) are built and parsed in ``model/integrity/conditions.py``
alone; every other module asks a condition (``label``, ``key``, ``from_label``, ``from_key``,
``from_spec``, ``parameters``, ``from_parameters``, ``union``, ``without``, ``overlaps``). The
check reads the code, not the docstrings, and derives the patterns from
:data:`~moor_ros.model.integrity.conditions.KINDS` (and the legacy spelling
:data:`~moor_ros.model.integrity.conditions.LEGACY_LOST`), so a new kind is checked as well.
"""

import ast
from pathlib import Path

from moor_ros.model.integrity.conditions import KINDS, LEGACY_LOST
import pytest

pytestmark = pytest.mark.model

PACKAGE = Path(__file__).resolve().parents[1] / 'moor_ros'
OWNER = PACKAGE / 'model' / 'integrity' / 'conditions.py'
SEPARATORS = (', ', '+')  # between the parts of a label, of a key
SPELLINGS = KINDS + (LEGACY_LOST,)  # every spelling, today's and the legacy one


def _fragments() -> set:
    """Return the fixed text around a name in a label or a key (``' failed'``, ``'buoy_'``...)."""
    out = set()
    for kind in SPELLINGS:
        for template in (kind.label, kind.key):
            out.update(piece for piece in template.split('{}') if piece)
    return out


def _docstrings(tree) -> set:
    """Return the ids of the docstring nodes of a module, its classes and functions."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def _builds_a_part(values) -> bool:
    """Tell whether an f-string's pieces spell a label or key part around a formatted name."""
    for k, value in enumerate(values):
        if not isinstance(value, ast.FormattedValue) or value.format_spec is not None:
            continue  # a name is never formatted with a spec; a count (``{n:d} lost``) is
        before = values[k - 1].value if k and isinstance(values[k - 1], ast.Constant) else ''
        after = (values[k + 1].value if k + 1 < len(values)
                 and isinstance(values[k + 1], ast.Constant) else '')
        for kind in SPELLINGS:
            for template in (kind.label, kind.key):
                head, tail = template.split('{}')
                rest = after[len(tail):]
                if before.endswith(head) and after.startswith(tail) and (head or tail) and \
                        (not rest or rest.startswith(SEPARATORS)):
                    return True
    return False


def _named(node) -> str:
    """Return the name of a Name or Attribute node ('' for any other)."""
    return node.id if isinstance(node, ast.Name) else getattr(node, 'attr', '')


def _compares_a_kind(node, words, fragments) -> bool:
    """``'failed' in label``, ``label.x == ' lost'``, ``kind == 'buoy'``, ``damage != 'line'``."""
    operands = [node.left] + node.comparators
    texts = {o.value for o in operands if isinstance(o, ast.Constant)
             and isinstance(o.value, str)}
    names = ' '.join(_named(o) for o in operands).lower()
    if any(isinstance(op, (ast.In, ast.NotIn)) for op in node.ops) and texts & (words | fragments):
        return True
    if any(isinstance(op, (ast.Eq, ast.NotEq)) for op in node.ops):
        if texts & fragments:
            return True
        if texts & {'line', 'buoy'} and ('kind' in names or 'damage' in names):
            return True
    return False


def violations(source: str, name: str = '<source>') -> list:
    """Return ``name:line: what`` for every spelling of a kind of damage in the code."""
    tree = ast.parse(source)
    skip = _docstrings(tree)
    fragments = _fragments()
    fields = {kind.field for kind in KINDS}
    specs = {kind.spec for kind in SPELLINGS if kind.spec}
    words = {piece.strip(' _') for piece in fragments}  # 'failed', 'buoy on', 'lost', 'buoy'
    pieces = {id(v) for node in ast.walk(tree) if isinstance(node, ast.JoinedStr)
              for v in node.values}  # checked as a whole by _builds_a_part, but for the specs
    out = []
    for node in ast.walk(tree):
        where = f'{name}:{getattr(node, "lineno", 0)}'
        if isinstance(node, ast.JoinedStr) and _builds_a_part(node.values):
            out.append(f'{where}: builds a condition label or key')
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and id(node) not in skip:
            text = node.value
            if text in fragments and id(node) not in pieces:
                out.append(f'{where}: {text!r}, a piece of a condition label or key')
            elif text in fields and id(node) not in pieces:
                out.append(f'{where}: {text!r}, a damage parameter by name')
            elif any(spec in text for spec in specs):
                out.append(f'{where}: {text!r}, a damage spec by hand')
        elif isinstance(node, ast.Compare) and _compares_a_kind(node, words, fragments):
            out.append(f'{where}: compares with a kind of damage')
    return out


def test_the_check_catches_planted_spellings():
    planted = {
        "label = f'{name} failed'": 1,
        "label = f'buoy on {name} lost'": 1,
        "key = '+'.join(f'{n}_failed' for n in names)": 1,
        "key = f'buoy_{n}_lost+{other}'": 1,
        "lost = part.startswith('buoy_') and part.endswith('_lost')": 2,
        "broken = 'failed' in label": 1,
        "if kind == 'line':\n    pass": 1,
        "lost = damage.kind != 'buoy'": 1,
        "gone = part == ' lost'": 2,
        "spec = re.compile(r'^(buoy:)?([^@:]+)@(.+)$')": 1,
        "params = [Parameter('failed_lines', value=names)]": 1,
        "text = f'{healed} failed, {more}'": 1,
        "label = f'{buoy} lost'": 1,
        "key = f'{line}_buoy{n}_lost'": 1,
    }
    for source, count in planted.items():
        assert len(violations(source)) == count, (source, violations(source))


def test_the_check_leaves_other_words_alone():
    benign = ("warn(f'{self._name} failed: {answer}')\n"
              "row = f\"buoy on {b['line']}: ({b['x']:.2f}) m\"\n"
              "status = 'failed' if bad else 'running'\n"
              "row = f'{rate:.0f} msg/s, {count:d} lost'\n"
              "ok = kind == 'done' or answer == 'failed' or how == 'line'\n"
              "def f():\n    '''Parse ``buoy:line1@600``: ``line3 failed``.'''\n")
    assert violations(benign) == []


def test_no_module_but_the_condition_spells_the_kinds_of_damage():
    found = []
    paths = sorted(PACKAGE.rglob('*.py'))
    assert len(paths) > 50 and OWNER in paths
    for path in paths:
        if path != OWNER:
            found += violations(path.read_text(encoding='utf-8'),
                                str(path.relative_to(PACKAGE.parent)))
    assert found == []
    assert violations(OWNER.read_text(encoding='utf-8'))  # where they are spelled, it finds them

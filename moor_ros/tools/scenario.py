# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor scenario`: check a scenario file; print a built-in as a commented YAML.

:func:`check` validates a file against the schema (docs/scenario.md) and then runs the
plausibility checks of ``moor_ros.model.checks`` (``run_checks(scenario)``) when that module is
there. :func:`commented_yaml` writes a raw scenario back as YAML with every key's unit and
description from :data:`moor_ros.model.schema.SCHEMA` as its comment.
"""

from dataclasses import dataclass, field
import importlib
import math

from moor_ros.model.errors import ModelError, ScenarioError
from moor_ros.model.scenario import load_raw, parse
from moor_ros.model.schema import ignored, Key, SCHEMA, yaml_number
import yaml

SEVERITIES = ('info', 'warn', 'error')
"""The severities of a plausibility check, mildest first."""


@dataclass
class CheckReport:
    """What ``moor scenario check`` found.

    Attributes:
        source: the file or built-in name checked.
        valid: True when the file passed the schema validation.
        error: the validation's one-line reason ('' when valid).
        summary: what the scenario holds (lines, line types, buoys, clumps), when valid.
        checks: the plausibility checks, as dicts ``{code, severity, message, values}``.
        checks_available: False when the plausibility checks are not installed.
    """

    source: str
    valid: bool
    error: str = ''
    summary: dict = field(default_factory=dict)
    checks: list = field(default_factory=list)
    checks_available: bool = True

    @property
    def ok(self) -> bool:
        """Tell whether the file is valid and no check has error severity."""
        return self.valid and not any(c['severity'] == 'error' for c in self.checks)

    def as_dict(self) -> dict:
        """Return the report as the JSON of ``moor scenario check --json``."""
        return {'source': self.source, 'valid': self.valid, 'error': self.error or None,
                'ok': self.ok, 'summary': self.summary, 'checks': self.checks,
                'checks_available': self.checks_available}

    def text(self) -> str:
        """Return the report as readable text."""
        if not self.valid:
            return f'{self.source}: invalid: {self.error}'
        s = self.summary
        out = [f'{self.source}: valid: scenario {s["name"]}, {s["lines"]} lines, '
               f'{s["line_types"]} line types, {s["buoys"]} buoys, {s["clumps"]} clump '
               f'weights']
        if not self.checks_available:
            out.append('checks: plausibility checks not available (no moor_ros.model.checks)')
        elif not self.checks:
            out.append('checks: none raised')
        else:
            out.append('checks:')
            out += [f'  {c["severity"]:5} {c["code"]}: {c["message"]}' for c in self.checks]
        return '\n'.join(out)


def _summary(scenario) -> dict:
    types = {id(chain) for spec in scenario.lines for chain, _ in spec.sections}
    return {'name': scenario.name, 'lines': len(scenario.lines), 'line_types': len(types),
            'buoys': sum(len(spec.buoys) for spec in scenario.lines),
            'clumps': sum(len(spec.clumps) for spec in scenario.lines)}


def _run_checks():
    """Return ``moor_ros.model.checks.run_checks``, or None when the module is not there."""
    try:
        module = importlib.import_module('moor_ros.model.checks')
    except ImportError as err:
        if getattr(err, 'name', None) not in ('moor_ros.model.checks', None):
            raise  # the module is there but imports something missing: a bug to see
        return None
    return getattr(module, 'run_checks', None)


def _check_dict(check) -> dict:
    severity = str(getattr(check, 'severity', 'error'))
    values = getattr(check, 'values', None)
    return {'code': str(getattr(check, 'code', '')),
            'severity': severity if severity in SEVERITIES else 'error',
            'message': str(getattr(check, 'message', '')),
            'values': dict(values) if isinstance(values, dict) else values}


def check(source: str) -> CheckReport:
    """Validate the scenario ``source`` (file or built-in name), then run the checks.

    A file that cannot be read as a scenario (malformed YAML, not text) is invalid too.
    """
    try:
        scenario = parse(load_raw(source))
    except ScenarioError as err:  # also unreadable: malformed YAML, not text, not a mapping
        return CheckReport(source, False, error=str(err))
    report = CheckReport(source, True, summary=_summary(scenario))
    run_checks = _run_checks()
    if run_checks is None:
        report.checks_available = False
        return report
    try:
        found = run_checks(scenario)
    except ModelError as err:  # e.g. an anchor the pretension rule cannot place
        report.checks = [{'code': 'model', 'severity': 'error', 'message': str(err),
                          'values': {}}]
        return report
    report.checks = [_check_dict(c) for c in found]
    return report


# --- commented YAML -------------------------------------------------------------------------

def _scalar(value) -> str:
    if isinstance(value, float):
        return yaml_number(value)
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return yaml.safe_dump(value, default_flow_style=True, width=math.inf).strip() \
            .removesuffix('...').strip()
    return yaml.safe_dump(value, default_flow_style=True, width=1000).strip()


def _flow(value) -> str:
    """Return a list of scalars in flow style (``[142.0, 25.0, 0.0]``)."""
    if isinstance(value, list) and all(not isinstance(v, (list, dict)) for v in value):
        return '[' + ', '.join(_scalar(v) for v in value) + ']'
    if isinstance(value, dict) and not value:
        return '{}'
    if isinstance(value, list) and not value:
        return '[]'
    return _scalar(value)


def _comment(key: Key) -> str:
    unit = f'[{key.unit}] ' if key.unit else ''
    return f'  # {unit}{key.description}'


def _sub(node: Key, name):
    try:
        return node.key(name)
    except KeyError:
        return None


def _mapping(data: dict, node: Key, indent: str, out: list, first_prefix=None) -> None:
    """Append the lines of a mapping (its keys in the file's order) to ``out``."""
    for k, (name, value) in enumerate(data.items()):
        if ignored(name):
            continue
        prefix = first_prefix if (first_prefix is not None and k == 0) else indent
        key = _sub(node, name) if node is not None else None
        comment = _comment(key) if key is not None else ''
        if isinstance(value, dict) and value:
            out.append(f'{prefix}{name}:{comment}')
            if key is not None and key.kind == 'formulation':
                _formulation(value, indent + '  ', out)
            elif key is not None and key.kind == 'table':
                for entry, fields in value.items():
                    if ignored(entry):
                        continue
                    if isinstance(fields, dict):
                        out.append(f'{indent}  {entry}:')
                        _mapping(fields, key, indent + '    ', out)
                    else:
                        out.append(f'{indent}  {entry}: {_flow(fields)}')
            else:
                _mapping(value, key if key is not None and key.nested else None,
                         indent + '  ', out)
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            out.append(f'{prefix}{name}:{comment}')
            for item in value:
                _mapping(item, key, indent + '    ', out, first_prefix=indent + '  - ')
        else:
            out.append(f'{prefix}{name}: {_flow(value)}{comment}')


def _formulation(value: dict, indent: str, out: list) -> None:
    """Append the lines of a ``drag.lines`` mapping: the formulation and its options."""
    name = value.get('formulation')
    for key, item in value.items():
        if ignored(key):
            continue
        comment = ('the line-drag formulation' if key == 'formulation' else
                   f'option of the {name} line drag (docs/scenario.md §3)')
        out.append(f'{indent}{key}: {_flow(item)}  # {comment}')


def commented_yaml(raw: dict, title: str = '') -> str:
    """Return a raw scenario as YAML, each key commented with its unit and description.

    YAML aliases come out expanded and ``x-`` keys are left out; loading the text gives the
    same scenario.
    """
    out = [f'# {line}' if line else '#' for line in title.splitlines()]
    out.append('# Every key: docs/scenario.md. Comments: [unit] description (from the schema).')
    for k, (name, value) in enumerate(raw.items()):
        if ignored(name):
            continue
        key = _sub(SCHEMA, name)
        if key is not None and key.nested and value and k:
            out.append('')
        _mapping({name: value}, SCHEMA, '', out)
    return '\n'.join(out) + '\n'


def show(name: str) -> str:
    """Return the built-in scenario ``name`` as a commented YAML to start from.

    Raises:
        ScenarioError: not a built-in name.
    """
    raw = load_raw(name)
    scenario = parse(raw)
    return commented_yaml(raw, f'{scenario.name}: the built-in scenario, every key with its '
                               f'unit and description\n(moor scenario show {name}).')

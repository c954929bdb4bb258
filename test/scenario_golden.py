# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The parsed scenarios of main before the scenario schema, as plain data (test/data/).

``python test/scenario_golden.py`` (with the code before the schema on ``PYTHONPATH``) wrote
``test/data/scenario_golden.json``; test/test_scenario.py compares today's parse with it, so
that the files of before parse to the same :class:`Scenario` objects (their fields as before;
the fields added since are checked there on their own).
"""

import dataclasses
import json
from pathlib import Path

DATA = Path(__file__).resolve().parent / 'data'
GOLDEN = DATA / 'scenario_golden.json'
OVERRIDES = {'buoy_diameter': 6.0, 'suspended_length': 650.0, 'water_depth': 800.0,
             'current_speed': 0.5}
"""The overrides of the overridden cases (every canonical parameter that rewrites the file)."""


def plain(obj):
    """Return ``obj`` as JSON data: dataclasses as mappings with their class, floats exactly."""
    if dataclasses.is_dataclass(obj):
        out = {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        out['__class__'] = type(obj).__name__
        return out
    if isinstance(obj, (tuple, list)):
        return [plain(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, float):
        return repr(obj)
    return obj


def restricted(new, old):
    """Return ``new`` with the dataclass fields ``old`` lacks left out (the added fields)."""
    if isinstance(new, dict) and isinstance(old, dict):
        keys = [k for k in new if k in old] if '__class__' in old else list(new)
        return {k: restricted(new[k], old.get(k)) for k in keys}
    if isinstance(new, list) and isinstance(old, list):
        return [restricted(a, b) for a, b in zip(new, old)] + new[len(old):]
    return new


def cases():
    """Return ``{case: plain Scenario}`` of the built-ins of before and the issue's FPSO."""
    from moor_ros.model import scenario
    out = {}
    names = ('paper-g1', 'paper-g2', 'paper-g1-published', 'paper-g2-published')
    sources = [(name, name) for name in names] + [('fpso_chain', str(DATA / 'fpso_chain.yaml'))]
    for case, source in sources:
        out[case] = plain(scenario.load(source))
        out[f'{case} overridden'] = plain(scenario.load(source, OVERRIDES))
        out[f'{case} frozen'] = plain(scenario.parse(
            scenario.freeze_reference_design(scenario.load_raw(source))))
    return out


if __name__ == '__main__':
    GOLDEN.write_text(json.dumps(cases(), indent=1, sort_keys=True) + '\n')

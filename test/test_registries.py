# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The two registries of the model (hull models, line-drag formulations) have one shape."""

import inspect

from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.errors import ScenarioError
from moor_ros.model.hull import registry as hull_models
from moor_ros.model.hull.base import HullModel
from moor_ros.model.lines.drag import registry as line_drags
from moor_ros.model.lines.drag.base import LineDrag
from moor_ros.model.lines.drag.plain import MotionDrag
from moor_ros.model.scenario import load_raw, parse
from moor_ros.model.system import MooringSystem
import numpy as np
import pytest

pytestmark = pytest.mark.model

REGISTRIES = ((hull_models, hull_models.HULL_MODELS, HullModel),
              (line_drags, line_drags.FORMULATIONS, LineDrag))


@pytest.mark.parametrize('module, table, base', REGISTRIES)
def test_each_registry_is_a_table_of_subclasses_and_the_same_three_functions(module, table,
                                                                             base):
    assert module.names() == tuple(table) and module.DEFAULT in table
    for name, cls in table.items():
        assert issubclass(cls, base) and cls.name == name
        assert module.check(name) == name
    assert list(inspect.signature(module.check).parameters) == ['name']
    assert list(inspect.signature(module.make).parameters)[0] == 'name'
    assert list(inspect.signature(module.names).parameters) == []


@pytest.mark.parametrize('module, table, base', REGISTRIES)
@pytest.mark.parametrize('name', ['nope', 3, None, ''])
def test_an_unknown_name_is_refused_in_one_line_naming_the_registered_ones(
        module, table, base, name):
    with pytest.raises(ScenarioError) as err:
        module.check(name)
    assert str(err.value) == f'{module.KEY} = {name!r}: must be one of {", ".join(table)}'
    if isinstance(name, str):
        with pytest.raises(ScenarioError) as made:
            module.make(name, *([parse(load_raw('paper-g2')).vessel.hull]
                                if module is hull_models else []))
        assert str(made.value) == str(err.value)


class DoubledMotion(MotionDrag):
    """A test-only formulation: the ``motion`` rows (forces and derivatives) times 2."""

    name = 'doubled-test'

    def rows(self, inputs, current, derivative=True):
        return [[2.0 * value for value in row] for row in super().rows(inputs, current,
                                                                       derivative)]


def test_a_new_formulation_is_one_class_and_one_row(monkeypatch):
    monkeypatch.setitem(line_drags.FORMULATIONS, DoubledMotion.name, DoubledMotion)
    assert DoubledMotion.name in line_drags.names()
    systems = {}
    for lines in ('off', 'motion', DoubledMotion.name):
        raw = load_raw('paper-g2')
        raw['drag']['lines'] = lines
        systems[lines] = MooringSystem(parse(raw))
    assert type(systems[DoubledMotion.name]._drag) is DoubledMotion
    x = find_equilibrium(systems['motion']).state.copy()
    x[0] += 0.05  # surging: the lines move through the water
    x[6:9] += 0.02
    off, motion, doubled = (systems[k].rates(x) for k in ('off', 'motion', DoubledMotion.name))
    assert np.max(np.abs(motion - off)) > 1e-6  # the line drag is felt
    np.testing.assert_allclose(doubled - off, 2.0 * (motion - off), rtol=1e-9, atol=1e-12)
    jac = {k: systems[k].jacobian(x) for k in ('off', 'motion', DoubledMotion.name)}
    np.testing.assert_allclose(jac[DoubledMotion.name] - jac['off'],
                               2.0 * (jac['motion'] - jac['off']), rtol=1e-6, atol=1e-9)
    with pytest.raises(ScenarioError, match='not an option of the'):
        line_drags.make(DoubledMotion.name, (('gain', 2.0),))

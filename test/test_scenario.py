# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Scenario files: built-ins as docs/model.md §8, validation naming field and value, overrides."""

import math
import subprocess
import sys

from moor_ros.model import scenario
from moor_ros.model.errors import ScenarioError
import pytest
import yaml

pytestmark = pytest.mark.model


def test_builtins_are_the_papers_system():
    assert {'paper-g1', 'paper-g2'} <= set(scenario.builtin_names())
    g1, g2 = scenario.load('paper-g1'), scenario.load('paper-g2')
    assert [math.degrees(s.orientation) % 360 for s in g1.lines] == \
        pytest.approx([350.0, 10.0, 170.0, 190.0])
    assert [math.degrees(s.orientation) % 360 for s in g2.lines] == \
        pytest.approx([315.0, 45.0, 170.0, 190.0])
    for sc in (g1, g2):
        assert sc.water_depth == 750.0 and sc.current_speed == pytest.approx(1.0289)
        assert math.degrees(sc.current_direction) == pytest.approx(180.0)
        assert sc.line_drag == 'motion' and sc.buoy_drag
        v = sc.vessel
        assert (v.mass, v.added_mass_surge, v.added_mass_sway) == (1.5374e8, 9.110e6, 1.360e8)
        assert (v.inertia_yaw, v.added_inertia_yaw) == (7.180e11, 5.430e11)
        assert (v.hull.length, v.hull.draft) == (259.4, 16.15)
        for spec, pre in zip(sc.lines, (260562.8, 260562.8, 104225.1, 104225.1)):
            assert spec.pretension == pre and spec.length == 1500.0
            assert spec.buoy_distances == (700.0,) and spec.buoys[0].diameter == 7.0
            assert spec.buoys[0].weight == pytest.approx(12.76e3 * 49.0)
            assert spec.chain.weight == 1563.0 and math.isinf(spec.chain.axial_stiffness)


def test_every_number_in_the_builtins_has_a_source_comment():
    from importlib import resources
    for name in scenario.builtin_names():
        text = (resources.files('moor_ros.model') / 'scenarios' / f'{name}.yaml').read_text()
        for line in text.splitlines():
            body = line.split('#')[0]
            if any(ch.isdigit() for ch in body) and ':' in body and 'name' not in body:
                assert '#' in line, f'{name}: no source comment on {line.strip()!r}'


def raw():
    return scenario.load_raw('paper-g2')


def mutate(path, value):
    data = raw()
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@pytest.mark.parametrize('path,value,needle', [
    (('water', 'depth'), -5.0, 'water.depth = -5: must be > 0'),
    (('water', 'density'), 'heavy', "water.density = 'heavy': must be a number"),
    (('vessel', 'mass'), KeyError, 'vessel.mass: required field is missing'),
    (('vessel', 'hull', 'cross_flow_drag'), -0.1, 'cross_flow_drag = -0.1: must be >= 0'),
    (('lines', 0, 'fairlead'), [1.0, 2.0], 'lines[0].fairlead'),
    (('lines', 0, 'chain'), 'rope', "lines[0].chain = 'rope'"),
    (('lines', 1, 'buoys', 0, 'diameter'), 0.0, 'lines[1].buoys[0].diameter = 0: must be > 0'),
    (('lines', 2, 'buoys', 0, 'distance_from_fairlead'), 1500.0, 'suspended_length'),
    (('lines', 0, 'anchor'), {}, 'give exactly one of position'),
    (('drag', 'lines'), 'sometimes', "drag.lines = 'sometimes': must be one of off"),
    (('vessel', 'hull', 'model'), 'fifth-order',
     "vessel.hull.model = 'fifth-order': must be one of all-angle"),
    (('current', 'speed'), float('nan'), 'current.speed = nan: must be finite'),
    (('lines',), [], 'lines = []: must be a non-empty list'),
])
def test_invalid_fields_are_named_with_value(path, value, needle):
    with pytest.raises(ScenarioError) as err:
        scenario.parse(mutate(path, value))
    assert needle in str(err.value)


def test_non_buoyant_buoy_is_refused():
    data = mutate(('lines', 0, 'buoys', 0, 'weight_per_diameter_squared'), 1e6)
    with pytest.raises(ScenarioError, match='not buoyant'):
        scenario.parse(data)


def test_overrides_apply_to_all_lines_and_buoys():
    sc = scenario.load('paper-g2', {'buoy_diameter': 6.0, 'suspended_length': 650.0,
                                    'current_speed': 0.5, 'current_direction': 170.0,
                                    'water_depth': 800.0})
    assert sc.water_depth == 800.0 and sc.current_speed == 0.5
    assert math.degrees(sc.current_direction) == pytest.approx(170.0)
    for spec in sc.lines:
        assert spec.buoys[0].diameter == 6.0 and spec.buoy_distances == (650.0,)
        # the pretension still refers to the design pair the paper gave it for
        assert spec.reference_buoys[0].diameter == 7.0
        assert spec.reference_distances == (700.0,)


def test_an_explicit_anchor_and_a_plain_line_load(tmp_path):
    data = raw()
    data['lines'][0]['anchor'] = {'position': [1000.0, -700.0, -750.0]}
    data['lines'][1]['buoys'] = []
    path = tmp_path / 'custom.yaml'
    path.write_text(yaml.safe_dump(data))
    sc = scenario.load(str(path))
    assert sc.lines[0].anchor == (1000.0, -700.0, -750.0)
    assert sc.lines[1].buoys == ()


def test_yaml_is_read_with_a_safe_loader(tmp_path):
    path = tmp_path / 'evil.yaml'
    path.write_text('!!python/object/apply:os.system ["echo pwned"]\n')
    with pytest.raises(ScenarioError, match='malformed YAML'):
        scenario.load(str(path))


def test_model_imports_no_ros():
    code = ('import sys\n'
            'import moor_ros.model.equilibrium, moor_ros.model.integrate, '
            'moor_ros.model.scenario, moor_ros.model.stability, moor_ros.cli.main, '
            'moor_ros.tools.results\n'
            'bad = [m for m in sys.modules if m.split(".")[0] == "rclpy" '
            'or m.split(".")[0].endswith("_msgs")]\n'
            'print(",".join(bad))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120, check=True).stdout.strip()
    assert out == ''

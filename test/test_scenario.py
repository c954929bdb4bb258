# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Scenario files: built-ins as docs/model.md §8, validation naming field and value, overrides."""

import copy
import math
from pathlib import Path
import subprocess
import sys

from moor_ros.model import scenario
from moor_ros.model.errors import ScenarioError
from moor_ros.model.lines.line import Clump, LineType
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


# --- today's files parse as before; the new line composition ----------------------------------

def test_todays_files_parse_to_the_same_scenarios_as_before():
    """The built-ins of before and the issue's FPSO: every field as main's parse gave it.

    test/data/scenario_golden.json is main's parse (before the schema) of each file, with the
    canonical overrides and with the reference design frozen (test/scenario_golden.py). The
    fields added since take their legacy values, checked below. One difference is intended:
    an override no longer writes through a YAML alias into the ``x-`` key that holds it.
    """
    import json

    import scenario_golden as golden
    old = json.loads(golden.GOLDEN.read_text())
    new = golden.cases()
    assert set(new) == set(old)
    for case in old:
        if case == 'fpso_chain overridden':
            for doc in (old[case], new[case]):
                del doc['source']['x-buoys']  # written through the alias by main
        assert golden.restricted(new[case], old[case]) == old[case], case
    for name in ('paper-g1', 'paper-g2', 'paper-g1-published', 'paper-g2-published',
                 golden.DATA / 'fpso_chain.yaml'):
        sc = scenario.load(str(name))
        for spec in sc.lines:
            assert spec.sections == ((spec.chain, spec.length),)
            assert spec.clumps == () and spec.clump_distances == ()
            chain = spec.chain
            assert (chain.kind, chain.nominal_diameter, chain.ca_normal, chain.ca_tangential) \
                == ('chain', None, 1.0, 0.0)
            assert chain.name == sc.source['lines'][0]['chain']


def composed():
    """Return the issue's FPSO with a chain-polyester-chain line1 and line5, raw."""
    data = scenario.load_raw(str(FPSO))
    data['lines'] = copy.deepcopy(data['lines'])
    data['line_types'] = {
        'polyester': {'kind': 'fibre', 'weight': 50.0, 'axial_stiffness': 1.8e8,
                      'nominal_diameter': 0.2, 'breaking_strength': 12e6, 'cd_normal': 1.2,
                      'cd_tangential': 0.008},
        'wire': {'kind': 'wire', 'weight': 400.0, 'nominal_diameter': 0.1,
                 'drag_diameter': 0.11, 'cd_normal': 1.2, 'cd_tangential': 0.01,
                 'ca_normal': 1.1, 'ca_tangential': 0.1}}
    for k in (0, 4):
        line = data['lines'][k]
        del line['chain'], line['length']
        line['sections'] = [{'type': 'r4_120_studless', 'length': 200.0},
                            {'type': 'polyester', 'length': 2000.0},
                            {'type': 'r4_120_studless', 'length': 200.0}]
    return data


FPSO = Path(__file__).resolve().parent / 'data' / 'fpso_chain.yaml'


def test_line_types_map_onto_the_one_line_type_class():
    types = {c.name: c for spec in scenario.parse(composed()).lines for c, _ in spec.sections}
    poly = types['polyester']
    assert isinstance(poly, LineType) and poly.kind == 'fibre'
    assert (poly.weight, poly.axial_stiffness, poly.breaking_strength) == (50.0, 1.8e8, 12e6)
    assert poly.diameter == poly.nominal_diameter == 0.2  # drag diameter: the nominal
    assert (poly.cd_normal, poly.cd_tangential, poly.ca_normal, poly.ca_tangential) == \
        (1.2, 0.008, 1.0, 0.0)
    data = composed()
    data['lines'][1]['chain'] = 'wire'  # a line_types name where the legacy form names one
    wire = scenario.parse(data).lines[1].chain
    assert (wire.kind, wire.diameter, wire.nominal_diameter) == ('wire', 0.11, 0.1)
    assert math.isinf(wire.axial_stiffness) and wire.breaking_strength is None
    assert (wire.ca_normal, wire.ca_tangential) == (1.1, 0.1)


def test_sections_run_from_the_anchor_and_give_the_total_length():
    sc = scenario.parse(composed())
    spec = sc.lines[0]
    assert [(c.name, length) for c, length in spec.sections] == \
        [('r4_120_studless', 200.0), ('polyester', 2000.0), ('r4_120_studless', 200.0)]
    assert spec.length == 2400.0 and spec.chain.name == 'r4_120_studless'
    assert spec.buoy_distances == (500.0, 800.0)


@pytest.mark.parametrize('edit, needle', [
    (lambda d: d['lines'][0]['sections'][1].update(length=0.0),
     'lines[0].sections[1].length = 0: must be > 0'),
    (lambda d: d['lines'][0]['sections'][1].update(length=-5.0),
     'lines[0].sections[1].length = -5: must be > 0'),
    (lambda d: d['lines'][0]['sections'][1].update(type='nylon'),
     "lines[0].sections[1].type = 'nylon': not one of the chains and line_types"),
    (lambda d: d['lines'][0].update(chain='polyester'),
     'lines[0]: give either chain and length, or sections, not both'),
    (lambda d: d['lines'][0].update(length=2400.0),
     'lines[0]: give either chain and length, or sections, not both'),
    (lambda d: d['lines'][0].update(sections=[]), 'lines[0].sections = []: must be a non-empty'),
    (lambda d: d['lines'][0].pop('sections'),
     'lines[0].chain: required field is missing (or give sections)'),
    (lambda d: d['lines'][1].pop('length'), 'lines[1].length: required field is missing'),
    (lambda d: d['lines'][0]['sections'][1].update(length=1e5),
     'lines[0].sections: total length 100400 m: must be <= 100000'),
    (lambda d: d['line_types'].update(r4_120_studless=d['line_types']['wire']),
     'line_types.r4_120_studless: also a name of chains'),
    (lambda d: d['line_types']['wire'].update(kind='rope'),
     "line_types.wire.kind = 'rope': must be one of chain, wire, fibre"),
    (lambda d: d['line_types']['wire'].pop('nominal_diameter'),
     'line_types.wire.nominal_diameter: required field is missing'),
    (lambda d: d['lines'][0]['buoys'][0].update(distance_from_fairlead=2400.0),
     'lines[0].buoys[0].distance_from_fairlead = 2400 m: must lie between 0 m and the line '
     'length 2400 m'),  # not the suspended length now: buoys[1] is nearer the fairlead
    (lambda d: d['lines'][0].update(buoys=d['lines'][0]['buoys'][:1]) or
     d['lines'][0]['buoys'][0].update(distance_from_fairlead=2500.0),
     'lines[0].buoys[0].distance_from_fairlead (suspended_length) = 2500 m: must lie between '
     '0 m and the line length 2400 m'),
    (lambda d: d['lines'][0]['buoys'][0].update(distance_from_anchor=1900.0),
     'lines[0].buoys[0]: give exactly one of distance_from_fairlead and distance_from_anchor'),
    (lambda d: d['lines'][0]['buoys'][1].update(distance_from_fairlead=500.0),
     'lines[0].buoys[0] and lines[0].buoys[1]: both 500 m from the fairlead'),
    (lambda d: d['lines'][0]['buoys'][1].update(net_buoyancy=5e5),
     'lines[0].buoys[1]: give exactly one of weight [N], weight_per_diameter_squared [N/m^2] '
     'and net_buoyancy [N] (got weight_per_diameter_squared, net_buoyancy)'),
    (lambda d: d['lines'][4].update(clumps=[{'distance_from_anchor': 2400.0, 'weight': 1e5}]),
     'lines[4].clumps[0].distance_from_anchor = 2400 m: must lie between 0 m and the line '
     'length 2400 m'),
    (lambda d: d['lines'][4].update(clumps=[{'distance_from_anchor': 400.0, 'weight': 0.0}]),
     'lines[4].clumps[0].weight = 0: must be > 0'),
    (lambda d: d['lines'][0].update(clumps=[{'distance_from_anchor': 1900.0, 'weight': 1e5}]),
     'lines[0].buoys[0] and lines[0].clumps[0]: both 500 m from the fairlead'),
])
def test_the_line_composition_is_validated(edit, needle):
    data = composed()
    data['lines'][0]['buoys'] = copy.deepcopy(data['lines'][0]['buoys'])
    edit(data)
    with pytest.raises(ScenarioError) as err:
        scenario.parse(data)
    assert needle in str(err.value)


def test_attachments_are_kept_nearest_the_fairlead_first_whatever_the_yaml_order():
    data = composed()
    buoy = dict(data['lines'][0]['buoys'][0])
    del buoy['distance_from_fairlead']
    data['lines'][0]['buoys'] = [dict(buoy, distance_from_anchor=1600.0),  # 800 m from fairlead
                                 dict(buoy, distance_from_fairlead=500.0)]
    data['lines'][4]['clumps'] = [{'distance_from_anchor': 400.0, 'weight': 2e5},
                                  {'distance_from_fairlead': 100.0, 'weight': 1e5}]
    sc = scenario.parse(data)
    assert sc.lines[0].buoy_distances == (500.0, 800.0)
    assert sc.lines[0].reference_distances == (500.0, 800.0)
    assert sc.lines[4].clump_distances == (100.0, 2000.0)
    assert [c.weight for c in sc.lines[4].clumps] == [1e5, 2e5]
    assert sc.lines[4].clumps[0] == Clump(1e5)


def test_a_buoy_by_its_net_buoyancy_or_its_weight():
    data = composed()
    rho, g = 1025.0, 9.81
    displaced = rho * g * math.pi * 6.0 ** 3 / 6.0
    by_net = {'distance_from_fairlead': 500.0, 'diameter': 6.0, 'net_buoyancy': 6.0e5,
              'drag_coefficient': 0.5}
    by_weight = dict(by_net, distance_from_fairlead=800.0, weight=4.0e5)
    del by_weight['net_buoyancy']
    data['lines'][0]['buoys'] = [by_net, by_weight]
    first, second = scenario.parse(data).lines[0].buoys
    assert first.weight == pytest.approx(displaced - 6.0e5, rel=1e-12)
    assert first.net_buoyancy(rho, g) == pytest.approx(6.0e5, rel=1e-12)
    assert second.weight == 4.0e5
    data['lines'][0]['buoys'] = [dict(by_net, net_buoyancy=displaced * 1.01)]
    with pytest.raises(ScenarioError, match='must be at most the weight of the water'):
        scenario.parse(data)


def test_suspended_length_moves_buoys_given_from_the_anchor_too():
    """The nearest buoy to the fairlead goes to the value, the others by the same distance."""
    from moor_ros.model.parameters import read_values
    data = composed()
    buoy = {'diameter': 6.0, 'weight_per_diameter_squared': 12760.0, 'drag_coefficient': 0.5}
    data['lines'][0]['buoys'] = [dict(buoy, distance_from_anchor=1600.0),  # 800 m
                                 dict(buoy, distance_from_fairlead=500.0)]
    data['lines'][1]['buoys'] = [dict(buoy, distance_from_anchor=1900.0),  # 500 m
                                 dict(buoy, distance_from_anchor=1600.0)]  # 800 m
    data['lines'][4]['clumps'] = [{'distance_from_anchor': 400.0, 'weight': 2e5}]
    assert read_values(data)['suspended_length'] == 500.0
    moved = scenario.apply_overrides(data, {'suspended_length': 650.0})
    assert read_values(moved)['suspended_length'] == 650.0
    assert moved['lines'][0]['buoys'] == [dict(buoy, distance_from_anchor=1450.0),
                                          dict(buoy, distance_from_fairlead=650.0)]
    assert moved['lines'][1]['buoys'] == [dict(buoy, distance_from_anchor=1750.0),
                                          dict(buoy, distance_from_anchor=1450.0)]
    sc = scenario.parse(moved)
    for spec in sc.lines[:4]:
        assert spec.buoy_distances == (650.0, 950.0)
        assert spec.reference_distances == (500.0, 800.0)  # the anchor stays
    assert sc.lines[4].clump_distances == (2000.0,)  # clump weights stay
    assert data['lines'][1]['buoys'][0]['distance_from_anchor'] == 1900.0  # not in place


def test_an_override_does_not_write_through_a_yaml_alias():
    raw = scenario.load_raw(str(FPSO))
    assert raw['lines'][0]['buoys'] is raw['lines'][1]['buoys'] is raw['x-buoys']
    moved = scenario.apply_overrides(raw, {'suspended_length': 600.0})
    assert moved['x-buoys'][0]['distance_from_fairlead'] == 500.0
    assert moved['lines'][0]['buoys'] is not moved['lines'][1]['buoys']
    assert [spec.buoy_distances for spec in scenario.parse(moved).lines[:4]] == \
        [(600.0, 900.0)] * 4


def test_the_builtin_fpso_is_chain_polyester_chain_with_buoys_and_a_clump():
    sc = scenario.load('fpso')
    assert sc.water_depth == 1200.0 and sc.current_speed == 1.0
    assert math.degrees(sc.current_direction) == pytest.approx(210.0)
    assert [spec.name for spec in sc.lines] == [f'line{k}' for k in range(1, 9)]
    for spec in sc.lines:
        assert spec.length == 2400.0
        assert [(c.kind, length) for c, length in spec.sections] == \
            [('chain', 700.0), ('fibre', 1500.0), ('chain', 200.0)]
        poly = spec.sections[1][0]
        assert 1.5e8 <= poly.axial_stiffness <= 3e8 and poly.breaking_strength == 12e6
    assert [len(spec.buoys) for spec in sc.lines] == [2, 2, 2, 2, 0, 0, 0, 0]
    assert all(b.diameter == 5.0 for spec in sc.lines for b in spec.buoys)
    assert [len(spec.clumps) for spec in sc.lines] == [0, 0, 0, 0, 1, 0, 0, 0]
    assert sc.lines[4].clumps[0].weight == 2e5 and sc.lines[4].clump_distances == (1600.0,)
    assert [spec.pretension for spec in sc.lines] == [1.5e6] * 4 + [1.2e6] * 4


def test_buoy_diameter_keeps_a_given_weight_or_net_buoyancy_and_scales_one_per_d2():
    data = composed()
    rho, g = 1025.0, 9.81
    buoy = {'distance_from_fairlead': 500.0, 'drag_coefficient': 0.5, 'diameter': 6.0}
    data['lines'][0]['buoys'] = [dict(buoy, net_buoyancy=6.0e5)]
    data['lines'][1]['buoys'] = [dict(buoy, weight=4.0e5)]
    data['lines'][2]['buoys'] = [dict(buoy, weight_per_diameter_squared=12760.0)]
    data['lines'][3]['buoys'] = []
    moved = scenario.parse(scenario.apply_overrides(data, {'buoy_diameter': 7.0}))
    by_net, by_weight, per_d2 = (spec.buoys[0] for spec in moved.lines[:3])
    assert by_net.diameter == by_weight.diameter == per_d2.diameter == 7.0
    assert by_net.net_buoyancy(rho, g) == pytest.approx(6.0e5, rel=1e-12)
    assert by_weight.weight == 4.0e5 and per_d2.weight == pytest.approx(12760.0 * 49.0)
    assert moved.lines[0].reference_buoys[0].diameter == 6.0  # the anchors stay

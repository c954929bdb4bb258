# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Every buoy its own name and its own failure (issue 17, defect 7).

A line with two buoys (``paper-g2`` with a second, smaller buoy on line1, 1000 m from the
fairlead): the buoys are numbered from the anchor whatever the order of the scenario's list, the
name is one everywhere (state labels, text, JSON, conditions, ``--fail``), and each buoy is lost
on its own, the other keeping its name, its place on the line and its state.
"""

import copy
import json

from moor_ros.cli.main import main
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.errors import ScenarioError
from moor_ros.model.integrity.conditions import (analyse_conditions, check_condition, Condition,
                                                 damaged_raw, damaged_scenario, map_state,
                                                 single_conditions)
from moor_ros.model.integrity.field import FieldVessel, next_condition, NO_NOISE
from moor_ros.model.lines.names import (attachment_name, buoy_numbers, NUMBERS_KEY,
                                        parse_attachment, raw_attachment_order)
from moor_ros.model.scenario import load, load_raw, parse
from moor_ros.model.system import MooringSystem
from moor_ros.tools.demo_field import parse_failures
from moor_ros.tools.results import equilibrium_dict, equilibrium_text
import numpy as np
import pytest
import yaml

pytestmark = pytest.mark.model

NEAR, FAR = 700.0, 1000.0  # [m] line1's buoys from the fairlead: D 7 m (the paper's), D 5 m


def two_buoy_raw() -> dict:
    """Return paper-g2 with a second buoy on line1, listed fairlead first as the schema asks."""
    raw = load_raw('paper-g2')
    buoys = raw['lines'][0]['buoys']
    assert [b['distance_from_fairlead'] for b in buoys] == [NEAR]
    buoys.append(dict(buoys[0], distance_from_fairlead=FAR, diameter=5.0))
    return raw


@pytest.fixture(scope='module')
def two():
    """Return (scenario, system, equilibrium) of the two-buoy mooring."""
    scenario = parse(two_buoy_raw())
    system = MooringSystem(scenario)
    eq = find_equilibrium(system)
    assert eq.converged, eq.message
    return scenario, system, eq


def _buoys(system, state) -> dict:
    """``{buoy name: centre}`` from the state labels."""
    labels = system.labels()
    out = {}
    for k, label in enumerate(labels):
        if label.endswith('.x') and not label.startswith('vessel.'):
            out[label[:-2]] = state[k:k + 3]
    return out


def test_names_are_built_and_read_in_one_place():
    assert attachment_name('line1', 'buoy', 2) == 'line1.buoy2'
    assert parse_attachment('line1.buoy2') == ('line1', 'buoy', 2)
    assert parse_attachment('bow.a.clump10') == ('bow.a', 'clump', 10)
    for other in ('line1', 'line1.buoy', 'line1.buoy0', 'line1.anchor1', 'line1.buoy2.z'):
        assert parse_attachment(other) is None
    assert buoy_numbers({}, 3) == (1, 2, 3)
    assert buoy_numbers({NUMBERS_KEY: [2, 5]}, 2) == (2, 5)
    for bad in ([2], [5, 2], [0, 1], [1.0, 2.0], 'x'):  # an x- key that does not fit: ignored
        assert buoy_numbers({NUMBERS_KEY: bad}, 2) == (1, 2)


def test_attachments_are_ordered_from_the_anchor_whatever_the_list_order():
    line = {'length': 2400.0, 'buoys': [{'distance_from_fairlead': 500.0},
                                        {'distance_from_anchor': 100.0},
                                        {'distance_from_fairlead': 800.0}]}
    assert raw_attachment_order(line) == [1, 2, 0]
    sections = {'sections': [{'length': 1000.0}, {'length': 1400.0}], 'buoys': line['buoys']}
    assert raw_attachment_order(sections) == [1, 2, 0]


def test_labels_are_unique_and_count_from_the_anchor(two):
    scenario, system, eq = two
    labels = system.labels()
    assert len(set(labels)) == len(labels)
    buoys = [label[:-2] for label in labels if label.endswith('.z') and '.buoy' in label]
    assert buoys == ['line1.buoy1', 'line1.buoy2', 'line2.buoy1', 'line3.buoy1', 'line4.buoy1']
    # buoy1 is the 5 m buoy 1000 m from the fairlead: the one nearer the anchor
    line1 = system.lines[0]
    assert [b.diameter for b in line1.buoys] == [5.0, 7.0]
    assert line1.segment_lengths == pytest.approx((500.0, FAR - NEAR, NEAR), abs=1e-9)
    centres = _buoys(system, eq.state)
    anchor = np.array(line1.anchor[:2])
    assert np.hypot(*(centres['line1.buoy1'][:2] - anchor)) < \
        np.hypot(*(centres['line1.buoy2'][:2] - anchor)) - 100.0


def test_text_and_json_name_each_buoy_and_say_which_h1_is_printed(two):
    scenario, system, eq = two
    doc = equilibrium_dict(system, eq)
    assert [b['name'] for b in doc['buoys']] == ['line1.buoy1', 'line1.buoy2', 'line2.buoy1',
                                                 'line3.buoy1', 'line4.buoy1']
    assert [b['diameter'] for b in doc['buoys'][:2]] == [5.0, 7.0]
    text = equilibrium_text(doc)
    assert 'buoy on' not in text
    rows = text.splitlines()
    assert sum(row.startswith('line1.buoy1: (') for row in rows) == 1
    assert sum(row.startswith('line1.buoy2: (') for row in rows) == 1
    note = [row for row in rows if row.startswith('h1, h2A, h2B')]
    assert note == ['h1, h2A, h2B of a line with several buoys refer to its buoy nearest the '
                    'fairlead (line1.buoy2)']
    # h1 is the height of line1.buoy2's attachment point above the seabed
    line1 = doc['lines'][0]
    assert line1['h1'] == pytest.approx(doc['buoys'][1]['attachment'][2] + 750.0, abs=1e-6)


def test_the_paper_text_names_its_buoys_and_has_no_note():
    system = MooringSystem(load('paper-g2'))
    text = equilibrium_text(equilibrium_dict(system, find_equilibrium(system)))
    assert 'h1, h2A, h2B of a line' not in text
    assert [row.split(':')[0] for row in text.splitlines() if '.buoy' in row] == \
        [f'line{k}.buoy1' for k in range(1, 5)]


def test_conditions_list_each_buoy(two):
    scenario, _, _ = two
    labels = [c.label for c in single_conditions(scenario)]
    assert labels == ['intact'] + [f'line{k} failed' for k in range(1, 5)] + [
        'line1.buoy1 lost', 'line1.buoy2 lost', 'line2.buoy1 lost', 'line3.buoy1 lost',
        'line4.buoy1 lost']
    keys = [c.key for c in single_conditions(scenario)]
    assert keys[5:7] == ['line1_buoy1_lost', 'line1_buoy2_lost']
    for c in single_conditions(scenario):
        assert Condition.from_label(c.label) == c and Condition.from_key(c.key) == c


@pytest.mark.parametrize('lost, kept, number, diameter', [
    ('line1.buoy2', FAR, 1, 5.0), ('line1.buoy1', NEAR, 2, 7.0)])
def test_a_lost_buoy_leaves_the_other_in_place_with_its_name(two, lost, kept, number, diameter):
    scenario, system, eq = two
    damaged = damaged_scenario(scenario, Condition(lost_buoys=(lost,)))
    line1 = damaged.lines[0]
    assert line1.buoy_distances == (kept,) and [b.diameter for b in line1.buoys] == [diameter]
    other = MooringSystem(damaged)
    assert other.lines[0].anchor == system.lines[0].anchor  # the anchor stays
    assert other.lines[0].segment_lengths == pytest.approx((1500.0 - kept, kept), abs=1e-9)
    name = f'line1.buoy{number}'
    assert [label for label in other.labels() if label.startswith('line1.')] == \
        [f'{name}.{n}' for n in ('vx', 'vy', 'vz', 'x', 'y', 'z')]
    # the state maps by label: the remaining buoy starts where it was
    start = map_state(system.labels(), other.labels(), eq.state)
    np.testing.assert_array_equal(_buoys(other, start)[name], _buoys(system, eq.state)[name])
    # and the damaged scenario re-publishes with the same names
    again = MooringSystem(parse(yaml.safe_load(yaml.safe_dump(damaged.source))))
    assert again.labels() == other.labels()


def test_each_lost_buoy_is_its_own_condition_with_its_own_result(two):
    scenario, _, _ = two
    conditions = [Condition(lost_buoys=('line1.buoy1',)), Condition(lost_buoys=('line1.buoy2',)),
                  Condition(lost_buoys=('line1.buoy1', 'line1.buoy2'))]
    intact, first, second, both = analyse_conditions(scenario, conditions)
    assert all(r.converged for r in (intact, first, second, both))
    assert [r.condition.label for r in (first, second, both)] == [
        'line1.buoy1 lost', 'line1.buoy2 lost', 'line1.buoy1 lost, line1.buoy2 lost']
    assert first.offset > 1.0 and second.offset > 1.0
    assert abs(first.offset - second.offset) > 0.1
    assert both.offset > max(first.offset, second.offset)
    assert not both.system.lines[0].buoys
    assert both.system.lines[0].segment_lengths == pytest.approx((1500.0,))
    # the legacy spelling is ambiguous on a line with two buoys: refused, naming the choices
    with pytest.raises(ScenarioError, match=r'line1 carries 2 buoys; name one: line1\.buoy1, '
                                            r'line1\.buoy2'):
        check_condition(scenario, Condition.from_label('buoy on line1 lost'))


def test_legacy_spellings_name_the_only_buoy_of_a_line():
    scenario = load('paper-g2')
    want = Condition(lost_buoys=('line2.buoy1',))
    for legacy in (Condition.from_label('buoy on line2 lost'),
                   Condition.from_key('buoy_line2_lost'), Condition.from_spec('buoy:line2'),
                   Condition.from_parameters({'lost_buoys': ['line2']})):
        assert check_condition(scenario, legacy) == want
    assert Condition.from_spec('line2.buoy1') == want
    with pytest.raises(ScenarioError, match=r"'line2\.buoy2': not a buoy of line2 \(its buoys, "
                                            r'numbered from the anchor: line2\.buoy1\)'):
        check_condition(scenario, Condition(lost_buoys=('line2.buoy2',)))
    raw = copy.deepcopy(scenario.source)
    raw['lines'][1]['buoys'] = []
    with pytest.raises(ScenarioError, match='line2 carries no buoy'):
        check_condition(parse(raw), want)


def test_fail_values_name_a_buoy_of_a_line_with_several(two):
    scenario, _, _ = two
    out = parse_failures(['line1.buoy2@600', 'line1.buoy1@900'], scenario, 2400.0)
    assert [(i.at_s, i.added.label, i.condition.label) for i in out] == [
        (600.0, 'line1.buoy2 lost', 'line1.buoy2 lost'),
        (900.0, 'line1.buoy1 lost', 'line1.buoy1 lost, line1.buoy2 lost')]
    with pytest.raises(ScenarioError, match=r"--fail 'buoy:line1@600': lost buoy on line1: "
                                            r'line1 carries 2 buoys'):
        parse_failures(['buoy:line1@600'], scenario, 2400.0)
    with pytest.raises(ScenarioError, match=r'not a buoy of line1 \(its buoys, numbered from the '
                                            r'anchor: line1\.buoy1, line1\.buoy2\)'):
        parse_failures(['line1.buoy3@600'], scenario, 2400.0)


def test_the_field_vessel_loses_its_buoys_one_by_one(two):
    scenario, _, _ = two
    vessel = FieldVessel(scenario.source, noise=NO_NOISE)
    vessel.advance(20.0)
    before = _buoys(vessel.system, vessel.state)
    vessel.fail(Condition(lost_buoys=('line1.buoy1',)))
    after = _buoys(vessel.system, vessel.state)
    assert set(after) == set(before) - {'line1.buoy1'}
    np.testing.assert_array_equal(after['line1.buoy2'], before['line1.buoy2'])
    assert vessel.system.lines[0].segment_lengths == pytest.approx((1500.0 - NEAR, NEAR))
    vessel.advance(40.0)
    assert vessel.failure is None
    wanted = next_condition(scenario, vessel.condition,
                            {'failed_lines': [''], 'lost_buoys': ['line1.buoy1', 'line1.buoy2']})
    assert wanted.label == 'line1.buoy1 lost, line1.buoy2 lost'
    vessel.fail(wanted)
    assert not vessel.system.lines[0].buoys and vessel.condition == wanted
    with pytest.raises(ScenarioError, match='line1.buoy2 lost: damage cannot be undone'):
        next_condition(scenario, wanted, {'failed_lines': [''], 'lost_buoys': ['line1.buoy1']})


def test_damaged_raw_keeps_the_yaml_order_and_records_the_numbers():
    raw = two_buoy_raw()
    data = damaged_raw(raw, Condition(lost_buoys=('line1.buoy1',)))
    assert [b['distance_from_fairlead'] for b in data['lines'][0]['buoys']] == [NEAR]
    assert data['lines'][0][NUMBERS_KEY] == [2]
    assert NUMBERS_KEY not in data['lines'][1]
    assert raw['lines'][0]['buoys'][1]['distance_from_fairlead'] == FAR  # the input untouched
    with pytest.raises(ScenarioError, match='line1 carries 2 buoys'):
        damaged_raw(raw, Condition(lost_buoys=('line1',)))


def test_equilibrium_damaged_lists_each_buoy(tmp_path, capsys):
    path = tmp_path / 'two.yaml'
    path.write_text(yaml.safe_dump(two_buoy_raw()), encoding='utf-8')
    assert main(['equilibrium', '--scenario', str(path), '--damaged']) == 0
    rows = capsys.readouterr().out.splitlines()
    table = rows[next(k for k, row in enumerate(rows) if row.startswith('condition')) + 1:]
    assert [row.split('  ')[0] for row in table] == ['intact'] + [
        f'line{k} failed' for k in range(1, 5)] + [
        'line1.buoy1 lost', 'line1.buoy2 lost', 'line2.buoy1 lost', 'line3.buoy1 lost',
        'line4.buoy1 lost']
    assert main(['equilibrium', '--scenario', str(path), '--damaged', '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [d['key'] for d in doc['damaged']][5:7] == ['line1_buoy1_lost', 'line1_buoy2_lost']
    assert all(d['converged'] for d in doc['damaged'])

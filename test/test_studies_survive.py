# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Studies survive a bad point: catastrophe sets, sensitivity and distances go on past it.

A model failure at one point (a line without a solution, a scenario the value makes invalid,
no convergence) is that point's result, region none with the reason, and the study goes on.
The failures are planted at chosen points by a monkeypatched model (the statics no longer fail
on the issue's FPSO: its top row, the second buoys 0.1 m from the anchors, is solved); axis
ranges account for every buoy of a line.
"""

import json
import os
from pathlib import Path
import subprocess
import sys

from moor_ros.model import scenario
from moor_ros.model.catastrophe import distances as distances_module
from moor_ros.model.catastrophe import plane as plane_module
from moor_ros.model.catastrophe.distances import distances, parameter_range
from moor_ros.model.catastrophe.plan import compute_set
from moor_ros.model.catastrophe.plane import Axis, CatastropheError, NO_REGION, PlaneSpec
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.errors import LineSolveError
from moor_ros.model.parameters import attachment_limit, PARAMETERS
from moor_ros.model.system import MooringSystem
from moor_ros.tools import sensitivity
from moor_ros.tools.catastrophe_plot import figure4
from moor_ros.tools.catastrophe_run import set_dict, summary_text, write_set
import pytest

HERE = Path(__file__).parent
FPSO = HERE / 'fixtures' / 'fpso_issue.yaml'
ENV = dict(os.environ, PYTHONPATH=str(HERE.parent))
PLANTED = 'line1 segment 2: planted failure'

pytestmark = pytest.mark.xdist_group('studies')  # conftest.py: the module fixtures once


def _fpso_raw():
    return scenario.load_raw(str(FPSO))


# --- axis ranges account for every buoy -------------------------------------------------------

def test_attachment_limit_counts_every_buoy_of_a_line():
    """FPSO: 2400 m lines, buoys 500 and 800 m from the fairlead: l_w2 must stay below 2100 m."""
    lines = scenario.parse(_fpso_raw()).lines
    limit, why = attachment_limit(lines)
    assert limit == pytest.approx(2400.0 - 300.0, abs=1e-9)
    assert why.startswith('line1:') and '300 m' in why
    one_buoy = scenario.parse(scenario.load_raw('paper-g1')).lines
    assert attachment_limit(one_buoy)[0] == pytest.approx(1500.0, abs=1e-9)
    assert attachment_limit(())[0] is None


def test_suspended_length_moves_every_buoy_from_either_end():
    """The fairlead-nearest buoy goes to the value; the others keep their spacing.

    A buoy given from the anchor (the new syntax) moves the same way, whatever the list order.
    """
    raw = _fpso_raw()
    moved = scenario.apply_overrides(raw, {'suspended_length': 1000.0})
    line = moved['lines'][0]
    assert [b['distance_from_fairlead'] for b in line['buoys']] == [1000.0, 1300.0]
    assert moved['lines'][4].get('buoys') in (None, [])
    mixed = {'lines': [{'length': 2400.0, 'buoys': [
        {'distance_from_anchor': 1600.0}, {'distance_from_fairlead': 500.0}]}]}
    assert PARAMETERS['suspended_length'].read(mixed) == 500.0
    PARAMETERS['suspended_length'].write(mixed, 650.0)
    assert mixed['lines'][0]['buoys'] == [{'distance_from_anchor': 1450.0},
                                          {'distance_from_fairlead': 650.0}]


def test_an_impossible_suspended_length_range_is_refused_naming_the_limit():
    """The issue's range up to 2200 m would put the second buoy past the anchor: refused."""
    with pytest.raises(CatastropheError, match=r'below 2100 m \(line1: .*2400 m line\)'):
        PlaneSpec('fpso', _fpso_raw(), None, Axis('buoy_diameter', 5.0, 7.0, 2),
                  Axis('suspended_length', 1900.0, 2200.0, 3))


def test_the_distances_search_range_stops_before_a_buoy_leaves_its_line():
    """Clipped (not refused) in the distances: to the limit less the search's 1 m."""
    sc = scenario.parse(_fpso_raw())
    assert parameter_range(sc, 'suspended_length') == pytest.approx((1.0, 2099.0), abs=1e-9)


# --- catastrophe sets -------------------------------------------------------------------------

@pytest.fixture(scope='module')
def fpso_near_the_anchor():
    """Compute the FPSO on the issue's grid, the model failing on its top row (planted).

    The top row puts the second buoys 0.1 m from the anchors.
    """
    real = plane_module.classify

    def failing(system, state, s, t, restarted=False):
        if abs(system.scenario.lines[0].buoy_distances[0] - 2099.9) < 1e-9:
            raise LineSolveError(PLANTED)
        return real(system, state, s, t, restarted)

    spec = PlaneSpec('fpso', _fpso_raw(), None, Axis('buoy_diameter', 5.0, 7.0, 2),
                     Axis('suspended_length', 1900.0, 2099.9, 3))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(plane_module, 'classify', failing)
        return compute_set(spec, 'none')


def test_a_grid_with_failing_points_completes_with_region_none_and_the_reason(
        fpso_near_the_anchor):
    result = fpso_near_the_anchor
    regions = result.regions()
    assert regions[-1].tolist() == [NO_REGION, NO_REGION]
    assert all(p.converged and p.region == 'I' and p.reason == ''
               for row in result.grid[:-1] for p in row)
    for p in result.grid[-1]:  # planted; at D_B = 7 m the statics of a buoy tethered 0.1 m
        # above its anchor may fail first, a real failure with its own reason
        assert not p.converged and p.reason and '\n' not in p.reason
    failures = result.failures()
    assert [(x, y) for x, y, _ in failures] == [(5.0, 2099.9), (7.0, 2099.9)]
    # the top row is half a grid step of the trapezoidal rule: a quarter of the plane
    assert result.fractions[NO_REGION] == pytest.approx(0.25, abs=1e-9)
    assert sum(result.fractions.values()) == pytest.approx(1.0, abs=1e-9)


def test_failing_points_reach_the_csv_json_text_and_figure(fpso_near_the_anchor, tmp_path):
    result = fpso_near_the_anchor
    write_set(tmp_path, result, force=False)
    rows = (tmp_path / 'fpso_grid.csv').read_text().splitlines()
    assert rows[0].endswith(',converged,restarted,reason')
    last = rows[-1]
    assert last.startswith('7,2099.9,none,') and ',0,' in last
    assert rows[1].endswith(',1,0,')  # a converged point has an empty reason
    doc = set_dict(result)
    assert doc['unconverged'] == 2 and len(doc['failures']) == 2
    assert doc['failures'][0]['region'] == 'none'
    assert doc['failures'][0]['suspended_length'] == pytest.approx(2099.9)
    assert json.loads(json.dumps(doc)) == doc
    text = summary_text({'results': [doc]})
    assert '2 grid point(s) without an equilibrium (region none)' in text
    fig = figure4([result])
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any('region none' in label and '2 point' in label for label in labels)


def test_moor_catastrophe_on_dask_keeps_the_failing_points(tmp_path):
    """The issue's `--y suspended_length:1900:2099.9` on the FPSO: exit 0, the whole grid.

    (It died on main. Its top row puts the second buoys 0.1 m from the anchors; a point there
    may still fail, and is then that point's result with its one-line reason.)

    The range up to 2200 m is refused with exit 2 and one line naming the limit.
    """
    out = tmp_path / 'run'
    command = [sys.executable, '-m', 'moor_ros.cli', 'catastrophe', '--scenario', str(FPSO),
               '--x', 'buoy_diameter:5:7', '--resolution', '2x3', '--workers', '1', '--out',
               str(out), '--json']
    proc = subprocess.run(command + ['--y', 'suspended_length:1900:2099.9'],
                          capture_output=True, text=True, timeout=240, env=ENV)
    assert proc.returncode == 0, proc.stderr[-2000:]
    (result,) = json.loads(proc.stdout)['results']
    assert all(f['suspended_length'] == 2099.9 and f['reason'] and '\n' not in f['reason']
               for f in result['failures'])
    grid = (out / 'fpso_issue_1200m_grid.csv').read_text().splitlines()
    assert grid[0].endswith(',reason') and len(grid) == 1 + 2 * 3
    assert all(row.split(',')[2] == 'I' for row in grid[1:5])  # the rows below all solved
    assert (out / 'catastrophe.png').read_bytes()[:4] == b'\x89PNG'
    refused = subprocess.run(command + ['--y', 'suspended_length:1900:2200', '--force'],
                             capture_output=True, text=True, timeout=120, env=ENV)
    assert refused.returncode == 2 and refused.stderr.count('\n') == 1
    assert 'below 2100 m' in refused.stderr and 'Traceback' not in refused.stderr


def _plant_failure(monkeypatch, at_diameter):
    """Make the model raise LineSolveError wherever the buoys have the given diameter."""
    real = plane_module.classify

    def failing(system, state, s, t, restarted=False):
        if abs(system.scenario.lines[0].buoys[0].diameter - at_diameter) < 1e-9:
            raise LineSolveError(PLANTED)
        return real(system, state, s, t, restarted)
    monkeypatch.setattr(plane_module, 'classify', failing)


def test_a_model_error_at_one_grid_point_is_that_points_result(monkeypatch):
    """G1 at 750 m: the middle column fails; the boundary is still located beside it."""
    _plant_failure(monkeypatch, 6.0)
    spec = PlaneSpec('g1', scenario.load_raw('paper-g1'), 750.0,
                     Axis('buoy_diameter', 5.0, 7.0, 3), Axis('suspended_length', 600.0, 750.0, 2))
    result = compute_set(spec, 'crossings')
    regions = result.regions()
    assert regions[:, 1].tolist() == [NO_REGION, NO_REGION]
    assert all(p.reason == PLANTED for row in result.grid for p in row[1:2])
    assert regions[0, 0] == 'II' and regions[-1, -1] == 'I'  # the rest as without the failure
    assert result.fractions[NO_REGION] > 0.0


# --- sensitivity --------------------------------------------------------------------------

def test_sensitivity_rows_carry_the_failures(fpso_near_the_anchor):
    row = dict(scenario='fpso', depth=1200.0, variant='baseline',
               **sensitivity.summarise(fpso_near_the_anchor))
    assert row['dynamic_margin'] > 0.0 and row['unconverged'] == 2
    assert [f['at'] for f in row['failures']] == [[5.0, 2099.9], [7.0, 2099.9]]
    csv = sensitivity.sensitivity_csv([row]).splitlines()
    assert csv[0].endswith(',failed,reason')
    assert csv[1].split(',')[-2] == '2'
    assert 'region none' in sensitivity.sensitivity_text(
        {'results': [row], 'thresholds': [], 'wall_s': 0.0})


def test_sensitivity_goes_on_when_every_point_fails(monkeypatch):
    """All nodes failing: no margins (None) and the reason, no exception."""
    spec = PlaneSpec('g1', scenario.load_raw('paper-g1'), 750.0,
                     Axis('buoy_diameter', 5.0, 7.0, 2), Axis('suspended_length', 600.0, 750.0, 2))
    monkeypatch.setattr(plane_module, 'classify', _always_failing)
    row = dict(scenario='g1', depth=750.0, variant='baseline',
               **sensitivity.summarise(compute_set(spec, 'crossings')))
    assert row['dynamic_margin'] is None and row['unconverged'] == 4
    assert 'no equilibrium at any grid point' in sensitivity.sensitivity_text(
        {'results': [row], 'thresholds': [], 'wall_s': 0.0})
    assert sensitivity.sensitivity_csv([row]).splitlines()[1].split(',')[3] == ''
    # the Hopf search: every node failing ends the search, with no margin
    found = sensitivity.hopf_threshold((spec, 'current_speed', 'current speed', 1.0, 1.5))
    assert found['hopf_at'] is None and found['margin_at_stop'] is None


def _always_failing(*args, **kwargs):
    raise LineSolveError(PLANTED)


# --- distances ----------------------------------------------------------------------------

@pytest.fixture(scope='module')
def g1():
    system = MooringSystem(scenario.parse(scenario.load_raw('paper-g1')))
    eq = find_equilibrium(system)
    assert eq.converged
    return system, eq


def test_a_distance_branch_ends_at_the_last_good_point_with_the_reason(g1, monkeypatch):
    """G1: the model raises beyond 1.2 m/s, before the region change at ~1.30 m/s."""
    system, eq = g1
    real = distances_module.newton

    def failing(system, state, *args, **kwargs):
        if system.scenario.current_speed > 1.2:
            raise LineSolveError(PLANTED)
        return real(system, state, *args, **kwargs)
    monkeypatch.setattr(distances_module, 'newton', failing)
    up, down = distances(system, eq, ('current_speed',))
    assert up.direction == 'increase' and up.critical_value is None and up.kind is None
    assert up.reason.startswith('the model failed at current_speed = 1.2')
    assert up.reason.endswith(PLANTED)
    assert up.message == f'branch ends before any region change: {up.reason}'
    step = (5.0 - 0.01) / PARAMETERS['current_speed'].steps
    assert 1.2 - step < up.searched_to <= 1.2  # the last good point, within one step
    assert down.critical_value is None and down.reason is None  # the other way is unchanged


def test_a_model_failure_at_the_present_value_ends_only_that_parameter(g1, monkeypatch):
    system, eq = g1
    real = distances_module._classify
    calls = []

    def failing(system, state, value):
        calls.append(value)
        if len(calls) == 1:
            raise LineSolveError(PLANTED)
        return real(system, state, value)
    monkeypatch.setattr(distances_module, '_classify', failing)
    present = distances_module.present_value(system.scenario, 'current_direction')
    found = distances(system, eq, ('current_speed', 'current_direction'),
                      ranges={'current_direction': (present - 5.0, present + 5.0)})
    speed = [d for d in found if d.parameter == 'current_speed']
    assert [d.direction for d in speed] == ['increase', 'decrease']
    assert all(d.critical_value is None and PLANTED in d.reason for d in speed)
    assert any(d.parameter == 'current_direction' and d.reason is None for d in found)


def test_fpso_distances_run_to_the_end_with_overload_in_current_speed():
    """The issue's `moor equilibrium --distances` on the FPSO: exit 0, overload named."""
    proc = subprocess.run([sys.executable, '-m', 'moor_ros.cli', 'equilibrium', '--scenario',
                           str(FPSO), '--distances', '--parameters',
                           'current_speed,suspended_length', '--json'],
                          capture_output=True, text=True, timeout=300, env=ENV)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    kinds = [(d['parameter'], d['direction'], d['kind']) for d in doc['distances']]
    assert ('current_speed', 'increase', 'overload') in kinds
    over = next(d for d in doc['distances'] if d['kind'] == 'overload')
    assert over['line'] == 'line2' and 1.0 < over['critical_value'] < 3.0
    assert over['allowed_utilisation'] == pytest.approx(1.0 / 1.67, abs=1e-12)
    length = [d for d in doc['distances'] if d['parameter'] == 'suspended_length']
    assert all(d['searched_to'] <= 2099.0 + 1e-9 for d in length)

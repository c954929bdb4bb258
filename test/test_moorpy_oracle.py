# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""MoorPy as an independent oracle for `moor equilibrium` without current.

MoorPy (a test dependency, its ``breakpoint()`` calls disabled as with ``PYTHONBREAKPOINT=0``)
solves the same anchors, chain and buoys with the fairleads held where `moor equilibrium` put
them and the buoys free, starting from a neutral guess (each buoy half-way between its anchor
and its fairlead) rather than from our answer. For both geometries over D_B in {5, 6, 7} m,
l_w2 in {600, 700, 750} m and h in {700, 750, 800} m the buoy heights above the seabed and the
fairlead tensions agree within 0.5 %, and the buoys' horizontal positions within 0.5 % of the
anchor-fairlead distance.
"""

import json
import math
import os
from pathlib import Path
import subprocess
import sys

from moor_ros.bench.moorpy_case import solve_with_moorpy
from moor_ros.model import equilibrium, scenario, system
from moor_ros.tools.results import equilibrium_dict
import pytest

pytestmark = pytest.mark.model

GEOMETRIES = ('paper-g1', 'paper-g2')
DIAMETERS = (5.0, 6.0, 7.0)  # [m] D_B
SUSPENDED_LENGTHS = (600.0, 700.0, 750.0)  # [m] l_w2
DEPTHS = (700.0, 750.0, 800.0)  # [m] h
REL_TOL = 0.005  # the 0.5 %

MOOR = [sys.executable, '-m', 'moor_ros.cli']
LINE_KEYS = ('name', 'anchor', 'fairlead', 'length_ac', 'length_sc', 'weight_per_length')


@pytest.fixture(scope='module')
def oracle():
    """Import MoorPy once for the module; a missing test dependency is an error, not a skip."""
    import moorpy  # noqa: F401  (the import cost is paid here, not by the first case)
    return solve_with_moorpy


def our_equilibrium(geometry, diameter, suspended_length, depth):
    """Run `moor equilibrium` in-process without current; return (Equilibrium, JSON dict)."""
    sc = scenario.load(geometry, {'water_depth': depth, 'buoy_diameter': diameter,
                                  'suspended_length': suspended_length, 'current_speed': 0.0})
    ms = system.MooringSystem(sc)
    eq = equilibrium.find_equilibrium(ms)
    return eq, equilibrium_dict(ms, eq)


def moorpy_case(doc):
    """Build the oracle's case from a `moor equilibrium --json` document.

    Anchors, fairleads (where the equilibrium put them), segment lengths, chain weight and the
    buoys' diameters and net buoyancies are taken over; the initial buoy positions are not:
    each buoy starts at the midpoint of its anchor and its fairlead.
    """
    lines = [{key: line[key] for key in LINE_KEYS} for line in doc['lines']]
    buoys = []
    for line, buoy in zip(doc['lines'], doc['buoys']):
        assert buoy['line'] == line['name']
        guess = [0.5 * (a + f) for a, f in zip(line['anchor'], line['fairlead'])]
        buoys.append({'diameter': buoy['diameter'], 'net_buoyancy': buoy['net_buoyancy'],
                      'position': guess})
    return {'water_depth': doc['water_depth'], 'g': doc['g'], 'rho': doc['rho'],
            'lines': lines, 'buoys': buoys}


def disagreements(doc, result):
    """Relative disagreement per line between our equilibrium and MoorPy's.

    ``height``: buoy attachment height above the seabed vs. ``h1``; ``tension``: fairlead
    tension; ``position``: horizontal distance between the two buoy attachment points over
    the horizontal anchor-fairlead distance.
    """
    depth = doc['water_depth']
    rows = []
    for i, (line, buoy) in enumerate(zip(doc['lines'], doc['buoys'])):
        theirs = result['buoys'][i]
        ours = buoy['attachment']
        span = math.dist(line['anchor'][:2], line['fairlead'][:2])
        rows.append({
            'height': abs(theirs[2] + depth - line['h1']) / line['h1'],
            'tension': (abs(result['tension_fairlead'][i] - line['tension_fairlead']) /
                        line['tension_fairlead']),
            'position': math.dist(theirs[:2], ours[:2]) / span,
        })
    return rows


def check_against_moorpy(oracle, doc):
    """Solve ``doc``'s case with MoorPy and assert the agreement for every line."""
    result = oracle(moorpy_case(doc))
    assert result['error'] is None, result['error']
    assert result['breakpoints'] == 0, 'MoorPy reached one of its breakpoint() error paths'
    assert result['converged'], f"MoorPy did not converge (residual {result['residual']:.3e} N)"
    for line, rel in zip(doc['lines'], disagreements(doc, result)):
        for quantity, value in rel.items():
            assert value <= REL_TOL, (
                f"{line['name']}: {quantity} disagrees by {100 * value:.3f} % (ours: h1 = "
                f"{line['h1']:.3f} m, T_F = {line['tension_fairlead']:.1f} N)")


@pytest.mark.parametrize('depth', DEPTHS)
@pytest.mark.parametrize('suspended_length', SUSPENDED_LENGTHS)
@pytest.mark.parametrize('diameter', DIAMETERS)
@pytest.mark.parametrize('geometry', GEOMETRIES)
def test_moorpy_agrees_on_buoy_heights_and_fairlead_tensions(
        oracle, geometry, diameter, suspended_length, depth):
    eq, doc = our_equilibrium(geometry, diameter, suspended_length, depth)
    assert eq.converged, eq.message
    assert doc['current']['speed'] == 0.0
    for line, buoy in zip(doc['lines'], doc['buoys']):
        # what is compared: h1 is the attachment point's height above the seabed
        assert buoy['diameter'] == diameter
        assert buoy['attachment'][2] + depth == pytest.approx(line['h1'], rel=1e-9)
    check_against_moorpy(oracle, doc)


def test_moor_equilibrium_json_is_what_the_oracle_is_given(oracle):
    proc = subprocess.run(
        MOOR + ['equilibrium', '--scenario', 'paper-g1', '--set', 'current_speed=0', '--json'],
        capture_output=True, text=True, timeout=300,
        env=dict(os.environ, PYTHONPATH=str(Path(__file__).parents[1])))
    assert proc.returncode == 0, proc.stderr
    cli = json.loads(proc.stdout)
    assert cli['converged'] is True
    # the scenario's defaults are the design point D_B = 7 m, l_w2 = 700 m, h = 750 m
    _, doc = our_equilibrium('paper-g1', 7.0, 700.0, 750.0)
    for key in ('g', 'rho', 'water_depth'):
        assert cli[key] == doc[key]
    for mine, theirs in zip(doc['lines'] + doc['buoys'], cli['lines'] + cli['buoys']):
        for key, value in mine.items():
            if isinstance(value, float):
                assert theirs[key] == pytest.approx(value, rel=1e-9, abs=1e-6), key
            elif isinstance(value, list) and value and isinstance(value[0], float):
                assert theirs[key] == pytest.approx(value, rel=1e-9, abs=1e-6), key
            else:
                assert theirs[key] == value, key
    check_against_moorpy(oracle, cli)

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The paper's drag formulation (``published``): dissipativity, Jacobian, its region III.

The region III point is paper-g2-published at 800 m, D_B = 5 m, l_w2 = 600 m: the corner of
the design square where the paper's Figure 4 has dynamic loss of the forward buoys.
"""

from dataclasses import replace
import json

from moor_ros.cli import main as cli
from moor_ros.model import scenario
from moor_ros.model.catastrophe import corner as corner_study
from moor_ros.model.diagnostics import dissipativity, unstable_modes
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.errors import ScenarioError
from moor_ros.model.integrate import simulate
from moor_ros.model.stability import unstable_counts
from moor_ros.model.system import MooringSystem
import numpy as np
import pytest
from test_dynamics import central_differences, perturbed

CORNER = {'water_depth': 800.0, 'buoy_diameter': 5.0, 'suspended_length': 600.0}


def _equilibrium(name, line_drag=None, **overrides):
    sc = scenario.load(name, overrides)
    if line_drag is not None:
        sc = replace(sc, line_drag=line_drag)
    ms = MooringSystem(sc)
    eq = find_equilibrium(ms)
    assert eq.converged, eq.message
    return ms, eq


@pytest.fixture(scope='module')
def corner():
    return _equilibrium('paper-g2-published', **CORNER)


@pytest.mark.parametrize('name', ['paper-g1', 'paper-g2'])
@pytest.mark.parametrize('line_drag', ['off', 'current', 'motion'])
@pytest.mark.parametrize('where', [{}, CORNER])
def test_reciprocal_drag_is_dissipative(name, line_drag, where):
    ms, eq = _equilibrium(name, line_drag, **where)
    d = dissipativity(ms, eq.state)
    assert d.dissipative and d.minimum >= -1e-9 * d.maximum
    assert d.skew <= 1e-9 * d.maximum  # reciprocal: C is symmetric
    if line_drag != 'off':  # every generalised velocity is damped
        assert d.relative > 0.05


def test_the_published_formulation_can_inject_energy(corner):
    ms, eq = corner
    d = dissipativity(ms, eq.state)
    assert not d.dissipative and d.minimum < -1e-3 * d.maximum
    assert d.skew > 0.02 * d.maximum


@pytest.mark.parametrize('options', [{}, {'static_load': True, 'sag_split': False}])
@pytest.mark.parametrize('where', ['equilibrium', 'perturbed'])
def test_published_jacobian_matches_central_differences(options, where):
    raw = scenario.apply_overrides(scenario.load_raw('paper-g2-published'), CORNER)
    raw['drag']['lines'].update(options)
    ms = MooringSystem(scenario.parse(raw))
    eq = find_equilibrium(ms)
    x = eq.state if where == 'equilibrium' else perturbed(ms, eq.state, 11)
    jac = ms.jacobian(x)
    fd = central_differences(ms, x)
    rows = np.abs(fd).max(axis=1)
    assert np.abs(jac - fd).max() <= 1e-5 * np.abs(fd).max()
    assert np.all(np.abs(jac - fd).max(axis=1) <= 1e-5 * rows + 1e-14)


def test_region_iii_is_the_buoys_heave_doublets(corner):
    """Four unstable pairs: the forward buoys' heave doublet, then the aft buoys'.

    The forward buoys' doublet is the two fastest; the vessel takes no part.
    """
    ms, eq = corner
    st = eq.stability
    assert st.region == 'III' and unstable_counts(st.eigenvalues) == (0, 4)
    modes = unstable_modes(ms, st.jacobian)
    forward, aft = modes[:2], modes[2:]
    for lam, part in forward:
        assert 5e-3 < lam.real < 7e-3 and 9.0 < 2.0 * np.pi / lam.imag < 10.5
        assert sum(part.buoys[:2]) > 0.99 and part.heave > 0.75 and part.vessel < 1e-3
    for lam, part in aft:
        assert 0.0 < lam.real < forward[1][0].real
        assert sum(part.buoys[2:]) > 0.99 and part.heave > 0.75
    # the same point with the reciprocal drag of paper-g2 is stable
    assert _equilibrium('paper-g2', **CORNER)[1].stability.region == 'I'


def test_the_oscillation_grows_at_the_rate_of_the_unstable_eigenvalue(corner):
    """The forward buoy's heave envelope grows at Re(lambda) within 10 %.

    Started 1 mm along the leading eigenvector; measured over the first 150 s, while the motion
    stays small.
    """
    ms, eq = corner
    values, vectors = np.linalg.eig(eq.stability.jacobian)
    k = int(np.argmax(values.real))
    lam, vec = values[k], vectors[:, k]
    iz = ms.labels().index('line1.buoy1.z')
    vec = vec / vec[iz]
    run = simulate(ms, eq.state + 1e-3 * vec.real, 150.0, 0.25, rtol=1e-8, max_step=0.5)
    assert run.success, run.message
    z = run.states[:, iz] - eq.state[iz]
    vz = run.states[:, iz - 3]
    envelope = np.hypot(z, vz / lam.imag)
    rate = np.polyfit(run.times, np.log(envelope), 1)[0]
    assert rate == pytest.approx(lam.real, rel=0.10)
    assert envelope[-1] < 0.01  # still small: the linear regime


@pytest.mark.parametrize('edit, message', [
    ({'horizontal': 1}, 'horizontal'), ({'kinematics_gain': -1.0}, 'kinematics_gain'),
    ({'bogus': True}, 'bogus'), ({'formulation': 'nope'}, 'nope')])
def test_bad_published_options_are_refused(edit, message):
    raw = scenario.load_raw('paper-g2-published')
    raw['drag']['lines'].update(edit)
    with pytest.raises(ScenarioError, match=message):
        scenario.parse(raw)


def test_a_linear_profile_needs_a_formulation_that_has_one():
    raw = scenario.load_raw('paper-g2')
    raw['current']['profile'] = 'linear'
    with pytest.raises(ScenarioError, match='uniform current'):
        scenario.parse(raw)


def test_the_published_scenarios_differ_from_the_papers_only_in_the_drag():
    for g in ('g1', 'g2'):
        paper, published = scenario.load(f'paper-{g}'), scenario.load(f'paper-{g}-published')
        assert published.vessel == paper.vessel and published.lines == paper.lines
        assert (published.water_depth, published.current_speed, published.current_direction) \
            == (paper.water_depth, paper.current_speed, paper.current_direction)
        assert (paper.line_drag, paper.buoy_drag_heave, paper.current_profile) == \
            ('motion', True, 'uniform')
        assert (published.line_drag, published.buoy_drag, published.buoy_drag_heave,
                published.current_profile) == ('published', True, False, 'linear')
        assert dict(published.line_drag_options) == {
            'horizontal': True, 'sag_split': True, 'sag_kinematics': True,
            'touchdown_kinematics': True, 'kinematics_gain': 1.0, 'static_load': False}


@pytest.mark.parametrize('name, dissipative', [('paper-g2', True),
                                               ('paper-g2-published', False)])
def test_moor_equilibrium_reports_the_dissipativity(name, dissipative, capsys):
    sets = [arg for key, value in CORNER.items() for arg in ('--set', f'{key}={value}')]
    assert cli.main(['equilibrium', '--scenario', name, '--json'] + sets) == 0
    doc = json.loads(capsys.readouterr().out)
    d = doc['stability']['dissipativity']
    assert d['dissipative'] is dissipative and (d['minimum'] > 0.0) is dissipative
    assert d['relative'] == pytest.approx(d['minimum'] / d['maximum'])
    assert cli.main(['equilibrium', '--scenario', name] + sets) == 0
    line = [r for r in capsys.readouterr().out.splitlines() if r.startswith('drag dissip')]
    assert len(line) == 1 and line[0].endswith('dissipative' if dissipative
                                               else 'can inject energy')


def test_corner_study_prints_the_candidates(capsys):
    assert cli.main(['corner-study', '--depths', '800']) == 0
    rows = capsys.readouterr().out.splitlines()
    assert len(rows) == 1 + len(corner_study.CANDIDATES)
    baseline = rows[1].split('|')
    assert baseline[1].split(',')[0].split('/')[0].strip() == '-81.7'  # no forward sag
    assert 'III (4), +0.0061' in baseline[2]
    assert cli.main(['corner-study', '--at', '5']) == 2
    assert capsys.readouterr().err == ("moor corner-study: error: --depths '750,800' / --at '5': "
                                       'comma-separated numbers expected\n')


def test_the_corner_study_yields_result_objects_and_prints_nothing(capsys):
    row = next(corner_study.corner_rows(depths=(800.0,), diameter=5.0, length=600.0))
    assert (row.candidate, row.depth) == ('baseline', 800.0)
    ours, published = row.points
    assert isinstance(ours, corner_study.CornerPoint) and ours.region == 'I'
    assert round(ours.sag_forward, 1) == -81.7
    assert (published.region, published.unstable_pairs) == ('III', 4)
    assert round(published.forward_real, 4) == 0.0061
    assert capsys.readouterr() == ('', '')

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Catastrophe sets: test functions, traced boundaries, morphogenesis, paper trends, CLI.

Two planes are computed once, coarsely: the paper's G1 at 750 m (a static boundary), and G2
with the paper's drag formulation as its equations read (paper-g2-published) at 800 m, which
has a Hopf boundary: the dynamic loss of the forward buoys at small D_B and short l_w2 (its
physics is tested in test_published_drag.py). The physically consistent paper-g2 has no dynamic
loss at the paper's 2-knot current (it has one, a closed island, at 700 m in currents of 2 to
2.9 m/s: tested too).
"""

import contextlib
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from conftest import default_signals
from moor_ros.cli import main as cli
from moor_ros.model import scenario
from moor_ros.model.catastrophe.plan import compute_set
from moor_ros.model.catastrophe.plane import Axis, CatastropheError, PlaneSolver, PlaneSpec
from moor_ros.model.equilibrium import find_equilibrium, mirror_equilibria
from moor_ros.model.errors import ModelError
from moor_ros.model.integrate import simulate
from moor_ros.model.stability import bialternate, hopf_test, static_test, unstable_counts
from moor_ros.tools.catastrophe_run import Progress
from moor_ros.tools.sensitivity import edit, KNOBS, variants
import numpy as np
import psutil
import pytest
from scipy.optimize import linear_sum_assignment

DIAMETER = Axis('buoy_diameter', 5.0, 7.0, 5)
LENGTH = Axis('suspended_length', 600.0, 750.0, 4)
MOOR = [sys.executable, '-m', 'moor_ros.cli', 'catastrophe']
ENV = dict(os.environ, PYTHONPATH=str(Path(__file__).parents[1]))

pytestmark = pytest.mark.xdist_group('catastrophe')  # conftest.py


def hopf_raw():
    """G2 with the paper's drag formulation: has a dynamic boundary in the square at 800 m."""
    return scenario.load_raw('paper-g2-published')


@pytest.fixture(scope='module')
def g1_set():
    return compute_set(PlaneSpec('paper-g1', scenario.load_raw('paper-g1'), 750.0, DIAMETER,
                                 LENGTH))


@pytest.fixture(scope='module')
def hopf_set():
    return compute_set(PlaneSpec('hopf', hopf_raw(), 800.0, DIAMETER, LENGTH))


# --- test functions -------------------------------------------------------------------------

@pytest.mark.parametrize('n', [2, 3, 5, 8])
def test_bialternate_eigenvalues_are_the_pair_sums(n):
    a = np.random.default_rng(n).normal(size=(n, n))
    values = np.linalg.eigvals(a)
    i, j = np.tril_indices(n, -1)
    sums, got = values[i] + values[j], np.linalg.eigvals(bialternate(a))
    cost = np.abs(sums[:, None] - got[None, :])
    rows, cols = linear_sum_assignment(cost)
    assert cost[rows, cols].max() < 1e-10 * max(1.0, np.abs(values).max())


def _matrix(real, pair, seed=3):
    """Return a 6x6 matrix with eigenvalues -1, -2, -3, ``real``, ``pair`` +- 0.5i, disguised."""
    block = np.diag([-1.0, -2.0, -3.0, real, 0.0, 0.0])
    block[4:, 4:] = [[pair, 0.5], [-0.5, pair]]
    basis = np.random.default_rng(seed).normal(size=(6, 6)) + 3.0 * np.eye(6)
    return basis @ block @ np.linalg.inv(basis)


def test_static_test_is_positive_when_stable_and_crosses_with_the_real_eigenvalue():
    for real in (-1e-3, 1e-3):
        value = static_test(_matrix(real, -0.2))
        assert value == pytest.approx(-real, rel=1e-6)
    assert unstable_counts(np.linalg.eigvals(_matrix(1e-3, -0.2))) == (1, 0)


def test_hopf_test_is_positive_when_stable_and_crosses_with_the_complex_pair():
    for pair in (-1e-3, 1e-3):
        value = hopf_test(_matrix(-0.5, pair))
        assert value == pytest.approx(-2.0 * pair, rel=1e-6)
        assert static_test(_matrix(-0.5, pair)) > 0.0  # no static loss
    assert unstable_counts(np.linalg.eigvals(_matrix(-0.5, 1e-3))) == (0, 1)


def test_hopf_test_also_vanishes_at_a_neutral_saddle():
    # eigenvalues 1 and -1 sum to zero: det(2J (.) I) = 0 without any Hopf point
    saddle = np.diag([1.0, -1.0, -2.0, -3.0])
    assert abs(hopf_test(saddle)) < 1e-12


# --- validation -----------------------------------------------------------------------------

@pytest.mark.parametrize('args, field', [
    (('bogus', 5.0, 7.0, 5), 'bogus'), (('buoy_diameter', 7.0, 5.0, 5), 'buoy_diameter'),
    (('buoy_diameter', 5.0, float('nan'), 5), 'maximum'),
    (('buoy_diameter', 5.0, 7.0, 1), 'count')])
def test_bad_axes_are_refused_naming_the_field(args, field):
    with pytest.raises(CatastropheError, match=field):
        Axis(*args)


def test_bad_planes_are_refused():
    raw = scenario.load_raw('paper-g1')
    with pytest.raises(CatastropheError, match='both buoy_diameter'):
        PlaneSpec('g1', raw, 750.0, DIAMETER, DIAMETER)
    with pytest.raises(ModelError, match='suspended_length'):
        PlaneSpec('g1', raw, 750.0, DIAMETER, Axis('suspended_length', 600.0, 1600.0, 3))


# --- the G1 static boundary -----------------------------------------------------------------

def test_g1_has_one_static_boundary_across_the_square(g1_set):
    assert [c.kind for c in g1_set.curves] == ['static']
    curve = g1_set.curves[0]
    assert curve.ends == ('border', 'border')
    assert all(p.kind == 'static' for p in g1_set.seeds)
    assert sum(g1_set.fractions.values()) == pytest.approx(1.0, abs=1e-9)
    assert g1_set.fractions['III'] == 0.0
    assert 0.4 < g1_set.fractions['II'] < 0.8
    assert g1_set.restarts == 0 and all(p.converged for row in g1_set.grid for p in row)
    # region II lies at small buoys; the stable region grows with l_w2 (docs/model.md §7)
    pts = curve.points[np.argsort(curve.points[:, 1])]
    assert np.all(np.diff(pts[:, 0]) < 0.0)
    regions = g1_set.regions()
    assert regions[0, 0] == 'II' and regions[-1, -1] == 'I'


def _classify_beside(solver, point, ds, dt):
    return [solver.point(point.s + sign * ds, point.t + sign * dt, point) for sign in (-1, 1)]


@pytest.mark.parametrize('name', ['g1_set', 'hopf_set'])
def test_located_boundaries_separate_the_regions_within_a_centimetre(name, request):
    """Just either side of a boundary the classification differs as its kind says.

    Either side: +-0.01 m in D_B, +-1 m in l_w2; the classification differs only in that
    respect.
    """
    result = request.getfixturevalue(name)
    spec = result.spec
    solver = PlaneSolver(spec)
    ds = 0.01 / (spec.x.maximum - spec.x.minimum)
    dt = 1.0 / (spec.y.maximum - spec.y.minimum)
    (curve,) = result.curves
    samples = [p for p in result.seeds if 0.0 < p.s < 1.0][:3]
    assert samples
    scaled = curve.scaled[1:-1:3]
    for point in samples:
        for step in ((ds, 0.0), (0.0, dt)):
            low, high = _classify_beside(solver, point, *step)
            if curve.kind == 'static':
                assert (low.unstable_real > 0) != (high.unstable_real > 0)
                assert low.unstable_pairs == high.unstable_pairs == 0
            else:
                assert (low.unstable_pairs > 0) != (high.unstable_pairs > 0)
                assert low.unstable_real == high.unstable_real == 0
    # traced points between the grid lines are as accurate (checked across D_B)
    for s, t in scaled:
        start = solver.point(s, t, min(result.seeds, key=lambda p: abs(p.t - t)))
        low, high = _classify_beside(solver, start, ds, 0.0)
        flags = [(p.unstable_real > 0, p.unstable_pairs > 0) for p in (low, high)]
        assert flags[0] != flags[1]


def test_hopf_boundary_is_a_complex_pair_on_the_imaginary_axis(hopf_set):
    assert [c.kind for c in hopf_set.curves] == ['dynamic']
    for p in hopf_set.seeds:
        # located to 2e-4 of the span, where Re(lambda) changes by ~1e-2 1/s over the square
        assert abs(p.eigenvalue.real) < 2e-6 and p.eigenvalue.imag > 1e-3
    assert 0.08 < hopf_set.fractions['III'] < 0.3 and hopf_set.fractions['II'] == 0.0
    # region III lies at the corner of small buoys and short l_w2
    regions = hopf_set.regions()
    assert regions[0, 0] == 'III' and regions[-1, -1] == 'I'


def test_fractions_from_crossings_agree_with_the_node_count(g1_set):
    grid_only = compute_set(g1_set.spec, boundaries='none')
    assert grid_only.evaluations == DIAMETER.count * LENGTH.count
    for key in ('I', 'II'):
        assert grid_only.fractions[key] == pytest.approx(g1_set.fractions[key], abs=0.1)


# --- the paper's findings (docs/model.md §7) -------------------------------------------------

def _static_crossing(depth, length):
    spec = PlaneSpec('g1', scenario.load_raw('paper-g1'), depth, DIAMETER, LENGTH)
    solver = PlaneSolver(spec)
    t = (length - LENGTH.minimum) / (LENGTH.maximum - LENGTH.minimum)
    a = solver.point(0.0, t)
    b = solver.point(1.0, t, a)
    return spec.x.value(solver.locate(a, b, 'static').s)


def test_g1_stable_region_grows_with_depth():
    at = {depth: _static_crossing(depth, 700.0) for depth in (700.0, 800.0)}
    assert 5.8 < at[800.0] < at[700.0] < 6.5


def test_g2_has_no_dynamic_loss_with_the_published_coefficients():
    """Not the paper's finding (dynamic loss at 750 and 800 m): our model stays in region I."""
    axis = Axis('buoy_diameter', 5.0, 7.0, 3)
    for depth in (750.0, 800.0):
        result = compute_set(PlaneSpec('paper-g2', scenario.load_raw('paper-g2'), depth, axis,
                                       Axis('suspended_length', 600.0, 750.0, 2)), 'none')
        assert all(p.region == 'I' and p.dynamic_margin > 1e-3
                   for row in result.grid for p in row)


def test_g2_has_a_closed_hopf_island_in_strong_current_at_700_m():
    """With the published coefficients G2 loses dynamic stability only in strong current.

    Only in currents of about 2 to 2.9 m/s (the paper's is 1.03 m/s) and only at 700 m: a closed
    boundary.
    """
    spec = PlaneSpec('paper-g2', scenario.load_raw('paper-g2'), 700.0, DIAMETER,
                     Axis('current_speed', 1.5, 3.0, 4))
    result = compute_set(spec)
    (curve,) = result.curves
    assert curve.kind == 'dynamic' and curve.closed and curve.ends == ('closed', 'closed')
    assert np.all((curve.points[:, 1] > 1.8) & (curve.points[:, 1] < 3.0))
    assert 0.05 < result.fractions['III'] < 0.4 and result.fractions['II'] == 0.0
    inside = [p for row in result.grid for p in row if p.region == 'III']
    assert inside and all(p.unstable_pairs == 1 for p in inside)


# --- morphogenesis by time simulation -------------------------------------------------------

def _start(spec, x, y, perturb):
    s = (x - spec.x.minimum) / (spec.x.maximum - spec.x.minimum)
    t = (y - spec.y.minimum) / (spec.y.maximum - spec.y.minimum)
    system = spec.system(s, t)
    eq = find_equilibrium(system)
    state = eq.state.copy()
    for label, value in perturb.items():
        state[system.labels().index(label)] += value
    return system, eq, state


@pytest.mark.parametrize('diameter, unstable', [(5.0, True), (7.0, False)])
def test_across_the_static_boundary_the_vessel_settles_on_a_mirror_equilibrium(
        g1_set, diameter, unstable):
    """Region II: the symmetric equilibrium is left for a yawed mirror one.

    Slow: the mirror's own margin is ~2.5e-4 1/s, so the last metres are checked as a converging
    approach.
    """
    system, eq, state = _start(g1_set.spec, diameter, 650.0, {'vessel.y': 50.0})
    assert eq.stability.static_loss == unstable
    run = simulate(system, state, 20000.0 if unstable else 15000.0, 50.0, rtol=1e-5)
    assert run.success, run.message
    final = run.states[-1]
    if unstable:
        mirrors = mirror_equilibria(system, eq)
        assert len(mirrors) == 2 and all(m.stability.region == 'I' for m in mirrors)
        target = min(mirrors, key=lambda m: abs(m.state[4] - final[4])).state
        distance = np.abs(run.states[:, 4] - target[4])
        quarter = len(distance) // 4
        assert abs(np.degrees(target[5])) > 2.0 and np.sign(final[5]) == np.sign(target[5])
        assert distance[-1] < 0.05 * abs(target[4])  # close to the mirror ...
        assert distance[-1] < 0.5 * distance[-quarter]  # ... and still closing in
        assert np.all(np.diff(distance[-quarter:]) < 0.0)
    else:
        assert abs(final[4]) < 50.0 / 20.0 and abs(np.degrees(final[5])) < 0.05  # decayed
        assert np.abs(system.rates(final)[3:5]).max() < 1e-3  # [m/s]


@pytest.mark.parametrize('diameter, unstable', [(5.0, True), (6.75, False)])
def test_across_the_dynamic_boundary_the_forward_buoys_oscillation_grows(hopf_set, diameter,
                                                                         unstable):
    """Region III: the forward buoy's heave oscillation grows; on the stable side it decays.

    Region III is the forward buoys' heave doublet: kicked 1 cm in heave, the forward buoy
    oscillates with the pair's period.
    """
    system, eq, state = _start(hopf_set.spec, diameter, 650.0, {'line1.buoy1.z': 0.01})
    assert eq.stability.dynamic_loss == unstable
    labels = system.labels()
    values, vectors = np.linalg.eig(eq.stability.jacobian)
    forward = [k for k in range(len(values)) if values[k].imag > 0.05
               and np.abs(vectors[labels.index('line1.buoy1.z'), k]) > 0.1]
    lam = values[max(forward, key=lambda k: values[k].real)]
    period = 2.0 * np.pi / lam.imag
    run = simulate(system, state, 400.0, 0.5, rtol=1e-7, max_step=1.0)
    assert run.success, run.message
    window = int(round(period / 0.5))
    series = run.states[:, labels.index('line1.buoy1.z')] - eq.state[labels.index('line1.buoy1.z')]
    first, last = np.ptp(series[window:2 * window]), np.ptp(series[-window:])
    expected = np.exp(lam.real * (run.times[-1] - 1.5 * period))  # envelope of the pair
    assert last / first == pytest.approx(expected, rel=0.25)
    assert (last > 2.0 * first) if unstable else (last < 0.6 * first)
    crossings = np.count_nonzero(np.diff(np.sign(series[-6 * window:])) != 0)
    assert 10 <= crossings <= 14  # two per period over six periods


# --- command line ---------------------------------------------------------------------------

@pytest.mark.parametrize('args', [
    ['--x', 'buoy_diameter:5'], ['--x', 'bogus:5:7'], ['--x', 'buoy_diameter:7:5'],
    ['--x', 'buoy_diameter:a:7'], ['--y', 'suspended_length:600:inf'],
    ['--depths', '700,abc'], ['--depths', '-5'], ['--depths', '700,700'],
    ['--resolution', '1x5'], ['--resolution', 'ax5'], ['--x', 'suspended_length:600:750'],
    ['--set', 'buoy_diameter=6'], ['--workers', '0'], ['--scenario', 'nope'],
    ['--set', 'water_depth=700', '--depths', '750'], ['--scheduler', 'not an address'],
    ['--scheduler', 'tcp://127.0.0.1:1', '--workers', '2']])
def test_bad_input_exits_2_with_one_line(args, capsys, tmp_path):
    status = cli.main(['catastrophe', '--out', str(tmp_path / 'out')] + args)
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith('moor catastrophe: error: ') and err.count('\n') == 1


def test_progress_bar_draws_only_on_a_terminal():
    class Tty:
        def __init__(self, tty):
            self.text, self.tty = '', tty

        def isatty(self):
            return self.tty

        def write(self, text):
            self.text += text

        def flush(self):
            pass

    for tty in (True, False):
        stream = Tty(tty)
        bar = Progress(stream, 3)
        bar.update(0.5, 1, 42, force=True)
        bar.close()
        assert ('50%' in stream.text and '1/3 sets' in stream.text) == tty


def test_cli_writes_csv_json_and_figure(tmp_path):
    out = tmp_path / 'run'
    proc = subprocess.run(MOOR + ['--scenario', 'paper-g1', '--depths', '750',
                                  '--resolution', '3x3', '--out', str(out), '--json'],
                          capture_output=True, text=True, timeout=120, env=ENV)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    (result,) = doc['results']
    assert result['depth'] == 750.0 and set(result['fractions']) == {'I', 'II', 'III'}
    assert sum(result['fractions'].values()) == pytest.approx(1.0, abs=1e-5)
    assert [b['kind'] for b in result['boundaries']] == ['static']
    assert all(len(p) == 2 for p in result['boundaries'][0]['points'])
    lines = (out / 'paper-g1_750m_boundaries.csv').read_text().splitlines()
    assert lines[0] == 'kind,curve,buoy_diameter,suspended_length' and len(lines) > 3
    assert (out / 'catastrophe.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert (out / 'fractions.csv').read_text().startswith('scenario,depth,I,II,III\n')
    again = subprocess.run(MOOR + ['--scenario', 'paper-g1', '--depths', '750', '--out',
                                   str(out)], capture_output=True, text=True, timeout=60,
                           env=ENV)
    assert again.returncode == 2 and '--force' in again.stderr


@pytest.mark.exclusive  # conftest.py: alone; under the suite's load the signal came too late
def test_ctrl_c_keeps_the_finished_sets(tmp_path):
    """SIGINT to `moor catastrophe` during a sweep keeps the finished sets.

    A four-set sweep on its local Dask cluster (the quick paper-g2 sets first, then paper-g1's
    with their boundaries): the outstanding tasks are cancelled and the worker processes stop.
    """
    out = tmp_path / 'run'
    proc = subprocess.Popen(MOOR + ['--scenario', 'paper-g2,paper-g1', '--depths', '700,750',
                                    '--resolution', '6x6', '--workers', '2', '--out', str(out),
                                    '--no-plot'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
                            preexec_fn=default_signals)
    children = []
    try:
        first = out / 'paper-g2_700m_grid.csv'
        deadline = time.monotonic() + 90.0
        while not first.exists() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
        children = psutil.Process(proc.pid).children(recursive=True)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        _, alive = psutil.wait_procs(children, timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(20)
        for child in children:
            with contextlib.suppress(psutil.NoSuchProcess):
                child.kill()
    assert proc.returncode == 130, err
    assert 'interrupted' in err and 'Traceback' not in err
    assert len(children) >= 2 and not alive  # the two workers (and their helpers) stopped
    doc = json.loads((out / 'catastrophe.json').read_text())
    assert doc['interrupted'] is True and 1 <= len(doc['results']) < 4
    assert doc['workers'] == 2 and doc['scheduler'] == 'local'
    for r in doc['results']:
        assert (out / f'{r["scenario"]}_{r["depth"]:g}m_grid.csv').exists()
    rows = (out / 'fractions.csv').read_text().splitlines()
    assert len(rows) == 1 + len(doc['results'])


def test_sensitivity_knobs_edit_the_scenario():
    raw = scenario.load_raw('paper-g2')
    assert len(variants(raw)) == 1 + 2 * len(KNOBS)
    sc = scenario.parse(edit(raw, 'hull.nr', -0.045))
    assert sc.vessel.hull.nr == -0.045
    sc = scenario.parse(edit(raw, 'buoy.drag_coefficient', 0.2))
    assert all(b.drag_coefficient == 0.2 for line in sc.lines for b in line.buoys)
    sc = scenario.parse(edit(raw, 'chain.studless', (2.4, 1.15)))
    assert {(line.chain.cd_normal, line.chain.cd_tangential) for line in sc.lines} == {
        (2.4, 1.15)}
    assert scenario.parse(edit(raw, 'drag.lines', 'off')).line_drag == 'off'


def test_catastrophe_modules_import_no_ros():
    code = ('import sys\n'
            'import moor_ros.model.catastrophe.plane, moor_ros.model.catastrophe.plan, '
            'moor_ros.tools.catastrophe_run, moor_ros.tools.catastrophe_plot, '
            'moor_ros.tools.sensitivity\n'
            'bad = [m for m in sys.modules if m.split(".")[0] == "rclpy" '
            'or m.split(".")[0].endswith("_msgs")]\n'
            'print(",".join(bad))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120, check=True, env=ENV).stdout.strip()
    assert out == ''


@pytest.mark.timeout(300)
def test_moor_sensitivity_runs_the_study_on_its_own_command(tmp_path):
    out = tmp_path / 'sens'
    proc = subprocess.run([sys.executable, '-m', 'moor_ros.cli', 'sensitivity', '--scenario',
                           'paper-g2', '--depths', '750', '--resolution', '2x2', '--workers',
                           '2', '--out', str(out), '--json'], capture_output=True, text=True,
                          timeout=240, env=ENV)
    assert proc.returncode == 0, proc.stderr[-2000:]
    doc = json.loads(proc.stdout)
    assert json.loads((out / 'sensitivity.json').read_text()) == doc
    rows = doc['results']
    # the baseline, both ends of every knob, then all knobs at their destabilising ends
    assert [r['variant'] for r in rows[:1]] == ['baseline'] and len(rows) == 2 + 2 * len(KNOBS)
    assert rows[-1]['variant'] == 'all at destabilising ends'
    assert len((out / 'sensitivity.csv').read_text().splitlines()) == 1 + len(rows)
    base = rows[0]
    assert base['fractions'] == {'I': 1.0, 'II': 0.0, 'III': 0.0}
    # G2 at 750 m, the baseline of docs/validation.md §6
    assert base['dynamic_margin'] == pytest.approx(1.5e-3, rel=0.1)
    assert 0.0 < rows[-1]['dynamic_margin'] < base['dynamic_margin']
    nr = next(t for t in doc['thresholds'] if t['knob'].startswith("N'_r scale ("))
    assert len(doc['thresholds']) == 3 and -1.0 < nr['hopf_at'] < 1.0  # less yaw damping

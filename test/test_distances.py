# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Distance to the stability boundary: continuation against independent references."""

import json
import math
from pathlib import Path

from moor_ros.cli.main import main
from moor_ros.model.catastrophe import distances as distances_module
from moor_ros.model.catastrophe.distances import (describe_mode, DistanceCancelled, DistanceError,
                                                  distances, OVERLOAD)
from moor_ros.model.catastrophe.plane import Axis, PlaneSolver, PlaneSpec
from moor_ros.model.equilibrium import find_equilibrium, mirror_equilibria
from moor_ros.model.integrate import simulate
from moor_ros.model.integrity.conditions import line_utilisations, most_loaded, SAFETY_FACTORS
from moor_ros.model.scenario import apply_overrides, load_raw, parse
from moor_ros.model.system import MooringSystem
import numpy as np
import pytest

SCAN_STEP = 0.02  # [m/s] resolution of the brute-force scan in current speed
FPSO = Path(__file__).parent / 'fixtures' / 'fpso_issue.yaml'  # the user's file of issue 17


def _system(name='paper-g1', **overrides):
    return MooringSystem(parse(apply_overrides(load_raw(name), overrides)))


@pytest.fixture(scope='module')
def g1():
    system = _system()
    eq = find_equilibrium(system)
    assert eq.converged and eq.stability.region == 'I'
    return system, eq


@pytest.fixture(scope='module')
def g1_speed(g1):
    system, eq = g1
    return {d.direction: d for d in distances(system, eq, ('current_speed',))}


def test_critical_current_speed_matches_brute_force_scan(g1_speed):
    """G1, 750 m: the first unstable speed of an independent scan brackets the critical one."""
    up = g1_speed['increase']
    assert up.kind == 'static' and up.region == 'II'
    previous = 1.0289
    for speed in np.arange(1.0289 + SCAN_STEP, 2.0, SCAN_STEP):
        eq = find_equilibrium(_system(current_speed=float(speed)))  # from the default start
        assert eq.converged
        if eq.stability.region != 'I':
            assert eq.stability.region == 'II' and eq.stability.static_loss
            break
        previous = float(speed)
    else:
        pytest.fail('the scan found no loss of stability below 2 m/s')
    assert previous < up.critical_value <= speed
    assert up.delta == pytest.approx(up.critical_value - 1.0289, abs=1e-9)
    assert 'vessel sway' in up.mode and 'sideways' in up.mode


def test_no_loss_when_current_slackens(g1_speed):
    """G1, 750 m: stable down to the lower end of the range, as a coarse scan confirms."""
    down = g1_speed['decrease']
    assert down.critical_value is None and down.kind is None
    assert 'none within the physical range' in down.message
    for speed in (0.05, 0.3, 0.6, 0.9):
        assert find_equilibrium(_system(current_speed=speed)).stability.region == 'I'


def test_critical_buoy_diameter_matches_catastrophe_boundary(g1):
    """G1, l_w2 = 700 m, 750 m: critical D_B = the catastrophe set's static boundary (~6.08 m)."""
    system, eq = g1
    found = distances(system, eq, ('buoy_diameter',))
    down, up = sorted((d for d in found if d.kind != 'overload'), key=lambda d: d.direction)
    assert up.direction == 'increase' and up.critical_value is None
    spec = PlaneSpec('paper-g1', load_raw('paper-g1'), 750.0, Axis('buoy_diameter', 5.0, 7.0, 2),
                     Axis('suspended_length', 700.0, 750.0, 2))
    solver = PlaneSolver(spec)
    a, b = solver.point(0.0, 0.0), solver.point(1.0, 0.0)
    boundary = solver.locate(a, b, 'static')
    reference = spec.x.value(boundary.s)
    assert reference == pytest.approx(6.08, abs=0.05)
    assert down.kind == 'static'
    assert down.critical_value == pytest.approx(reference, abs=2e-3)  # both tolerances ~5e-4 m


def _sway_history(speed, duration=8000.0):
    system = _system(current_speed=speed)
    eq = find_equilibrium(system)
    start = eq.state.copy()
    start[4] += 2.0  # [m] along the critical (sway) mode
    result = simulate(system, start, duration, 200.0)
    assert result.success, result.message
    return system, eq, result.states[:, 4] - eq.state[4]


def test_simulation_either_side_of_critical_speed(g1_speed):
    """Just before the critical speed the sway settles; just past it grows toward a mirror."""
    critical = g1_speed['increase'].critical_value
    _, _, before = _sway_history(critical - 0.1)
    assert abs(before[-1]) < 0.6 * abs(before[0])
    system, eq, after = _sway_history(critical + 0.1)
    assert abs(after[-1]) > 1.5 * abs(after[0])
    tail = after[len(after) // 2:]
    assert np.all(np.diff(tail) > 0.0)  # monotonic growth along the real mode: no oscillation
    mirrors = mirror_equilibria(system, eq)
    assert mirrors, 'a static loss must have mirror equilibria'
    side = [m for m in mirrors if m.state[4] - eq.state[4] > 0.0]
    assert side and abs(math.degrees(side[0].state[5])) > 0.5  # yawed, swayed offset ahead


def _counting_newton(monkeypatch):
    calls = []
    real = distances_module.newton

    def counted(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)
    monkeypatch.setattr(distances_module, 'newton', counted)
    return calls


@pytest.mark.parametrize('speed', [1.0289, 1.15])
def test_warm_start_gives_the_cold_answers_with_fewer_solves(g1_speed, monkeypatch, speed):
    """Hints from an earlier answer give the same critical speed with fewer solves.

    The hints are from the answer at 1.0289 m/s; checked at the same present speed and after the
    current rose to 1.15 m/s.
    """
    system = _system(current_speed=speed)
    eq = find_equilibrium(system)
    calls = _counting_newton(monkeypatch)
    cold = {d.direction: d for d in distances(system, eq, ('current_speed',))}
    n_cold = len(calls)
    calls.clear()
    hints = {('current_speed', d): g1_speed[d] for d in ('increase', 'decrease')}
    warm = {d.direction: d for d in distances(system, eq, ('current_speed',), hints=hints)}
    n_warm = len(calls)
    tolerance = 1e-4 * (5.0 - 0.01)  # the default tolerance of the range
    assert warm['increase'].kind == cold['increase'].kind == 'static'
    assert warm['increase'].critical_value == pytest.approx(cold['increase'].critical_value,
                                                            abs=tolerance)
    assert warm['increase'].delta == pytest.approx(warm['increase'].critical_value - speed,
                                                   abs=1e-9)
    assert warm['decrease'].critical_value is cold['decrease'].critical_value is None
    assert n_warm < n_cold, (n_warm, n_cold)
    assert warm['increase'].bracket.lo_value < warm['increase'].critical_value \
        <= warm['increase'].bracket.hi_value


@pytest.mark.parametrize('name, value', [('current_speed', 1.2), ('current_direction', -170.0)])
def test_current_fast_path_builds_the_same_system(g1, name, value):
    """Continuation in the current re-uses the parsed scenario: same scenario, same f(x)."""
    system, eq = g1
    cont = distances_module._Continuation(system.scenario, name, 1e-4, 0.1)
    fast = cont.system(value)
    slow = MooringSystem(parse(apply_overrides(system.scenario.source, {name: value})))
    assert fast.scenario == slow.scenario
    x = eq.state + 0.01
    assert np.array_equal(fast.rates(x), slow.rates(x))
    assert np.array_equal(fast.jacobian(x), slow.jacobian(x))


def test_stop_cancels_the_computation(g1):
    """A stop callable that says so ends the computation before the next solve."""
    system, eq = g1
    with pytest.raises(DistanceCancelled):
        distances(system, eq, ('current_speed',), stop=lambda: True)


def test_describe_mode_names_the_dofs(g1):
    """A pure vessel sway vector names the vessel sway only; a buoy heave names the buoy."""
    system, eq = g1
    vector = np.zeros(system.dimension)
    vector[4] = 1.0
    assert describe_mode(system, eq.state, vector) == 'vessel sway'
    vector[:] = 0.0
    vector[system.buoy_columns(2)] = (0.0, 0.0, 1.0)
    assert describe_mode(system, eq.state, vector) == 'buoy line3 vertical'


def test_ranges_and_bad_parameters(g1):
    """A narrow range finds nothing; unknown parameters are refused by name."""
    system, eq = g1
    found = distances(system, eq, ('current_speed',), ranges={'current_speed': (0.9, 1.2)})
    assert all(d.critical_value is None for d in found)
    with pytest.raises(DistanceError, match='speed_of_light'):
        distances(system, eq, ('speed_of_light',))


def test_cli_distances_json(capsys):
    """`moor equilibrium --distances --json` has the distances list with its keys."""
    assert main(['equilibrium', '--scenario', 'paper-g1', '--distances', '--parameters',
                 'buoy_diameter', '--json']) == 0
    doc = json.loads(capsys.readouterr().out)
    changes = [d for d in doc['distances'] if d['kind'] != 'overload']
    assert [d['direction'] for d in changes] == ['increase', 'decrease']
    for entry in doc['distances']:
        assert {'parameter', 'direction', 'critical_value', 'delta', 'kind', 'mode',
                'searched_to', 'reason'} <= set(entry)
    assert changes[1]['kind'] == 'static'
    # bigger buoys reach the surface (D_B ~8.9 m) before G1's lines reach their allowed
    # utilisation: from there the buoys float partly out and pull no harder (no overload)
    assert [d for d in doc['distances'] if d['kind'] == 'overload'] == []


def test_cli_bad_parameters_exit_2(capsys):
    """A bad --parameters list ends with exit status 2 and one line on stderr."""
    assert main(['equilibrium', '--distances', '--parameters', 'current_speed,depth']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and "'depth'" in err


def test_distances_module_imports_no_ros():
    """The distances module is pure numpy/scipy: no rclpy or *_msgs in a fresh interpreter."""
    import subprocess
    import sys
    code = ('import sys\nimport moor_ros.model.catastrophe.distances\n'
            "bad = [m for m in sys.modules if m.startswith('rclpy') or m.endswith('_msgs')]\n"
            'assert not bad, bad\n')
    subprocess.run([sys.executable, '-c', code], check=True, timeout=120)


def test_worker_loop_answers_cancels_and_ends(g1):
    """serve(): a job is answered, a bad one fails with a reason, None ends the loop."""
    import multiprocessing
    import threading
    system, eq = g1
    parent, child = multiprocessing.Pipe()
    loop = threading.Thread(target=distances_module.serve, args=(child,), daemon=True)
    loop.start()
    parent.send((system.scenario, eq.state, ('current_speed',), {}))
    assert parent.poll(120.0)
    kind, results, elapsed = parent.recv()
    assert kind == 'done' and elapsed > 0.0
    assert results[0].critical_value == pytest.approx(1.2979, abs=2e-3)
    parent.send((system.scenario, eq.state, ('wind',), {}))
    assert parent.poll(60.0)
    kind, reason, _ = parent.recv()
    assert kind == 'failed' and "parameter 'wind'" in reason
    parent.send((system.scenario, eq.state, ('current_direction',), {}))
    parent.send(None)  # arrives during the computation: cancels it, then ends the loop
    assert parent.poll(60.0)
    assert parent.recv()[0] == 'cancelled'
    loop.join(30.0)
    assert not loop.is_alive()


# --- overload is a limit ----------------------------------------------------------------------

UTILISATION_TOLERANCE = 1e-3  # [-] on the utilisation at a located overload


def _utilisation_at(name, **values):
    """Return the most loaded line and its utilisation at the principal equilibrium."""
    system = _system(name, **values)
    eq = find_equilibrium(system)
    assert eq.converged, eq.message
    return most_loaded(line_utilisations(system, eq.state))


def test_no_overload_in_buoy_diameter_once_the_buoys_reach_the_surface(g1):
    """G1: bigger buoys pull the lines harder only until they reach the surface.

    On main the buoys rose out of the water and the lines reached the allowed utilisation at
    D_B = 9.66 m; with the buoyancy of the submerged volume the buoys float at the surface
    (partly out) and the most loaded line stays below the allowed utilisation (searched to
    15 m; checked directly at 12 m).
    """
    system, eq = g1
    assert [d for d in distances(system, eq, ('buoy_diameter',)) if d.kind == OVERLOAD] == []
    allowed = 1.0 / SAFETY_FACTORS[0]
    line, at = _utilisation_at('paper-g1', buoy_diameter=12.0)
    assert line in ('line1', 'line2') and 0.3 < at < allowed
    big = MooringSystem(parse(apply_overrides(load_raw('paper-g1'), {'buoy_diameter': 12.0})))
    state = find_equilibrium(big).state
    tops = state[6:].reshape(-1, 6)[:, 5] + 6.0
    assert np.all(tops > 0.0) and np.all(tops < 12.0)  # every buoy partly out of the water


def test_fpso_overload_in_current_speed_matches_a_direct_evaluation():
    """Issue 17's FPSO: not 'none within 5 m/s': line2 reaches 1/1.67 of its MBS before 3 m/s.

    (At 3 m/s it is at 0.81, the issue's number.)
    """
    system = MooringSystem(parse(load_raw(str(FPSO))))
    eq = find_equilibrium(system)
    found = distances(system, eq, ('current_speed',))
    (over,) = [d for d in found if d.kind == OVERLOAD]
    assert over.direction == 'increase' and over.line == 'line2'
    assert 1.0 < over.critical_value < 3.0
    line, at = _utilisation_at(str(FPSO), current_speed=over.critical_value)
    assert line == 'line2' and at == pytest.approx(over.allowed_utilisation,
                                                   abs=UTILISATION_TOLERANCE)
    assert _utilisation_at(str(FPSO), current_speed=3.0)[1] == pytest.approx(0.81, abs=0.01)
    assert 'overload at' in over.message and 'line2' in over.message


def test_a_line_over_the_allowed_already_is_an_overload_at_distance_zero(g1):
    """With an allowed utilisation below the present one, both ways give distance 0."""
    system, eq = g1
    found = distances(system, eq, ('current_speed',), allowed_utilisation=0.1,
                      ranges={'current_speed': (0.9, 1.2)})
    over = [d for d in found if d.kind == OVERLOAD]
    assert [d.direction for d in over] == ['increase', 'decrease']
    for d in over:
        assert d.delta == 0.0 and d.critical_value == pytest.approx(1.0289, abs=1e-9)
        assert d.utilisation > 0.1 and 'at the present value' in d.message
    with pytest.raises(DistanceError, match='allowed_utilisation'):
        distances(system, eq, ('current_speed',), allowed_utilisation=0.0)


def test_an_overload_counts_only_before_the_region_change(g1):
    """G1 in current speed: the static loss is at 1.2979 m/s, where line1 is at 0.17699.

    An allowed utilisation of 0.17695 is reached just before it (reported, and the static loss
    too); one of 0.1770 only just past it, on the branch beyond the loss (not reported).
    """
    system, eq = g1
    before = distances(system, eq, ('current_speed',), allowed_utilisation=0.17695)
    up = [d for d in before if d.direction == 'increase']
    assert [d.kind for d in up] == ['static', OVERLOAD]
    assert 1.2 < up[1].critical_value < up[0].critical_value
    assert _utilisation_at('paper-g1', current_speed=up[1].critical_value)[1] == pytest.approx(
        0.17695, abs=1e-5)
    after = distances(system, eq, ('current_speed',), allowed_utilisation=0.1770)
    assert [d.kind for d in after if d.direction == 'increase'] == ['static']


def test_the_monitor_warns_of_overload_publishes_it_and_keeps_it_out_of_hints(monkeypatch):
    """LiveDistances: an overload is a WARN text below its threshold and published, no hint.

    On /moor/stability/distances it stands beside the region change of its parameter and
    direction (``P.D.overload.critical_value``, ``.delta``); NaN where none was found.
    """
    from moor_ros.ros.convert import distances as distances_message, labelled_values
    from moor_ros.monitor import distances as live

    class Worker:
        def __init__(self, *args):
            self.busy, self.jobs = False, []

        def submit(self, context, job):
            self.jobs.append(job)

        def close(self):
            pass
    monkeypatch.setattr(live, 'ModelWorker', Worker)
    system = _system()
    published = []
    monitor = live.LiveDistances(None, lambda: system, lambda *answer: published.append(answer))
    change = distances_module.Distance('current_speed', 'increase', None, None, None, None,
                                       'none within the physical range')
    over = distances_module.Distance('current_speed', 'increase', 1.1, 0.07, OVERLOAD, None,
                                     'overload at 1.1 m/s (+0.07 m/s): line1 reaches ...',
                                     line='line1', utilisation=0.5, allowed_utilisation=0.6)
    down = distances_module.Distance('current_speed', 'decrease', 0.2, -0.83, 'static', None,
                                     'static loss at 0.2 m/s')
    monitor._on_answer(system, (change, over, down), 0.5)
    assert list(published[0][0]) == [change, over, down]
    assert monitor._hints == {('current_speed', 'increase'): change,
                              ('current_speed', 'decrease'): down}
    values = labelled_values(distances_message(*published[0]))
    assert values['current_speed.increase.overload.critical_value'] == 1.1
    assert values['current_speed.increase.overload.delta'] == 0.07
    assert math.isnan(values['current_speed.increase.delta'])  # no region change up
    assert values['current_speed.decrease.delta'] == -0.83
    assert math.isnan(values['current_speed.decrease.overload.delta'])  # no overload down
    assert values['computation_time_s'] == 0.5
    assert monitor.near(lambda name: 0.2572) == [
        'current_speed increase: overload at 1.1 m/s (+0.07 m/s): line1 reaches ...']
    assert monitor.near(lambda name: 0.05) == []
    values = monitor.values()
    assert values['distance.current_speed.increase.overload'].startswith('overload at 1.1')
    assert values['distance.current_speed.increase'] == 'none within the physical range'
    eq = find_equilibrium(system)
    monitor.request(system, eq, ('current_speed',), live.allowed_utilisation((2.0, 1.25), None))
    assert monitor._worker.jobs[-1][-1] == 0.5

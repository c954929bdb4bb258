# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Distance to the stability boundary: continuation against independent references."""

import json
import math

from moor_ros.cli.main import main
from moor_ros.model.catastrophe import distances as distances_module
from moor_ros.model.catastrophe.distances import (describe_mode, DistanceCancelled, DistanceError,
                                                  distances)
from moor_ros.model.catastrophe.plane import Axis, PlaneSolver, PlaneSpec
from moor_ros.model.equilibrium import find_equilibrium, mirror_equilibria
from moor_ros.model.integrate import simulate
from moor_ros.model.scenario import apply_overrides, load_raw, parse
from moor_ros.model.system import MooringSystem
import numpy as np
import pytest

SCAN_STEP = 0.02  # [m/s] resolution of the brute-force scan in current speed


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
    down, up = sorted(distances(system, eq, ('buoy_diameter',)),
                      key=lambda d: d.direction)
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
    assert [d['direction'] for d in doc['distances']] == ['increase', 'decrease']
    for entry in doc['distances']:
        assert {'parameter', 'direction', 'critical_value', 'delta', 'kind', 'mode'} <= set(entry)
    assert doc['distances'][1]['kind'] == 'static'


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
    subprocess.run([sys.executable, '-c', code], check=True)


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

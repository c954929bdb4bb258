# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Simulator and monitor as separate processes on loopback DDS, against the offline model."""

from graph_helpers import closing, Listener, node_process, processes
from moor_ros.model import equilibrium, scenario, system
import pytest

pytestmark = pytest.mark.xdist_group('ros_realtime')  # conftest.py


def offline(name, **overrides):
    ms = system.MooringSystem(scenario.load(name, overrides))
    eq = equilibrium.find_equilibrium(ms)
    assert eq.converged
    return eq.stability


@pytest.fixture
def listener():
    with closing(Listener()) as lis:
        yield lis


def start_nodes(name, *params):
    sim = node_process('moor_ros.ros.simulator_node', '-p', f'scenario:={name}',
                       '-p', 'time_scale:=5.0', *params)
    mon = node_process('moor_ros.ros.monitor_node', '-p', 'update_rate:=4.0')
    return processes(sim, mon)


@pytest.mark.parametrize('name', ['paper-g1', 'paper-g2'])
def test_nodes_talk_and_monitor_agrees_with_offline(listener, name):
    expected = offline(name)
    with start_nodes(name) as (sim, mon):
        assert listener.spin_until(lambda: listener.odom and len(listener.margins) >= 2, 90.0)
        assert sim.poll() is None and mon.poll() is None
        odom = listener.odom[-1]
        assert odom.header.frame_id == 'odom' and odom.child_frame_id == 'base_link'
        assert odom.pose.pose.position.x == pytest.approx(
            offline_x(name), abs=0.5)  # the simulator starts at the equilibrium
        assert listener.regions[-1] == expected.region
        assert listener.margins[-1] == pytest.approx(expected.margin, rel=1e-4)


def offline_x(name):
    ms = system.MooringSystem(scenario.load(name))
    return equilibrium.find_equilibrium(ms).state[3]


def test_live_current_change_moves_the_margin_and_a_refused_value_changes_nothing(listener):
    slow = offline('paper-g2', current_speed=0.5)
    fast = offline('paper-g2', current_speed=1.0289)
    assert abs(slow.margin - fast.margin) > 1e-4
    with start_nodes('paper-g2', '-p', 'current_speed:=0.5') as (sim, mon):
        assert listener.spin_until(
            lambda: listener.margins and listener.margins[-1] == pytest.approx(
                slow.margin, rel=1e-4), 90.0)
        result = listener.set_double('current_speed', 1.0289)
        assert result.successful, result.reason
        seen = len(listener.margins)
        assert listener.spin_until(lambda: len(listener.margins) >= seen + 5, 30.0)
        updates = listener.margins[seen:seen + 5]
        hits = [k for k, m in enumerate(updates) if m == pytest.approx(fast.margin, rel=1e-4)]
        assert hits, f'margin {updates} never reached {fast.margin}'
        # refused: negative speed, NaN, and a buoy larger than the range
        n_scenarios = len(listener.scenarios)
        for name, value in (('current_speed', -1.0), ('current_speed', float('nan')),
                            ('buoy_diameter', 0.0), ('suspended_length', 1600.0)):
            refused = listener.set_double(name, value)
            assert not refused.successful and refused.reason
        seen = len(listener.margins)
        assert listener.spin_until(lambda: len(listener.margins) >= seen + 4, 30.0)
        for m in listener.margins[seen:]:
            assert m == pytest.approx(fast.margin, rel=1e-4)
        assert set(listener.regions[-4:]) == {fast.region}
        assert len(listener.scenarios) == n_scenarios  # the scenario was not re-published
        assert sim.poll() is None and mon.poll() is None


def test_monitor_reports_region_iii_where_the_published_drag_has_it(listener):
    """The live monitor reports the published drag's region III on paper-g2-published.

    At 800 m, D_B = 5 m, l_w2 = 600 m: the forward buoys' dynamic loss
    (test/test_published_drag.py).
    """
    corner = {'water_depth': 800.0, 'buoy_diameter': 5.0, 'suspended_length': 600.0}
    expected = offline('paper-g2-published', **corner)
    assert expected.region == 'III' and expected.margin < -5e-3
    params = [arg for key, value in corner.items() for arg in ('-p', f'{key}:={value}')]
    with start_nodes('paper-g2-published', *params) as (sim, mon):
        assert listener.spin_until(lambda: len(listener.margins) >= 2, 90.0)
        assert sim.poll() is None and mon.poll() is None
        assert listener.regions[-1] == 'III'
        assert listener.margins[-1] == pytest.approx(expected.margin, rel=1e-3)

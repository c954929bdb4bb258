# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Simulator and monitor as separate processes on loopback DDS, against the offline model."""

import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64, String

from graph_helpers import node_process, processes, spin_until
from moor_ros.model import equilibrium, scenario, system
from moor_ros.ros import topics


def offline(name, **overrides):
    ms = system.MooringSystem(scenario.load(name, overrides))
    eq = equilibrium.find_equilibrium(ms)
    assert eq.converged
    return eq.stability


class Listener:
    """A test node recording what the simulator and monitor publish."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('moor_test_listener', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.odom, self.regions, self.margins, self.scenarios = [], [], [], []
        ns = topics.NAMESPACE
        self.node.create_subscription(Odometry, f'{ns}/{topics.VESSEL_ODOM}',
                                      self.odom.append, topics.RELIABLE_10)
        self.node.create_subscription(String, f'{ns}/{topics.REGION}',
                                      lambda m: self.regions.append(m.data), topics.LATCHED)
        self.node.create_subscription(Float64, f'{ns}/{topics.MARGIN}',
                                      lambda m: self.margins.append(m.data), topics.RELIABLE_10)
        self.node.create_subscription(String, f'{ns}/{topics.SCENARIO}',
                                      lambda m: self.scenarios.append(m.data), topics.LATCHED)
        self.params = self.node.create_client(SetParameters,
                                              f'{ns}/moor_simulator/set_parameters')

    def spin_until(self, predicate, timeout):
        return spin_until(self.executor, predicate, timeout)

    def set_double(self, name, value):
        assert self.spin_until(self.params.service_is_ready, 30.0)
        request = SetParameters.Request(parameters=[ParameterMsg(
            name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                            double_value=value))])
        future = self.params.call_async(request)
        assert self.spin_until(future.done, 30.0)
        return future.result().results[0]

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def listener():
    lis = Listener()
    try:
        yield lis
    finally:
        lis.close()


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

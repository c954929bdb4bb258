# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The simulator playing a real vessel (``sensors_only``) on loopback DDS.

As a separate process: only sensor topics carry data, the scenario stays the nominal intact one
after a live line failure, a bad line name is refused, and the odometry shows the vessel
leaving.
"""

from geometry_msgs.msg import PoseArray, Vector3Stamped
from graph_helpers import closing, Listener, node_process, processes
from moor_ros.model.scenario import load_raw
from moor_ros.ros import convert, topics
import numpy as np
import pytest
from rcl_interfaces.msg import ParameterType, ParameterValue
from std_msgs.msg import Float64MultiArray, String
from visualization_msgs.msg import MarkerArray
import yaml

NS = topics.NAMESPACE
FORBIDDEN = (f'{NS}/{topics.STATE}', f'{NS}/{topics.BUOYS}', f'{NS}/{topics.MARKERS}')
LINES = ('line1', 'line2', 'line3', 'line4')

pytestmark = [pytest.mark.timeout(240), pytest.mark.xdist_group('ros_realtime')]  # conftest.py


class FieldListener(Listener):
    """The test listener, also recording tensions, currents and the forbidden topics."""

    def __init__(self):
        super().__init__()
        self.tensions, self.currents, self.forbidden = [], [], []
        sub = self.node.create_subscription
        sub(Float64MultiArray, f'{NS}/{topics.LINE_TENSION}', self.tensions.append,
            topics.RELIABLE_10)
        sub(Vector3Stamped, f'{NS}/{topics.CURRENT}', self.currents.append, topics.RELIABLE_10)
        for topic, kind in zip(FORBIDDEN, (Float64MultiArray, PoseArray, MarkerArray)):
            sub(kind, topic, self.forbidden.append, topics.RELIABLE_10)

    def set_names(self, name, names):
        return self.set_value(name, ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                                                   string_array_value=names))


def _x_after(odom, t0):
    return np.array([m.pose.pose.position.x for m in odom
                     if convert.seconds(m.header.stamp) > t0])


def test_sensors_only_publishes_sensors_and_keeps_the_nominal_scenario():
    nominal = load_raw('paper-g2')
    sim = node_process('moor_ros.ros.simulator_node', '-p', 'scenario:=paper-g2',
                       '-p', 'sensors_only:=true', '-p', 'time_scale:=40.0',
                       '-p', 'publish_rate:=2.0')
    with closing(FieldListener()) as lis, processes(sim):
        assert lis.spin_until(lambda: len(lis.odom) >= 40 and lis.scenarios and lis.tensions
                              and lis.currents, 90.0)
        assert sim.poll() is None
        labels = convert.array_labels(lis.tensions[-1])
        assert labels == [f'{name}.tension_fairlead' for name in LINES]
        before = _x_after(lis.odom, 0.0)
        assert 0.5 < before.std() < 2.0  # DGPS noise of 1 m about a vessel at rest
        assert abs(before.mean() - 40.0) < 1.0
        current = [m.vector.x for m in lis.currents]
        assert abs(np.mean(current) + 1.0289) < 0.05 and 0.02 < np.std(current) < 0.1
        assert yaml.safe_load(lis.scenarios[-1]) == nominal

        refused = lis.set_names('failed_lines', ['line9'])
        assert not refused.successful and "'line9': not a line" in refused.reason
        failed_at = convert.seconds(lis.odom[-1].header.stamp)
        result = lis.set_names('failed_lines', ['line3'])
        assert result.successful, result.reason
        healed = lis.set_names('failed_lines', [''])
        assert not healed.successful and 'cannot be undone' in healed.reason
        assert lis.spin_until(lambda: convert.seconds(lis.odom[-1].header.stamp)
                              > failed_at + 300.0, 60.0)
        late = _x_after(lis.odom, failed_at + 240.0)
        assert late.size >= 10 and late.mean() - before.mean() > 8.0  # away from line3
        line3 = [convert.labelled_values(m)['line3.tension_fairlead'] for m in lis.tensions]
        intact = np.mean(line3[:10])
        assert intact > 5e5 and max(abs(v) for v in line3[-20:]) < 0.1 * intact

        # the scenario was never re-published; a late subscriber gets the nominal one
        assert len(lis.scenarios) == 1
        latched = []
        lis.node.create_subscription(String, f'{NS}/{topics.SCENARIO}',
                                     lambda m: latched.append(m.data), topics.LATCHED)
        assert lis.spin_until(lambda: latched, 30.0)
        assert yaml.safe_load(latched[0]) == nominal
        # nothing a real vessel cannot measure: no publisher, no message
        assert lis.forbidden == []
        for topic in FORBIDDEN:
            assert lis.node.get_publishers_info_by_topic(topic) == [], topic
        assert sim.poll() is None


def test_full_state_mode_republishes_the_damaged_scenario():
    sim = node_process('moor_ros.ros.simulator_node', '-p', 'scenario:=paper-g2',
                       '-p', 'time_scale:=20.0', '-p', 'publish_rate:=2.0')
    with closing(FieldListener()) as lis, processes(sim):
        assert lis.spin_until(lambda: lis.scenarios and lis.odom, 90.0)
        assert lis.node.get_publishers_info_by_topic(f'{NS}/{topics.STATE}') != []
        result = lis.set_names('lost_buoys', ['line1'])
        assert result.successful, result.reason
        assert lis.spin_until(lambda: len(lis.scenarios) >= 2, 30.0)
        lines = yaml.safe_load(lis.scenarios[-1])['lines']
        assert [line['name'] for line in lines] == list(LINES)
        assert lines[0]['buoys'] == [] and lines[1]['buoys']
        assert sim.poll() is None

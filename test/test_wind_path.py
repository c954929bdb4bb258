# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Test the measured wind (``/moor/wind``) on its way to the monitor's analysis.

- Without ROS: the filtered wind replaces the scenario's while fresh (on top of the current in
  use), one scenario per rebuild step; stale or ``wind_source`` scenario: the scenario's wind.
- With ROS: a monitor process fed odometry and wind by the test reports the filtered wind it
  analyses under, refuses a non-finite or foreign-frame wind with the reason, and goes back to
  the scenario's wind when the wind stops. Every wait is bounded; the process is stopped.
"""

import math
import time

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from graph_helpers import closing, Listener, node_process, processes
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.integrity.sample import SensorSample
from moor_ros.model.scenario import load
from moor_ros.model.system import MooringSystem
from moor_ros.monitor.current import CurrentInUse, WIND_REBUILD, WindInUse
from moor_ros.ros import convert, topics
from moor_ros.ros.sensors import SensorInputs
from nav_msgs.msg import Odometry
import numpy as np
import pytest

NS = topics.NAMESPACE
SCENARIO = 'paper-g2-ocimf'  # windage tables; no wind by default (toward 180 deg)


class _Sensors:
    """What :class:`WindInUse` and :class:`CurrentInUse` ask of the sensor inputs."""

    def __init__(self):
        self.current = self.wind = None
        self.age = 0.5

    def filtered_current(self):
        return self.current

    def current_age(self):
        return 0.5 if self.current is not None else math.inf

    def filtered_wind(self):
        return self.wind

    def wind_age(self):
        return self.age if self.wind is not None else math.inf


def _in_use(wind_timeout: float):
    """Return (sensors, params, CurrentInUse, WindInUse, the scenario) with ``auto`` sources.

    The current goes stale after 10 s, the wind after ``wind_timeout`` [s]; ``params`` can be
    changed by the test.
    """
    sensors = _Sensors()
    params = {'current_source': 'auto', 'current_timeout': 10.0, 'wind_source': 'auto',
              'wind_timeout': wind_timeout}
    return (sensors, params, CurrentInUse(sensors, params.__getitem__),
            WindInUse(sensors, params.__getitem__), load(SCENARIO))


def test_the_filtered_wind_replaces_the_scenarios_while_fresh():
    """Check the scenario the analysis takes under a measured wind.

    12 m/s toward 250 deg with a current 0.6 m/s toward 30 deg: both in the one scenario; half a
    rebuild step keeps the object, four halves make the next; a stale wind (older than
    ``wind_timeout``) or ``wind_source`` scenario gives the scenario's wind (0 m/s) back.
    """
    sensors, params, current, wind, base = _in_use(wind_timeout=10.0)
    assert base.wind_speed == 0.0
    assert wind.scenario(base, 'sensors') is base  # no wind message: the scenario's wind
    sensors.current = (0.6 * math.cos(math.radians(30.0)), 0.6 * math.sin(math.radians(30.0)))
    sensors.wind = (12.0 * math.cos(math.radians(250.0)), 12.0 * math.sin(math.radians(250.0)))
    analysed = wind.scenario(current.scenario(base, 'sensors'), 'sensors')
    assert analysed.wind_speed == pytest.approx(12.0, abs=1e-12)
    assert math.degrees(analysed.wind_direction) % 360.0 == pytest.approx(250.0, abs=1e-9)
    assert analysed.current_speed == pytest.approx(0.6, abs=1e-12)
    assert analysed.source['environment']['wind']['speed'] == pytest.approx(12.0, abs=1e-12)
    values = wind.values(analysed, 'sensors')
    assert values['wind_source'] == 'measured (filtered)'
    assert float(values['wind_speed_used']) == pytest.approx(12.0, abs=1e-6)
    # the scenario under the measured wind loads the hull: its equilibrium moves
    moved = find_equilibrium(MooringSystem(analysed)).state[3:5]
    still = find_equilibrium(MooringSystem(current.scenario(base, 'sensors'))).state[3:5]
    assert math.hypot(*(moved - still)) > 0.5
    sensors.wind = (sensors.wind[0] + 0.5 * WIND_REBUILD, sensors.wind[1])
    same_current = current.scenario(base, 'sensors')
    assert wind.scenario(same_current, 'sensors') is analysed
    sensors.wind = (sensors.wind[0] + 2.0 * WIND_REBUILD, sensors.wind[1])
    assert wind.scenario(same_current, 'sensors') is not analysed
    sensors.age = 11.0
    assert wind.scenario(same_current, 'sensors').wind_speed == 0.0
    assert wind.source_text('sensors') == 'scenario'
    sensors.age = 0.5
    assert wind.scenario(base, 'state') is base  # a full state is a simulator's truth
    params['wind_source'] = 'scenario'
    assert wind.scenario(same_current, 'sensors').wind_speed == 0.0


def test_a_value_gone_stale_during_an_analysis_keeps_the_source_it_was_analysed_under():
    """Check that a status pairs the speed used with the source it came from.

    The wind (and the current) go stale between the scenario taken for an analysis and the
    status of it (a slow update): the status still says ``measured (filtered)`` with the
    measured speed; the next analysis says ``scenario`` with the scenario's 0 m/s. Seen once
    live under load as ``scenario`` paired with 15 m/s.
    """
    sensors, _, current, wind, base = _in_use(wind_timeout=2.0)
    sensors.current = (0.0, -0.7)
    sensors.wind = (0.0, 15.0)
    analysed = wind.scenario(current.scenario(base, 'sensors'), 'sensors')
    sensors.age = 5.0  # stale from here on, the analysis still running
    values = {**current.values(analysed, 'sensors'), **wind.values(analysed, 'sensors')}
    assert values['wind_source'] == 'measured (filtered)'
    assert float(values['wind_speed_used']) == pytest.approx(15.0, abs=1e-6)
    assert values['current_source'] == 'measured (filtered)'
    assert float(values['current_speed_used']) == pytest.approx(0.7, abs=1e-6)
    following = wind.scenario(current.scenario(base, 'sensors'), 'sensors')
    values = wind.values(following, 'sensors')
    assert values['wind_source'] == 'scenario'
    assert float(values['wind_speed_used']) == pytest.approx(0.0, abs=1e-12)


def test_a_measured_value_within_the_rebuild_step_of_the_scenarios_is_named_measured():
    """Check the source named when the measured current is the scenario's within a rebuild step.

    The first analysis runs before any current message (the scenario's current); then a
    measured current 0.002 m/s off the scenario's arrives: the cached scenario serves it, and the
    status says ``measured (filtered)``, not ``scenario`` (CI once waited 120 s for that).
    When it goes stale the status says ``scenario`` again.
    """
    sensors, _, current, _, base = _in_use(wind_timeout=10.0)
    first = current.scenario(base, 'sensors')
    assert first is base and current.values(first, 'sensors')['current_source'] == 'scenario'
    vx, vy = base.current_speed * math.cos(base.current_direction), \
        base.current_speed * math.sin(base.current_direction)
    sensors.current = (vx + 0.002, vy)
    served = current.scenario(base, 'sensors')
    assert served is base  # within CURRENT_REBUILD: the same object
    assert current.values(served, 'sensors')['current_source'] == 'measured (filtered)'
    sensors.current = None  # no measurement any more
    again = current.scenario(base, 'sensors')
    assert again is base and current.values(again, 'sensors')['current_source'] == 'scenario'


def test_the_sensor_inputs_filter_the_wind_and_refuse_bad_samples():
    """Check the wind's low-pass filter (own time constant) and its refusals, by reason."""
    sensors = SensorInputs(convert.MooringFrame(), 300.0, wind_time_constant=60.0)
    first = sensors.add_wind(convert.sensed_wind(SensorSample(t=10.0, wind=(0.0, 10.0))))
    assert first.wind == pytest.approx((0.0, 10.0), abs=1e-12)
    assert first.current is None
    step = sensors.add_wind(convert.sensed_wind(SensorSample(t=70.0, wind=(0.0, 20.0))))
    # one time constant later, a first-order filter has come 1 - 1/e of the way (within the
    # discretisation of a single step)
    assert 10.0 < step.wind[1] < 20.0
    assert sensors.filtered_current() is None  # the current's filter is untouched
    for msg, reason in (
            (convert.sensed_wind(SensorSample(t=80.0, wind=(math.nan, 0.0))),
             'wind has non-finite entries'),
            (convert.sensed_wind(SensorSample(t=60.0, wind=(1.0, 0.0))), 'not after the last'),
            (convert.sensed_wind(SensorSample(t=90.0, wind=(150.0, 0.0))), 'is not a wind')):
        assert sensors.add_wind(msg) is None
        assert reason in sensors.rejected['wind'][1]
    assert sensors.rejected['wind'][0] == 3
    assert sensors.filtered_wind()[1] == pytest.approx(step.wind[1], abs=1e-12)


class _WindListener(Listener):
    def __init__(self):
        super().__init__()
        pub = self.node.create_publisher
        self.pub = {'odom': pub(Odometry, f'{NS}/{topics.VESSEL_ODOM}', topics.RELIABLE_10),
                    'wind': pub(Vector3Stamped, f'{NS}/{topics.WIND}', topics.RELIABLE_10)}

    def statuses(self, name, after=0.0):
        return [(when, st.level, st.message, {kv.key: kv.value for kv in st.values})
                for when, msg in self.diagnostics for st in msg.status
                if st.name == name and when > after]


@pytest.mark.timeout(300)
@pytest.mark.xdist_group('ros_realtime')
def test_the_monitor_analyses_under_the_measured_wind():
    """Check the monitor's wind: measured while fresh, bad ones refused, scenario's when stale.

    Odometry at the still-water equilibrium and a wind 15 m/s toward 90 deg (the beam): the
    stability status says the wind is measured (filtered) at 15 m/s; a NaN wind and one in
    frame ``map`` leave it there; 2 s without wind (wind_timeout) and the analysis says
    ``scenario`` at 0 m/s.
    """
    eq = find_equilibrium(MooringSystem(load(SCENARIO)))
    pose = tuple(float(v) for v in eq.state[3:6])
    wind = (0.0, 15.0)
    mon = node_process('moor_ros.ros.monitor_node', '-p', f'scenario:={SCENARIO}',
                       '-p', 'update_rate:=2.0', '-p', 'distance_rate:=0.0',
                       '-p', 'integrity_rate:=0.0', '-p', 'wind_timeout:=2.0')
    name = 'moor_monitor: stability'
    with closing(_WindListener()) as lis, processes(mon):
        t = [100.0]

        def feed(seconds, until, with_wind=True, bad=None):
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline and not until():
                t[0] += 0.1
                sample = SensorSample(t=t[0], pose=pose, velocity=(0.0, 0.0, 0.0), wind=wind)
                lis.pub['odom'].publish(convert.sensed_odometry(sample))
                if bad is not None:
                    lis.pub['wind'].publish(bad(sample))
                    bad = None
                elif with_wind:
                    lis.pub['wind'].publish(convert.sensed_wind(sample))
                lis.spin_until(lambda: False, 0.05)
            return until()

        def last():
            found = lis.statuses(name)
            return found[-1][3] if found else {}

        assert feed(120.0, lambda: last().get('wind_source') == 'measured (filtered)'), last()
        measured = last()
        assert float(measured['wind_speed_used']) == pytest.approx(15.0, abs=0.05)
        assert float(measured['wind_direction_used_deg']) == pytest.approx(90.0, abs=0.2)
        assert measured['region'] == 'I'

        def nan_wind(sample):
            return convert.sensed_wind(SensorSample(t=sample.t, wind=(math.nan, 0.0)))

        def foreign(sample):
            msg = convert.sensed_wind(SensorSample(t=sample.t, wind=(40.0, 0.0)))
            msg.header.frame_id = 'map'
            return msg

        # refused winds (a NaN, one 40 m/s in another frame) never reach the analysis
        for bad in (nan_wind, foreign):
            feed(0.2, lambda: False, bad=bad)
        after = time.monotonic()
        assert feed(20.0, lambda: len(lis.statuses(name, after)) >= 2), last()
        assert float(last()['wind_speed_used']) == pytest.approx(15.0, abs=0.05)
        stale_from = time.monotonic()
        assert feed(30.0, lambda: any(s[3].get('wind_source') == 'scenario'
                                      for s in lis.statuses(name, stale_from + 2.0)),
                    with_wind=False), last()
        stale = [s for s in lis.statuses(name, stale_from + 2.0)
                 if s[3].get('wind_source') == 'scenario'][-1][3]
        assert mon.poll() is None
    assert float(stale['wind_speed_used']) == pytest.approx(0.0, abs=1e-9)
    assert float(stale['wind_age_s']) > 2.0
    assert stale['region'] == 'I'
    errors = [s for s in lis.statuses(name) if s[1] == DiagnosticStatus.ERROR]
    assert not errors, errors[0]


class _SimListener(Listener):
    def __init__(self):
        super().__init__()
        self.winds = []
        self.node.create_subscription(Vector3Stamped, f'{NS}/{topics.WIND}', self.winds.append,
                                      topics.RELIABLE_10)

    def after(self, t0):
        return np.array([(m.vector.x, m.vector.y) for m in self.winds
                         if convert.seconds(m.header.stamp) > t0])


@pytest.mark.timeout(300)
@pytest.mark.xdist_group('ros_realtime')
def test_the_simulator_publishes_the_wind_with_noise_in_sensors_only_mode():
    """Check the simulator's ``/moor/wind``: the scenario's, and a live ``wind_speed``.

    Full state: exactly 8 m/s toward 90 deg. Sensors only: 12 m/s toward 90 deg with the
    anemometer's noise (0.5 m/s per component: the mean within 0.25 m/s, the spread 0.3 to
    0.8 m/s); after ``wind_speed`` := 20 the readings follow (mean within 0.25 m/s).
    """
    full = node_process('moor_ros.ros.simulator_node', '-p', f'scenario:={SCENARIO}',
                        '-p', 'wind_speed:=8.0', '-p', 'wind_direction:=90.0',
                        '-p', 'time_scale:=20.0', '-p', 'publish_rate:=2.0')
    with closing(_SimListener()) as lis, processes(full):
        assert lis.spin_until(lambda: len(lis.winds) >= 3, 90.0)
        last = lis.winds[-1]
        assert (last.header.frame_id, last.vector.x, last.vector.y, last.vector.z) == \
            pytest.approx(('odom', 0.0, 8.0, 0.0), abs=1e-9)
    sim = node_process('moor_ros.ros.simulator_node', '-p', f'scenario:={SCENARIO}',
                       '-p', 'sensors_only:=true', '-p', 'wind_speed:=12.0',
                       '-p', 'wind_direction:=90.0', '-p', 'time_scale:=40.0',
                       '-p', 'publish_rate:=2.0')
    with closing(_SimListener()) as lis, processes(sim):
        assert lis.spin_until(lambda: len(lis.winds) >= 60, 90.0)
        before = lis.after(0.0)
        assert np.abs(before.mean(axis=0) - (0.0, 12.0)).max() < 0.25, before.mean(axis=0)
        assert 0.3 < before.std(axis=0).min() and before.std(axis=0).max() < 0.8
        changed_at = convert.seconds(lis.winds[-1].header.stamp)
        result = lis.set_double('wind_speed', 20.0)
        assert result.successful, result.reason
        assert lis.spin_until(lambda: len(lis.after(changed_at + 1.0)) >= 60, 90.0)
        after = lis.after(changed_at + 1.0)
        assert np.abs(after.mean(axis=0) - (0.0, 20.0)).max() < 0.25, after.mean(axis=0)
        assert sim.poll() is None

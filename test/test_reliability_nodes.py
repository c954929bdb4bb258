# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Faults at the nodes.

Bad live parameters, bad states and scenarios, failing integration, a simulator that crashes and
restarts.

The simulator and the monitor run as separate processes on loopback DDS; a listener node in
the test publishes inputs, calls the parameter services and records the outputs. Every wait
is bounded; every process is stopped at the end, whatever happened.
"""

import math
from pathlib import Path
import signal
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_helpers import closing, node_process, spin_until, stop, teardown
from moor_ros.model import equilibrium, scenario, system
from moor_ros.ros import convert, topics
import numpy as np
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParametersAtomically
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64, Float64MultiArray, String
import yaml

SCENARIOS = Path(__file__).resolve().parents[1] / 'moor_ros' / 'model' / 'scenarios'
NS = topics.NAMESPACE
LEVELS = {DiagnosticStatus.OK: 'OK', DiagnosticStatus.WARN: 'WARN',
          DiagnosticStatus.ERROR: 'ERROR', DiagnosticStatus.STALE: 'STALE'}
START_S = 60.0  # longest wait for a node to come up and publish
WAIT_S = 30.0  # longest wait for any other expected output

pytestmark = [pytest.mark.timeout(300), pytest.mark.xdist_group('ros_realtime')]  # conftest.py


def _equilibrium(name, **overrides):
    ms = system.MooringSystem(scenario.load(name, overrides))
    eq = equilibrium.find_equilibrium(ms)
    assert eq.converged
    return ms, eq


def _value(value) -> ParameterValue:
    if isinstance(value, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
    if isinstance(value, int):
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
    if isinstance(value, float):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
    if isinstance(value, str):
        return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
    return ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=value)


def _python(value: ParameterValue):
    return {ParameterType.PARAMETER_DOUBLE: value.double_value,
            ParameterType.PARAMETER_INTEGER: value.integer_value,
            ParameterType.PARAMETER_STRING: value.string_value,
            ParameterType.PARAMETER_BOOL: value.bool_value,
            ParameterType.PARAMETER_STRING_ARRAY: list(value.string_array_value)}[value.type]


class Listener:
    """Test node: feeds inputs, calls parameter services, records what the nodes publish."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('moor_test_reliability', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.margins, self.regions, self.scenarios = [], [], []
        self.diagnostics = {'moor_monitor: stability': [], 'moor_simulator: integration': []}
        self.states = []  # (wall receive time, all finite)
        sub = self.node.create_subscription
        sub(Float64, f'{NS}/{topics.MARGIN}', lambda m: self.margins.append(m.data),
            topics.RELIABLE_10)
        sub(String, f'{NS}/{topics.REGION}', lambda m: self.regions.append(m.data),
            topics.LATCHED)
        sub(String, f'{NS}/{topics.SCENARIO}', lambda m: self.scenarios.append(m.data),
            topics.LATCHED)
        sub(DiagnosticArray, topics.DIAGNOSTICS, self._on_diagnostics, topics.RELIABLE_10)
        sub(Float64MultiArray, f'{NS}/{topics.STATE}', self._on_state, topics.RELIABLE_10)
        self.state_pub = self.node.create_publisher(Float64MultiArray, f'{NS}/{topics.STATE}',
                                                    topics.RELIABLE_10)
        self.scenario_pub = None
        self.feed = None  # a state message published at 20 Hz while set
        self.node.create_timer(0.05, self._publish_feed)
        self.clients = {}

    def _on_diagnostics(self, msg):
        for status in msg.status:
            if status.name in self.diagnostics:
                self.diagnostics[status.name].append(
                    (time.monotonic(), LEVELS[status.level], status.message,
                     {kv.key: kv.value for kv in status.values}))

    def _on_state(self, msg):
        if self.feed is None:  # our own feed is not the simulator's output
            self.states.append((time.monotonic(), bool(np.all(np.isfinite(msg.data)))))

    def _publish_feed(self):
        if self.feed is not None:
            self.state_pub.publish(self.feed)

    def publish_scenario(self, text):
        if self.scenario_pub is None:
            self.scenario_pub = self.node.create_publisher(String, f'{NS}/{topics.SCENARIO}',
                                                           topics.LATCHED)
        self.scenario_pub.publish(String(data=text))

    def spin_until(self, predicate, timeout):
        return spin_until(self.executor, predicate, timeout)

    def spin_for(self, seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    def _client(self, node, kind):
        key = (node, kind)
        if key not in self.clients:
            srv, name = {'set': (SetParametersAtomically, 'set_parameters_atomically'),
                         'get': (GetParameters, 'get_parameters')}[kind]
            self.clients[key] = self.node.create_client(srv, f'{NS}/{node}/{name}')
        client = self.clients[key]
        assert self.spin_until(client.service_is_ready, START_S)
        return client

    def set_parameters(self, node, **values):
        """Set parameters atomically (all or none); returns [SetParametersResult]."""
        request = SetParametersAtomically.Request(parameters=[
            ParameterMsg(name=k, value=_value(v)) for k, v in values.items()])
        future = self._client(node, 'set').call_async(request)
        assert self.spin_until(future.done, WAIT_S)
        return [future.result().result]

    def get(self, node, *names):
        future = self._client(node, 'get').call_async(GetParameters.Request(names=list(names)))
        assert self.spin_until(future.done, WAIT_S)
        return dict(zip(names, (_python(v) for v in future.result().values)))

    def monitor_status(self, since, level, text='', timeout=WAIT_S):
        """Return the first monitor diagnostic after ``since`` (a count) with this level, text."""
        found = []

        def seen():
            found[:] = [d for d in self.diagnostics['moor_monitor: stability'][since:]
                        if d[1] == level and text in d[2]]
            return bool(found)

        assert self.spin_until(seen, timeout), (
            level, text, self.diagnostics['moor_monitor: stability'][since:][-3:])
        return found[0]

    def close(self):
        teardown(self.context, self.executor, [self.node], 'the test listener')


@pytest.fixture
def listener():
    with closing(Listener()) as lis:
        yield lis


def _bad_scenario_files(folder: Path) -> dict:
    good = (SCENARIOS / 'paper-g2.yaml').read_text()
    files = {'malformed': 'name: x\nwater: {density: 1025\n',
             'pytag': f'!!python/object/apply:os.system ["touch {folder / "PWNED"}"]\n',
             'nodepth': good.replace('  depth: 750.0', '  # depth removed'),
             'wrongtype': good.replace('  depth: 750.0', '  depth: deep')}
    paths = {}
    for name, text in files.items():
        paths[name] = folder / f'{name}.yaml'
        paths[name].write_text(text)
    paths['binary'] = folder / 'binary.yaml'
    paths['binary'].write_bytes(b'\xff\xfe not text')
    paths['missing'] = folder / 'missing.yaml'
    return {k: str(v) for k, v in paths.items()}


def _bad_scenarios(files):
    """(value, text the refusal names) for a ``scenario`` parameter."""
    return [('paper-g9', "unknown scenario 'paper-g9'"),
            (files['missing'], 'No such file'), (files['malformed'], 'malformed YAML'),
            (files['pytag'], 'safe loader'), (files['nodepth'], 'water.depth'),
            (files['wrongtype'], "water.depth = 'deep'"), (files['binary'], 'not UTF-8')]


def _margins_hold(listener, expected, count=4):
    seen = len(listener.margins)
    assert listener.spin_until(lambda: len(listener.margins) >= seen + count, WAIT_S)
    for m in listener.margins[seen:]:
        assert m == pytest.approx(expected, rel=1e-4)


def test_bad_live_parameters_are_refused_and_change_nothing(listener, tmp_path):
    files = _bad_scenario_files(tmp_path)
    _, g2 = _equilibrium('paper-g2')
    _, slow = _equilibrium('paper-g2', current_speed=0.5)
    sim = node_process('moor_ros.ros.simulator_node', '-p', 'scenario:=paper-g2',
                       '-p', 'time_scale:=5.0')
    mon = node_process('moor_ros.ros.monitor_node', '-p', 'update_rate:=4.0')
    try:
        assert listener.spin_until(lambda: len(listener.margins) >= 2, START_S)
        _margins_hold(listener, g2.stability.margin, 2)
        names = ('scenario', 'current_speed', 'current_direction', 'buoy_diameter',
                 'suspended_length', 'water_depth', 'time_scale', 'max_steps_per_tick')
        before = listener.get('moor_simulator', *names)
        n_scenarios, n_states = len(listener.scenarios), len(listener.states)
        simulator_bad = [
            ({'current_speed': -1.0}, ''), ({'current_speed': math.nan}, ''),
            ({'current_speed': 20.0}, 'out of range'), ({'current_speed': 'fast'}, ''),
            ({'buoy_diameter': 0.0}, 'out of range'), ({'buoy_diameter': -1.0}, ''),
            ({'suspended_length': 1600.0}, 'the line length 1500 m'),
            ({'suspended_length': 300.0}, 'cannot integrate from the present state'),
            ({'water_depth': 3000.0}, 'cannot reach the seabed'),
            ({'water_depth': 5.0}, 'out of range'), ({'current_direction': 1000.0}, ''),
            ({'time_scale': 0.0}, ''), ({'max_steps_per_tick': 0}, 'out of range'),
            ({'perturbation': ['vessel.y=1']}, 'read-only'),
            ({'current_speed': 0.5, 'water_depth': 3000.0}, 'cannot reach the seabed'),
        ] + [({'scenario': value}, text) for value, text in _bad_scenarios(files)]
        for values, text in simulator_bad:
            results = listener.set_parameters('moor_simulator', **values)
            assert not any(r.successful for r in results), values
            reasons = ' '.join(r.reason for r in results)
            assert reasons and text in reasons, (values, reasons)
        assert listener.get('moor_simulator', *names) == before
        _margins_hold(listener, g2.stability.margin)
        assert set(listener.regions[-4:]) == {g2.stability.region}
        assert len(listener.scenarios) == n_scenarios  # never re-published
        assert len(listener.states) > n_states and all(ok for _, ok in listener.states)

        mon_names = ('scenario', 'update_rate', 'warn_margin', 'stale_timeout')
        mon_before = listener.get('moor_monitor', *mon_names)
        monitor_bad = [
            ({'update_rate': 0.0}, 'out of range'), ({'update_rate': math.nan}, ''),
            ({'update_rate': 1000.0}, 'out of range'), ({'warn_margin': -1.0}, ''),
            ({'stale_timeout': 0.0}, 'out of range'), ({'scenario': 5}, ''),
        ] + [({'scenario': value}, text) for value, text in _bad_scenarios(files)]
        for values, text in monitor_bad:
            results = listener.set_parameters('moor_monitor', **values)
            assert not any(r.successful for r in results), values
            reasons = ' '.join(r.reason for r in results)
            assert reasons and text in reasons, (values, reasons)
        assert listener.get('moor_monitor', *mon_names) == mon_before
        _margins_hold(listener, g2.stability.margin)
        assert not (tmp_path / 'PWNED').exists()

        # good live changes take effect: a scenario file (current 0.5 m/s), then back to
        # following /moor/scenario
        own = tmp_path / 'slow.yaml'
        raw = scenario.load_raw('paper-g2')
        raw['current']['speed'] = 0.5
        own.write_text(yaml.safe_dump(raw))
        assert all(r.successful
                   for r in listener.set_parameters('moor_monitor', scenario=str(own)))
        assert listener.spin_until(lambda: listener.margins and listener.margins[-1] ==
                                   pytest.approx(slow.stability.margin, rel=1e-4), WAIT_S)
        assert all(r.successful for r in listener.set_parameters('moor_monitor', scenario=''))
        assert listener.spin_until(lambda: listener.margins[-1] == pytest.approx(
            g2.stability.margin, rel=1e-4), WAIT_S)
        assert sim.poll() is None and mon.poll() is None
    finally:
        stop(sim)
        stop(mon)


def test_monitor_reports_bad_input_as_unknown_error_and_recovers(listener):
    ms, g2 = _equilibrium('paper-g2')
    good = convert.state_message(ms, g2.state)
    good_scenario = convert.scenario_message(ms.scenario).data
    nan_state = convert.state_message(ms, g2.state)
    nan_state.data[4] = math.nan
    short = convert.state_message(ms, g2.state)
    short.data = list(short.data[:-1])
    short.layout.dim = []
    far = g2.state.copy()
    far[3] += 2000.0  # 2 km off: every line would have to stretch
    raw = scenario.load_raw('paper-g2')
    raw['vessel']['external_load']['sway'] = 1e9  # 1 GN: no equilibrium exists
    hopeless = system.MooringSystem(scenario.parse(raw))
    hopeless_state = convert.state_message(hopeless, equilibrium.default_start(hopeless))
    mon = node_process('moor_ros.ros.monitor_node', '-p', 'update_rate:=5.0',
                       '-p', 'stale_timeout:=1.0')
    try:
        log = listener.diagnostics['moor_monitor: stability']
        listener.publish_scenario(good_scenario)
        listener.feed = good
        listener.monitor_status(0, 'OK', timeout=START_S)
        steps = [
            (nan_state, None, 'state has non-finite entries'),
            (short, None, 'entries'),
            (convert.state_message(ms, far), None, 'no equilibrium near the state'),
            (hopeless_state, yaml.safe_dump(raw), 'no equilibrium near the state'),
            (good, 'water: {density: [1025\n', 'rejected'),
            (good, '!!python/object/apply:os.system ["true"]\n', 'rejected'),
        ]
        for state, text, reason in steps:
            since = len(log)
            if text is not None:
                listener.publish_scenario(text)
            listener.feed = state
            _, level, message, values = listener.monitor_status(since, 'ERROR', reason)
            assert values['region'] == 'unknown'
            assert listener.spin_until(lambda: listener.regions[-1] == 'unknown', WAIT_S)
            # the analysis stays bounded: updates keep coming at about the update rate
            since = len(log)
            started = time.monotonic()
            assert listener.spin_until(lambda: len(log) >= since + 5, WAIT_S)
            assert time.monotonic() - started < 5 * (0.2 + 0.25) + 1.0
            if 'near the state' in reason:
                assert 'no line solution' in message or 'Newton' in message, message
            # good input again: back to OK
            since = len(log)
            listener.publish_scenario(good_scenario)
            listener.feed = good
            _, _, _, values = listener.monitor_status(since, 'OK')
            assert float(values['margin']) == pytest.approx(g2.stability.margin, rel=1e-4)
            assert mon.poll() is None
    finally:
        listener.feed = None
        stop(mon)


def test_simulator_stops_rather_than_publish_a_bad_state_and_resumes(listener):
    sim = node_process('moor_ros.ros.simulator_node', '-p', 'scenario:=paper-g2',
                       '-p', 'time_scale:=20.0', '-p', 'marker_rate:=0.0')
    try:
        log = listener.diagnostics['moor_simulator: integration']
        assert listener.spin_until(lambda: len(listener.states) >= 5, START_S)
        # a 10 m/s beam current is within the parameter ranges, but no chain holds the hull
        # in it: the lines go taut about 40 simulated seconds later
        results = listener.set_parameters('moor_simulator', current_speed=10.0,
                                          current_direction=90.0)
        assert all(r.successful for r in results)
        assert listener.spin_until(lambda: any(d[1] == 'ERROR' for d in log), 120.0)
        first = next(k for k, d in enumerate(log) if d[1] == 'ERROR')
        assert 'line solve failed' in log[first][2] and 'taut' in log[first][2], log[first]
        assert listener.spin_until(lambda: len(log) >= first + 3, WAIT_S)
        n_states = len(listener.states)
        assert listener.spin_until(lambda: len(log) >= first + 15, WAIT_S)
        assert {d[1] for d in log[first:]} == {'ERROR'}  # it keeps saying so
        assert len(listener.states) == n_states  # and publishes no state any more
        assert all(ok for _, ok in listener.states)  # none was ever non-finite
        assert sim.poll() is None
        # a sensible current again: it continues from the last good state
        results = listener.set_parameters('moor_simulator', current_speed=1.0289,
                                          current_direction=180.0)
        assert all(r.successful for r in results), [r.reason for r in results]
        assert listener.spin_until(lambda: len(listener.states) >= n_states + 10, WAIT_S)
        assert log[-1][1] == 'OK' and all(ok for _, ok in listener.states)
    finally:
        stop(sim)


def test_monitor_survives_the_simulator_crashing_and_restarting(listener):
    _, g2 = _equilibrium('paper-g2')

    def simulator():
        return node_process('moor_ros.ros.simulator_node', '-p', 'scenario:=paper-g2',
                            '-p', 'time_scale:=5.0')

    sims = [simulator()]
    mon = node_process('moor_ros.ros.monitor_node', '-p', 'update_rate:=5.0',
                       '-p', 'stale_timeout:=1.0')
    try:
        log = listener.diagnostics['moor_monitor: stability']
        listener.monitor_status(0, 'OK', timeout=START_S)
        for _ in range(2):
            since = len(log)
            sims[-1].send_signal(signal.SIGKILL)  # a crash: no goodbye on the graph
            sims[-1].wait(timeout=WAIT_S)
            listener.monitor_status(since, 'STALE', 'no state for')
            assert listener.spin_until(lambda: listener.regions[-1] == 'unknown', WAIT_S)
            since = len(log)
            sims.append(simulator())
            _, _, _, values = listener.monitor_status(since, 'OK', timeout=START_S)
            assert float(values['margin']) == pytest.approx(g2.stability.margin, rel=1e-4)
            assert listener.spin_until(lambda: listener.regions[-1] == 'I', WAIT_S)
            assert mon.poll() is None
    finally:
        for proc in sims:
            stop(proc)
        stop(mon)

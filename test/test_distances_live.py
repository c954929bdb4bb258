# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Live distances to the stability boundary: the monitor against the offline answer.

Simulator and monitor run as separate processes on loopback DDS. The simulator's current is
ramped up by live parameter changes; every ``/moor/stability/distances`` answer of the monitor
is compared with :func:`moor_ros.model.catastrophe.distances.distances` computed offline at the
same current, and the margin keeps its rate while the distances are being computed.
"""

import math

from diagnostic_msgs.msg import DiagnosticStatus
from graph_helpers import closing, Listener, node_process, processes
from moor_ros.model.catastrophe.distances import distances
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.scenario import load
from moor_ros.model.system import MooringSystem
from moor_ros.ros import convert
from moor_ros.ros.convert import KIND_CODES
import pytest

pytestmark = [pytest.mark.timeout(600), pytest.mark.xdist_group('ros_realtime')]  # conftest.py

UPDATE_HZ = 4.0
RAMP = (1.0289, 1.10, 1.18)  # [m/s] the scenario's current, then two live steps
WARN_SPEED = 0.15  # [m/s] distance_warn.current_speed: crossed at the last step (1.2979 - 1.18)
PARAMETERS = ('current_speed', 'current_direction')
AGREEMENT = 0.02  # [-] relative agreement of live and offline distances (the 2 %)


@pytest.fixture
def listener():
    with closing(Listener()) as lis:
        yield lis


def _offline(speed):
    system = MooringSystem(load('paper-g1', {'current_speed': speed}))
    eq = find_equilibrium(system)
    assert eq.converged
    return {(d.parameter, d.direction): d for d in distances(system, eq, PARAMETERS)}


def _status(diag_msg):
    status = diag_msg.status[0]
    return status.level, status.message, {kv.key: kv.value for kv in status.values}


def _answer_at(listener, speed, after):
    """Return the first distances answer received after ``after`` computed at current ``speed``."""
    for when, msg in listener.distances:
        values = convert.labelled_values(msg)
        if when > after and values['current_speed.present'] == pytest.approx(speed, abs=1e-9):
            return when, values
    return None


def test_live_distances_follow_a_current_ramp_and_the_margin_keeps_its_rate(listener):
    sim = node_process('moor_ros.ros.simulator_node', '-p', 'scenario:=paper-g1',
                       '-p', 'time_scale:=5.0')
    mon = node_process('moor_ros.ros.monitor_node', '-p', f'update_rate:={UPDATE_HZ}',
                       '-p', 'distance_rate:=1.0',
                       '-p', f'distance_warn.current_speed:={WARN_SPEED}')
    answers = []
    with processes(sim, mon):
        after = 0.0
        for k, speed in enumerate(RAMP):
            if k:
                result = listener.set_double('current_speed', speed)
                assert result.successful, result.reason
            assert listener.spin_until(lambda: _answer_at(listener, speed, after), 180.0), \
                f'no distances at current {speed} m/s'
            after, values = _answer_at(listener, speed, after)
            answers.append((speed, values))
        # one more answer at the last speed, to measure the margin rate over whole computations
        first = after
        assert listener.spin_until(lambda: _answer_at(listener, RAMP[-1], first), 180.0)
        last, _ = _answer_at(listener, RAMP[-1], first)
        assert sim.poll() is None and mon.poll() is None
    # the margin's rate over the whole span in which distances were being computed
    times = [t for t in listener.margin_times if first <= t <= last]
    rate = (len(times) - 1) / (times[-1] - times[0])
    assert rate >= 0.9 * UPDATE_HZ, f'margin at {rate:.2f} Hz while computing distances'
    elapsed = [v['computation_time_s'] for _, v in answers]
    print(f'margin {rate:.2f} Hz (update_rate {UPDATE_HZ:g}) while distances took '
          f'{min(elapsed):.2f}-{max(elapsed):.2f} s each')
    for speed, values in answers:
        reference = _offline(speed)
        for (name, direction), d in reference.items():
            head = f'{name}.{direction}'
            assert values[f'{head}.kind'] == KIND_CODES[d.kind], (speed, head)
            if d.critical_value is None:
                assert math.isnan(values[f'{head}.critical_value']), (speed, head)
                continue
            assert values[f'{head}.critical_value'] == pytest.approx(
                d.critical_value, rel=AGREEMENT), (speed, head)
            assert values[f'{head}.delta'] == pytest.approx(d.delta, rel=AGREEMENT), \
                (speed, head)
        up = reference[('current_speed', 'increase')]
        assert up.kind == 'static' and up.critical_value == pytest.approx(1.2979, abs=2e-3)
    # WARN once the current is within WARN_SPEED of the critical speed, OK before
    levels = {}
    for _, msg in listener.diagnostics:
        level, message, values = _status(msg)
        if 'distance.current_speed.increase' in values and values['region'] == 'I':
            levels.setdefault(level, []).append(message)
    assert DiagnosticStatus.OK in levels and DiagnosticStatus.WARN in levels, levels.keys()
    assert all('near the stability boundary: current_speed increase' in m
               for m in levels[DiagnosticStatus.WARN])


def test_monitor_refuses_distance_settings_that_do_not_fit(tmp_path):
    """distance_rate above update_rate, or an unknown parameter: one line, exit 2."""
    for args, reason in ((['-p', 'update_rate:=1.0', '-p', 'distance_rate:=2.0'],
                          'distance_rate = 2 Hz: must be at most update_rate = 1 Hz'),
                         (['-p', "distance_parameters:=['wind']"],
                          "parameter 'wind': must be one of")):
        log = tmp_path / 'monitor.log'
        with open(log, 'w') as out, processes(
                node_process('moor_ros.ros.monitor_node', *args, log=out)) as (proc,):
            assert proc.wait(timeout=60) == 2  # processes() stops it if it did not exit
        text = log.read_text()
        assert reason in text and 'Traceback' not in text, text

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Failures in sequence and the operator's reset, live: simulator and monitor on loopback DDS.

paper-g2 in field mode (``sensors_only``, default sensor noise, load cells): line1.buoy1 is
lost, the monitor identifies it, takes the damaged mooring as its reference once the vessel has
settled and learns it (``intact`` on the reference ``line1.buoy1 lost``); then line3 fails and
is identified as ``line3 failed, line1.buoy1 lost``, with both verdicts in the status's
history. ``~/reset_integrity`` then restarts learning from the nominal scenario: the monitor
returns ``intact`` on the reference ``intact`` (the simulated vessel stays damaged: this is the
false-alarm case).

CPU is bounded by the simulator's sample rate (0.5 Hz of sensor time). The simulator is paced
by the monitor, in sensor time: it may run at most a lead (``end_time``) ahead of the newest
integrity status, whose stamp is the sensor time of the monitor's newest odometry. Free running
at a fixed time scale, a monitor slowed down by a busy machine fell behind in sensor time: its
odometry queue (10 deep) overflowed and its updates came hundreds of sensor seconds apart, so
that a buoy loss was found late and reported as a shift no condition explains (the test failed
about one run in four). Paced, the monitor sees every sample and an update at least every
lead, whatever the load; a busy machine makes the test slower, not different. Every wait is
bounded in wall time and in sensor time; every process is stopped at the end, whatever
happened.
"""

import bisect
import math
import time

from diagnostic_msgs.msg import DiagnosticStatus
from graph_helpers import closing, Listener, node_process, processes
from moor_ros.model.integrity.conditions import Condition
from moor_ros.ros import convert, topics
import pytest
from rcl_interfaces.msg import ParameterType, ParameterValue
from std_msgs.msg import String
from std_srvs.srv import Trigger

NS = topics.NAMESPACE
BUOY = Condition.from_spec('line1.buoy1')
BOTH = Condition.from_spec('line3').union(BUOY)
INTEGRITY = 'moor_monitor: integrity'
IDENTIFY_LEAD = 12.0  # [s] of sensor time the simulator may run ahead while identifying: at
# most 6 samples (0.5 Hz) between two updates, as at a time scale of 25 with 2 updates a second
WAIT_LEAD = 20.0  # [s] ... otherwise: 10 samples, what the monitor's odometry queue holds
TIME_SCALE = 200.0  # the simulator runs this fast up to its end_time: the monitor sets the pace
INTEGRITY_RATE = 8.0  # [Hz] of the monitor's integrity updates (and statuses): the pace

pytestmark = [pytest.mark.timeout(900), pytest.mark.xdist_group('ros_realtime')]  # conftest.py


class SequenceListener(Listener):
    """The test listener, also recording the integrity condition; the monitor's reset client."""

    def __init__(self):
        super().__init__()
        self.conditions = []  # (wall receive time, label)
        self.node.create_subscription(
            String, f'{NS}/{topics.INTEGRITY_CONDITION}',
            lambda m: self.conditions.append((time.monotonic(), m.data)), topics.LATCHED)
        self.reset = self.node.create_client(Trigger, f'{NS}/moor_monitor/reset_integrity')
        self.end = 0.0  # the simulator's end_time [s of sensor time]
        self._integrity, self._read = [], 0  # the integrity statuses of diagnostics[:_read]

    def set_names(self, name, names):
        return self.set_value(name, ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                                                   string_array_value=names))

    def statuses(self, after=0.0):
        """[(wall, level, message, values, stamp [s])] of the integrity statuses after ``after``.

        Each message is read once (the simulator's statuses come at every sample: going over
        them all at every spin once made this test process the busiest on the machine).
        """
        for when, msg in self.diagnostics[self._read:]:
            self._integrity.extend(
                (when, st.level, st.message, {kv.key: kv.value for kv in st.values},
                 convert.seconds(msg.header.stamp))
                for st in msg.status if st.name == INTEGRITY)
        self._read = len(self.diagnostics)
        return self._integrity[bisect.bisect_right(self._integrity, after,
                                                   key=lambda s: s[0]):]

    def first(self, after, state, reference=None, condition=None):
        """Return the first integrity status after ``after`` in that state, or None."""
        for s in self.statuses(after):
            v = s[3]
            if v.get('state') == state and reference in (None, v.get('reference')) and \
                    condition in (None, v.get('condition')):
                return s
        return None

    def call_reset(self):
        assert self.spin_until(self.reset.service_is_ready, 30.0)
        future = self.reset.call_async(Trigger.Request())
        assert self.spin_until(future.done, 30.0)
        return future.result()

    def sim_time(self):
        return convert.seconds(self.odom[-1].header.stamp) if self.odom else -1.0

    def monitor_time(self):
        """Return the stamp of the newest integrity status [s of sensor time], 0 before one."""
        self.statuses(math.inf)
        return self._integrity[-1][4] if self._integrity else 0.0

    def run_until(self, predicate, timeout, lead, sensor_limit=30000.0):
        """Run the simulator paced by the monitor until predicate() is true; returns it.

        The simulator's end_time is kept ``lead`` [s] ahead of the monitor's newest status
        stamp. Bounded by ``timeout`` [s of wall time] and ``sensor_limit`` [s of sensor time
        from now]. Until the monitor has any odometry (its status stamped 0: the first samples
        can go before the two nodes have matched), the simulator is let on by a lead a second.
        """
        deadline = time.monotonic() + timeout
        limit = self.end + sensor_limit
        extended = time.monotonic()
        while time.monotonic() < deadline:
            if predicate():
                return True
            stamp = self.monitor_time()
            if stamp > 0.0:
                want = stamp + lead
            else:
                want = self.end + lead if time.monotonic() - extended >= 1.0 else self.end
            want = min(want, limit)
            if want > self.end + 1e-6:
                self.end, extended = want, time.monotonic()
                assert self.set_double('end_time', self.end).successful
            self.executor.spin_once(timeout_sec=0.05)
        return bool(predicate())


@pytest.fixture
def listener():
    with closing(SequenceListener()) as lis:
        yield lis


def _said(listener, after):
    keep = ('state', 'condition', 'reference', 'history', 'signatures_current_speed')
    return '; '.join(f'{s[4]:.0f} s {s[2][:90]!r} ' + ' '.join(f'{k}={s[3].get(k)}' for k in keep)
                     for s in listener.statuses(after)[-6:])


def _timeline(listener):
    """Return the changes of state, condition and reference, in sensor time."""
    out, last = [], None
    for s in listener.statuses():
        now = tuple(s[3].get(k) for k in ('state', 'condition', 'reference'))
        if now != last:
            out.append(f'{s[4]:.0f} s {"/".join(str(v) for v in now)}: {s[2][:120]}')
            last = now
    return '\n'.join(out)


def test_a_second_failure_is_identified_live_and_a_reset_learns_intact_again(listener):
    listener.end = WAIT_LEAD
    started = time.monotonic()
    sim = node_process('moor_ros.ros.simulator_node', '-p', 'scenario:=paper-g2',
                       '-p', 'sensors_only:=true', '-p', f'time_scale:={TIME_SCALE}',
                       '-p', f'end_time:={listener.end}', '-p', 'publish_rate:=0.5',
                       '-p', 'noise.seed:=1')
    mon = node_process('moor_ros.ros.monitor_node', '-p', 'update_rate:=1.0',
                       '-p', 'distance_rate:=0.0', '-p', f'integrity_rate:={INTEGRITY_RATE}')
    with processes(sim, mon):
        # 1. intact learned on the nominal scenario
        assert listener.run_until(lambda: listener.first(0.0, 'intact', 'intact'), 240.0,
                                  WAIT_LEAD), _said(listener, 0.0)
        # 2. the buoy is lost and identified
        failed_at = listener.sim_time()
        assert listener.set_names('lost_buoys', ['line1.buoy1']).successful
        set_wall = time.monotonic()
        assert listener.run_until(lambda: listener.first(set_wall, 'identified'), 180.0,
                                  IDENTIFY_LEAD, 3000.0), _said(listener, set_wall)
        first = listener.first(set_wall, 'identified')
        assert first[3]['condition'] == BUOY.label and first[1] == DiagnosticStatus.ERROR
        # 3. once the vessel has settled, the damaged mooring is the reference, learned intact
        assert listener.run_until(lambda: listener.first(first[0], 'intact', BUOY.label),
                                  300.0, WAIT_LEAD), _said(listener, first[0])
        learned = listener.first(first[0], 'intact', BUOY.label)
        assert learned[3]['condition'] == BUOY.label
        assert learned[1] == DiagnosticStatus.ERROR  # the mooring stays damaged
        assert learned[3]['history'].startswith(f'{BUOY.label} from ')
        # 4. line3 fails and is identified, named with the damage before it
        second_at = listener.sim_time()
        assert listener.set_names('failed_lines', ['line3']).successful
        set_wall = time.monotonic()
        assert listener.run_until(lambda: listener.first(set_wall, 'identified'), 180.0,
                                  IDENTIFY_LEAD, 3000.0), _said(listener, set_wall)
        second = listener.first(set_wall, 'identified')
        # 5. the operator resets: learning from the nominal scenario, then intact
        response = listener.call_reset()
        reset_wall = time.monotonic()
        assert response.success and f'was {BOTH.label}' in response.message, response.message
        assert listener.run_until(lambda: listener.first(reset_wall, 'intact', 'intact'),
                                  300.0, WAIT_LEAD), _said(listener, reset_wall)
        back = listener.first(reset_wall, 'intact', 'intact')
        assert listener.spin_until(lambda: listener.conditions[-1][1] == 'intact', 30.0)
        assert sim.poll() is None and mon.poll() is None
    print(_timeline(listener))
    assert second[3]['condition'] == BOTH.label and second[1] == DiagnosticStatus.ERROR, second
    assert second[3]['reference'] == BUOY.label
    history = second[3]['history'].split('; ')
    assert [h.split(' from ')[0] for h in history] == [BUOY.label, BOTH.label], history
    reached = [float(h.split(' from ')[1].split(' s')[0]) for h in history]
    assert failed_at < reached[0] < failed_at + 600.0 and second_at < reached[1] < \
        second_at + 600.0, (failed_at, second_at, history)
    labels = [label for _, label in listener.conditions]
    assert BUOY.label in labels and BOTH.label in labels and labels[-1] == 'intact', labels
    assert set(labels) <= {'unknown', 'intact', BUOY.label, BOTH.label}, labels
    assert back[1] == DiagnosticStatus.OK and back[3]['history'] == 'none', back
    after = [s for s in listener.statuses(reset_wall + 1.0) if s[0] < back[0]]  # DDS latency
    assert after and all(s[3]['state'] == 'learning' and s[3]['reference'] == 'intact'
                         for s in after), _said(listener, reset_wall)
    print(f'sequence live: {BUOY.label} at {failed_at:.0f} s, identified from {reached[0]:.0f} s '
          f'(declared {first[4]:.0f} s), reference from {learned[4]:.0f} s; line3 failed at '
          f'{second_at:.0f} s, identified from {reached[1]:.0f} s (declared {second[4]:.0f} s) '
          f'as {second[3]["condition"]!r}; reset, intact from {back[4]:.0f} s')
    print('wall time [s] to: ' + ', '.join(f'{what} {when - started:.0f}' for what, when in (
        ('intact', listener.first(0.0, 'intact', 'intact')[0]), ('buoy identified', first[0]),
        ('its reference learned', learned[0]), ('line3 identified', second[0]),
        ('intact after the reset', back[0]))))

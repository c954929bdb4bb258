# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Load: the monitor under a 1 kHz state stream for 30 s, the recorder at 5,000 msg/s for 60 s.

The load comes from a separate publisher process (``test/fixtures/load_publisher.py``) on loopback
DDS. The monitor must keep its own output rate, keep its memory flat (VmRSS from
``/proc/<pid>/status`` at the start and the end of the run) and always report on the newest
state; the recorder must record every message published (published vs recorded counts, and
the sequence numbers are contiguous). Every wait is bounded; every process is stopped.
"""

import os
from pathlib import Path
import random
import signal
import struct
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_helpers import stop, teardown
from moor_ros.bag import BagReader
from moor_ros.model import equilibrium, scenario, system
from moor_ros.ros import convert, topics
from moor_ros.ros.dds import loopback_environment
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String
import yaml

HERE = Path(__file__).resolve().parent
LOAD_PUBLISHER = HERE / 'fixtures' / 'load_publisher.py'
STEP_M = 1e-3  # [m] the publisher's vessel.x step per message (see fixtures/load_publisher.py)
MONITOR_HZ, MONITOR_LOAD_HZ, MONITOR_LOAD_S = 5.0, 1000.0, 30.0
RECORDER_LOAD_HZ, RECORDER_LOAD_S = 5000.0, 60.0
WARM_UP_S = 3.0  # [s] of load before the first memory sample
MAX_RSS_GROWTH_KB = 8 * 1024  # flat: a leak of 300 bytes per state would already exceed it
MAX_LAG_S = 0.5  # [s] the state a report names was published at most this long before it
DELIVERY_S = 0.05  # [s] a message published this long before a signal has reached the recorder
MAX_KILL_LOSS_S = 1.0  # [s] the recorder flushes every 0.5 s
START_S = 60.0

pytestmark = [pytest.mark.timeout(400), pytest.mark.xdist_group('ros_load'),
              pytest.mark.exclusive]  # conftest.py: alone under xdist, at the end


class _Process:
    """A child process whose stdout lines are collected by a thread."""

    def __init__(self, cmd):
        self.lines = []
        self.proc = subprocess.Popen(cmd, env=loopback_environment(), stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, cwd=str(HERE.parent))
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self):
        for line in self.proc.stdout:
            if len(self.lines) < 200000:
                self.lines.append((time.time(), line.rstrip('\n')))

    def find(self, prefix):
        return [(t, text) for t, text in list(self.lines) if text.startswith(prefix)]

    def wait_for(self, prefix, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and self.proc.poll() is None:
            if self.find(prefix):
                return True
            time.sleep(0.05)
        return bool(self.find(prefix))

    def output(self, last=40):
        return '\n'.join(text for _, text in self.lines[-last:])

    def stop(self, sig=signal.SIGINT):
        code = stop(self.proc, sig)
        self._thread.join(timeout=5.0)
        return code


def _rss_kb(pid):
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1])
    raise AssertionError(f'no VmRSS for {pid}')


class _Diagnostics:
    """Records the monitor's diagnostics (wall receive time, values); publishes the scenario."""

    def __init__(self, scenario_text):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('moor_test_load_listener', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.reports = []
        self._lock = threading.Lock()
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diagnostics,
                                      topics.RELIABLE_10)
        pub = self.node.create_publisher(String, f'{topics.NAMESPACE}/{topics.SCENARIO}',
                                         topics.LATCHED)
        pub.publish(String(data=scenario_text))
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _on_diagnostics(self, msg):
        for status in msg.status:
            if status.name == 'moor_monitor: stability':
                with self._lock:
                    self.reports.append((time.time(), status.level, status.message,
                                         {kv.key: kv.value for kv in status.values}))

    def _spin(self):
        deadline = time.monotonic() + 300.0
        while not self._stop.is_set() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)

    def snapshot(self):
        with self._lock:
            return list(self.reports)

    def close(self):
        self._stop.set()
        self._thread.join(timeout=10.0)
        teardown(self.context, self.executor, [self.node], 'the diagnostics listener')


def test_monitor_under_a_1khz_state_stream_keeps_rate_memory_and_reports_the_newest():
    ms = system.MooringSystem(scenario.load('paper-g2'))
    eq = equilibrium.find_equilibrium(ms)
    listener = _Diagnostics(convert.scenario_message(ms.scenario).data)
    monitor = _Process([sys.executable, '-m', 'moor_ros.ros.monitor_node', '--ros-args',
                        '-p', f'update_rate:={MONITOR_HZ}', '-p', 'stale_timeout:=2.0'])
    load = None
    try:
        load = _Process([sys.executable, str(LOAD_PUBLISHER), 'state', str(MONITOR_LOAD_HZ),
                         str(MONITOR_LOAD_S)])
        assert load.wait_for('START', START_S), load.output()
        started = load.find('START')[0][0]
        rss = []
        deadline = time.monotonic() + MONITOR_LOAD_S + 60.0
        while not load.find('DONE') and time.monotonic() < deadline:
            if time.time() - started >= WARM_UP_S:
                rss.append((time.time(), _rss_kb(monitor.proc.pid)))
            time.sleep(0.5)
        assert load.find('DONE'), load.output()
        rss.append((time.time(), _rss_kb(monitor.proc.pid)))
        finished = load.find('DONE')[0][0]
        _, sent, elapsed, acked = load.find('DONE')[0][1].split()
        total = int(sent)
        # once the stream stops, every report (until it goes stale) names the last state: an
        # update that began after the last message arrived cannot name an older one
        after = (finished + 2.0 / MONITOR_HZ, finished + 1.5)
        final = []

        def final_reports():
            final[:] = [r for r in listener.snapshot() if after[0] <= r[0] <= after[1]]
            return time.time() > after[1]

        deadline = time.monotonic() + 10.0
        while not final_reports() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert monitor.proc.poll() is None, monitor.output()
    finally:
        if load is not None:
            load.stop()
        monitor.stop()
        listener.close()
    assert total == int(MONITOR_LOAD_HZ * MONITOR_LOAD_S) and acked == '1'
    assert float(elapsed) <= 1.05 * MONITOR_LOAD_S  # the publisher kept its 1 kHz pace
    # publication time of every tenth sequence number, to date what the monitor analysed
    at = np.array([[float(v) for v in text.split()[1:]] for _, text in load.find('AT ')])
    reports = [r for r in listener.snapshot() if started + WARM_UP_S <= r[0] <= finished]
    span = finished - started - WARM_UP_S
    rate = len(reports) / span
    assert all(r[1] == DiagnosticStatus.OK for r in reports), {r[2] for r in reports}
    assert rate >= 0.9 * MONITOR_HZ, rate
    seqs = np.array([round(float(r[3]['offset_from_equilibrium_m']) / STEP_M)
                     for r in reports])
    published = np.interp(seqs, at[:, 0], at[:, 1])
    lags = np.array([r[0] for r in reports]) - published
    assert np.all(np.diff(seqs) > 0)  # always a newer state
    assert lags.max() <= MAX_LAG_S, lags.max()
    assert len(final) >= 3, final
    for report in final:
        assert float(report[3]['margin']) == pytest.approx(eq.stability.margin, rel=1e-3)
        assert round(float(report[3]['offset_from_equilibrium_m']) / STEP_M) == total - 1
    growth = rss[-1][1] - rss[0][1]
    print(f'monitor under {MONITOR_LOAD_HZ:g} Hz for {MONITOR_LOAD_S:g} s: {rate:.2f} reports/s '
          f'(update_rate {MONITOR_HZ:g}), lag max {lags.max() * 1e3:.0f} ms median '
          f'{np.median(lags) * 1e3:.0f} ms, VmRSS {rss[0][1]} kB -> {rss[-1][1]} kB '
          f'({growth:+d} kB, max {max(v for _, v in rss)} kB)')
    assert growth <= MAX_RSS_GROWTH_KB


def test_recorder_at_5000_messages_per_second_for_60_s_loses_nothing(tmp_path):
    bag = tmp_path / 'load_bag'
    recorder = _Process([sys.executable, '-m', 'moor_ros.ros.recorder', '-o', str(bag),
                         '--topics', '/moor/state'])
    load = None
    try:
        assert recorder.wait_for('[INFO]', START_S), recorder.output()
        load = _Process([sys.executable, str(LOAD_PUBLISHER), 'seq', str(RECORDER_LOAD_HZ),
                         str(RECORDER_LOAD_S)])
        assert load.wait_for('DONE', START_S + RECORDER_LOAD_S + 60.0), load.output()
        _, sent, elapsed, acked = load.find('DONE')[0][1].split()
        total = int(sent)
        # everything acknowledged has reached the recorder; wait (bounded) until its
        # metadata.yaml, rewritten every second, counts all of it on disk
        deadline = time.monotonic() + 30.0
        on_disk = 0
        while time.monotonic() < deadline and on_disk < total:
            time.sleep(0.25)
            text = (bag / 'metadata.yaml').read_text()
            on_disk = yaml.safe_load(text)['rosbag2_bagfile_information']['message_count']
        code = recorder.stop(signal.SIGINT)
    finally:
        if load is not None:
            load.stop()
        recorder.stop()
    assert code == 0, recorder.output()
    assert total == int(RECORDER_LOAD_HZ * RECORDER_LOAD_S) and acked == '1'
    assert float(elapsed) <= 1.05 * RECORDER_LOAD_S  # 5,000 msg/s were really offered
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    reader = BagReader(bag)
    assert reader.indexed  # finished properly by SIGINT
    seqs = np.array([struct.unpack_from('<d', m.data, len(m.data) - 16)[0]
                     for m in reader.messages()])
    print(f'recorder at {RECORDER_LOAD_HZ:g} msg/s for {RECORDER_LOAD_S:g} s: published '
          f'{total}, recorded {meta["message_count"]} (read back {len(seqs)}), '
          f'publisher took {float(elapsed):.2f} s, bag {os.path.getsize(reader.files[0])} B')
    assert meta['message_count'] == total and len(seqs) == total
    assert np.array_equal(np.sort(seqs), np.arange(total))  # every one, once


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM, signal.SIGKILL],
                         ids=['SIGINT', 'SIGTERM', 'SIGKILL'])
def test_a_stopped_recorder_keeps_what_it_received(tmp_path, sig):
    """A recorder stopped under load keeps what it received before the signal.

    Stopped while 2,000 msg/s arrive: SIGINT/SIGTERM keep every message published before the
    signal, SIGKILL loses at most the last ``MAX_KILL_LOSS_S``.

    Messages published after the signal (or within the loopback delivery time before it,
    ``DELIVERY_S``) may be missing; none before may be.
    """
    bag = tmp_path / 'stopped_bag'
    recorder = _Process([sys.executable, '-m', 'moor_ros.ros.recorder', '-o', str(bag),
                         '--topics', '/moor/state'])
    load = None
    try:
        assert recorder.wait_for('[INFO]', START_S), recorder.output()
        load = _Process([sys.executable, str(LOAD_PUBLISHER), 'seq', '2000', '20'])
        assert load.wait_for('START', START_S), load.output()
        started = time.monotonic()
        duration = 3.0 + random.uniform(0.0, 0.5)  # at any phase of the 0.5 s flush period
        while time.monotonic() - started < duration and recorder.proc.poll() is None:
            time.sleep(0.01)  # record, then stop it mid-stream
        signalled = time.time()
        code = recorder.stop(sig)
    finally:
        if load is not None:
            load.stop()
        recorder.stop()
    reader = BagReader(bag)
    values = [struct.unpack_from('<dd', m.data, len(m.data) - 16) for m in reader.messages()]
    seqs = np.array(sorted(int(v[0]) for v in values))
    loss = signalled - max(v[1] for v in values)
    at = np.array([[float(v) for v in text.split()[1:]] for _, text in load.find('AT ')])
    assert seqs[0] == 0 and np.array_equal(seqs, np.arange(len(seqs)))  # contiguous from 0
    print(f'{signal.Signals(sig).name} at 2000 msg/s: {len(seqs)} recorded, the last '
          f'published {loss * 1e3:.1f} ms before the signal')
    if sig == signal.SIGKILL:
        assert code == -signal.SIGKILL and not reader.indexed
        assert 'stopped reading' in reader.status.describe()
        assert loss <= MAX_KILL_LOSS_S
    else:
        assert code == 0, recorder.output()
        assert reader.indexed and reader.status.complete
        before = at[at[:, 1] <= signalled - DELIVERY_S, 0]  # sequence numbers surely delivered
        assert seqs[-1] >= before.max(), (seqs[-1], before.max())

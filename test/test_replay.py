# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""moor_replay: republishing, /clock, truncated and missing bags.

Every message republished, /clock from the recorded time.

Bags are synthesised with BagWriter (deterministic content and counts); the replay runs as a
separate process while a subscriber in the test counts per topic. Every wait is bounded.
"""

import shutil
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from graph_helpers import teardown
from mcap.records import Channel, Message
from moor_ros.bag import BagReader, BagWriter, read_mcap_records
from moor_ros.ros import topics
from moor_ros.ros.dds import loopback_environment
from moor_ros.ros.replay import replay_bag
from nav_msgs.msg import Odometry
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, String

T0 = 1_750_000_000_000_000_000
STATE_HZ = 100
DURATION_S = 3
REPLAY_TIMEOUT_S = 60.0
DELIVERY_TIMEOUT_S = 15.0
TYPES = {
    '/moor/state': Float64MultiArray,
    '/moor/vessel/odom': Odometry,
    '/diagnostics': DiagnosticArray,
    '/moor/scenario': String,
    '/moor/stability/region': String,
}
LATCHED_TOPICS = ('/moor/scenario', '/moor/stability/region')

pytestmark = pytest.mark.timeout(120)


def _write_bag(path):
    """Write a 3 s bag: state at 100 Hz, odom at 10 Hz, diagnostics at 1 Hz, two latched topics."""
    expected = dict.fromkeys(TYPES, 0)
    last = T0
    with BagWriter(path, chunk_size=4096) as writer:
        for name, cls in TYPES.items():
            qos = topics.LATCHED if name in LATCHED_TOPICS else topics.RELIABLE_10
            writer.add_topic(name, f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}',
                             [qos])
        writer.write('/moor/scenario', serialize_message(String(data='scenario: test')), T0)
        writer.write('/moor/stability/region', serialize_message(String(data='I')), T0 + 1)
        expected['/moor/scenario'] = expected['/moor/stability/region'] = 1
        for i in range(DURATION_S * STATE_HZ):
            stamp = T0 + 10 + i * (1_000_000_000 // STATE_HZ)
            writer.write('/moor/state', serialize_message(
                Float64MultiArray(data=[float(i), 0.5 * i])), stamp)
            expected['/moor/state'] += 1
            last = max(last, stamp)
            if i % 10 == 0:
                odom = Odometry()
                odom.pose.pose.position.x = float(i)
                writer.write('/moor/vessel/odom', serialize_message(odom), stamp + 1)
                expected['/moor/vessel/odom'] += 1
                last = max(last, stamp + 1)
            if i % STATE_HZ == 0:
                diag = DiagnosticArray(status=[DiagnosticStatus(
                    name='monitor', values=[KeyValue(key='seq', value=str(i))])])
                writer.write('/diagnostics', serialize_message(diag), stamp + 2)
                expected['/diagnostics'] += 1
                last = max(last, stamp + 2)
    return expected, last


@pytest.fixture
def bag(tmp_path):
    path = tmp_path / 'replay_bag'
    expected, last = _write_bag(path)
    return path, expected, last


class _Counter:
    """Subscribes to the bag's topics and /clock in its own context; spins in a thread."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('moor_test_replay_counter', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.counts = dict.fromkeys(list(TYPES) + ['/clock'], 0)
        self.state_seq = []
        self.last_clock = None
        self._lock = threading.Lock()
        keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                              reliability=ReliabilityPolicy.RELIABLE)
        for name, cls in TYPES.items():
            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL) \
                if name in LATCHED_TOPICS else keep_all
            self.node.create_subscription(cls, name, self._callback(name), qos)
        self.node.create_subscription(Clock, '/clock', self._callback('/clock'), keep_all)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _callback(self, name):
        def callback(msg):
            with self._lock:
                self.counts[name] += 1
                if name == '/moor/state':
                    self.state_seq.append(int(msg.data[0]))
                elif name == '/clock':
                    self.last_clock = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
        return callback

    def _spin(self):
        deadline = time.monotonic() + 4 * REPLAY_TIMEOUT_S
        while not self._stop.is_set() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)

    def snapshot(self):
        with self._lock:
            return dict(self.counts)

    def wait_for(self, expected, timeout=DELIVERY_TIMEOUT_S):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            counts = self.snapshot()
            if all(counts[name] >= n for name, n in expected.items()):
                return counts
            time.sleep(0.05)
        return self.snapshot()

    def close(self):
        self._stop.set()
        self._thread.join(timeout=10.0)
        teardown(self.context, self.executor, [self.node], 'the counting node')


def _replay(bag_path, *args):
    cmd = [sys.executable, '-m', 'moor_ros.ros.replay', str(bag_path), *args]
    return subprocess.run(cmd, env=loopback_environment(), capture_output=True, text=True,
                          timeout=REPLAY_TIMEOUT_S)


@pytest.mark.parametrize('rate', ['0', '10'])
def test_every_message_republished_with_clock(bag, rate):
    path, expected, last = bag
    counter = _Counter()
    try:
        started = time.monotonic()
        done = _replay(path, '--rate', rate, '--wait-for-subscribers')
        elapsed = time.monotonic() - started
        assert done.returncode == 0, done.stderr
        counts = counter.wait_for(expected)
    finally:
        counter.close()
    assert {name: counts[name] for name in TYPES} == expected, done.stderr
    assert counter.state_seq == list(range(expected['/moor/state']))  # in order, no loss
    assert counts['/clock'] >= 1
    assert counter.last_clock == last  # /clock carries the recorded time
    if rate == '10':
        # 3 s of recording at 10x: at least 0.3 s of pacing (generous upper bound for CI).
        assert elapsed >= DURATION_S / 10.0
    assert 'Replayed' in done.stderr and 'Traceback' not in done.stderr


def test_truncated_bag_plays_readable_part(bag, tmp_path):
    path, expected, _ = bag
    cut = tmp_path / 'cut_bag'
    cut.mkdir()
    shutil.copy(path / 'metadata.yaml', cut / 'metadata.yaml')
    data = (path / f'{path.name}_0.mcap').read_bytes()
    (cut / f'{path.name}_0.mcap').write_bytes(data[:int(len(data) * 0.6)])
    # What a streaming reader can read from the cut file is what must be replayed.
    records, error = read_mcap_records(cut / f'{path.name}_0.mcap')
    assert error is not None
    names = {r.id: r.topic for r in records if isinstance(r, Channel)}
    readable = {}
    for r in records:
        if isinstance(r, Message):
            readable[names[r.channel_id]] = readable.get(names[r.channel_id], 0) + 1
    assert 0 < readable['/moor/state'] < expected['/moor/state']
    counter = _Counter()
    try:
        done = _replay(cut, '--rate', '0', '--wait-for-subscribers')
        counts = counter.wait_for(readable)
        time.sleep(0.3)  # nothing more may arrive
        counts = counter.snapshot()
    finally:
        counter.close()
    assert done.returncode == 0, done.stderr
    assert {name: n for name, n in counts.items() if name in readable} == readable
    assert all(counts[name] == 0 for name in TYPES if name not in readable)
    lines = [line for line in done.stderr.splitlines() if 'stopped reading' in line]
    assert len(lines) == 1 and f'{path.name}_0.mcap at byte' in lines[0], done.stderr
    assert 'Traceback' not in done.stderr


def test_missing_bag_exits_2_with_one_line(tmp_path):
    done = _replay(tmp_path / 'no_such_bag')
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert 'does not exist' in done.stderr and 'Traceback' not in done.stderr


def test_corrupt_bags_exit_2_with_one_line(tmp_path, bag):
    bad_yaml = tmp_path / 'bad_yaml'
    bad_yaml.mkdir()
    (bad_yaml / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed\n')
    garbage = tmp_path / 'garbage'
    shutil.copytree(bag[0], garbage)
    (garbage / f'{bag[0].name}_0.mcap').write_bytes(b'this is not an mcap file' * 10)
    missing_file = tmp_path / 'missing_file'
    shutil.copytree(bag[0], missing_file)
    (missing_file / f'{bag[0].name}_0.mcap').unlink()
    empty = tmp_path / 'empty'
    empty.mkdir()
    for path in (bad_yaml, garbage, missing_file, empty):
        done = _replay(path)
        assert done.returncode == 2, (path, done.stderr)
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert done.stderr.startswith('moor_replay: error: ')
        assert 'Traceback' not in done.stderr
    done = _replay(bag[0], '--rate', '-1')
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1


def test_replay_bag_function_counts_and_loops(bag):
    path, expected, _ = bag
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('moor_test_replayer', context=context)
    try:
        result = replay_bag(node, path, rate=0, loops=2, clock=True)
        assert result.complete and result.loops == 2 and not result.interrupted
        assert result.counts == {name: 2 * n for name, n in expected.items()}
        assert result.clock_messages >= 2
        result = replay_bag(node, BagReader(path), rate=0, topics=['/moor/*'], clock=False)
        assert result.counts == {'/moor/state': expected['/moor/state'],
                                 '/moor/scenario': 1}
        assert result.clock_messages == 0
        calls = []
        result = replay_bag(node, path, rate=1.0, stop=lambda: calls.append(1) or len(calls) > 5)
        assert result.interrupted and result.message_count < sum(expected.values())
    finally:
        teardown(context, None, [node], 'the replaying node')

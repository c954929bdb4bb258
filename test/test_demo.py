# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor demo --duration 600`: a complete bag, read by two readers; `moor report`; replay."""

import json
import os
from pathlib import Path
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, Vector3Stamped
from graph_helpers import teardown
from moor_ros.model import equilibrium, scenario, system
from moor_ros.ros.dds import loopback_environment
from nav_msgs.msg import Odometry
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, Float64MultiArray, String
from visualization_msgs.msg import MarkerArray

TOPICS = {
    '/moor/vessel/odom': Odometry, '/moor/buoys': PoseArray, '/moor/state': Float64MultiArray,
    '/moor/lines/tension': Float64MultiArray, '/moor/markers': MarkerArray,
    '/moor/current': Vector3Stamped, '/moor/wind': Vector3Stamped, '/moor/scenario': String,
    '/moor/stability/margin': Float64, '/moor/stability/region': String,
    '/moor/stability/eigenvalues': Float64MultiArray,
    '/moor/stability/distances': Float64MultiArray, '/diagnostics': DiagnosticArray,
    '/clock': Clock, '/moor/integrity/condition': String,
    '/moor/integrity/conditions': Float64MultiArray, '/moor/lines/utilisation': Float64MultiArray,
    '/moor/estimate/markers': MarkerArray,
}
LATCHED = ('/moor/scenario', '/moor/stability/region')
MOOR = [sys.executable, '-m', 'moor_ros.cli']

pytestmark = [pytest.mark.timeout(900), pytest.mark.xdist_group('demo')]  # conftest.py


def _env():
    return dict(loopback_environment(), PYTHONPATH=str(Path(__file__).parents[1]))


@pytest.fixture(scope='module')
def demo(tmp_path_factory):
    folder = tmp_path_factory.mktemp('demo')
    started = time.monotonic()
    proc = subprocess.run(MOOR + ['demo', '--duration', '600', '--output',
                                  str(folder / 'run'), '--json'],
                          capture_output=True, text=True, timeout=600, env=_env())
    assert proc.returncode == 0, proc.stderr[-2000:]
    doc = json.loads(proc.stdout)
    doc['test_wall_s'] = time.monotonic() - started
    return folder / 'run', doc


def _metadata_counts(bag):
    import yaml
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    return {t['topic_metadata']['name']: t['message_count']
            for t in meta['topics_with_message_count']}, meta


def test_demo_bag_has_every_topic_and_both_readers_agree(demo):
    bag, doc = demo
    assert sorted(p.name for p in bag.iterdir() if p.suffix in ('.mcap', '.yaml')) == \
        ['metadata.yaml', 'run_0.mcap']
    from mcap_ros2.reader import read_ros2_messages
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_typestore, Stores

    via_mcap = {}
    for item in read_ros2_messages(str(bag / 'run_0.mcap')):
        assert item.ros_msg is not None  # decoded
        via_mcap[item.channel.topic] = via_mcap.get(item.channel.topic, 0) + 1
    store = get_typestore(Stores.ROS2_JAZZY)
    via_rosbags = {}
    with Reader(bag) as reader:
        for conn, _, raw in reader.messages():
            store.deserialize_cdr(raw, conn.msgtype)  # decodes completely
            via_rosbags[conn.topic] = via_rosbags.get(conn.topic, 0) + 1
    counts, meta = _metadata_counts(bag)
    # with a full state the identification does not run: its array stays empty (a channel
    # without messages, which the readers do not list)
    assert counts['/moor/integrity/conditions'] == 0
    assert via_mcap == via_rosbags == {t: n for t, n in counts.items() if n}
    assert set(counts) == set(TOPICS)
    assert meta['version'] == 8 and meta['storage_identifier'] == 'mcap'
    assert sum(counts.values()) == meta['message_count']
    # 600 s at 10 Hz of simulated time: every sample recorded, none lost
    for topic in ('/clock', '/moor/state', '/moor/vessel/odom', '/moor/buoys'):
        assert counts[topic] == 6001
    assert counts['/moor/scenario'] == 1
    assert doc['messages'] == {t: n for t, n in counts.items() if n}


def test_demo_summary_matches_the_model(demo):
    _, doc = demo
    ms = system.MooringSystem(scenario.load('paper-g2'))
    eq = equilibrium.find_equilibrium(ms)
    assert doc['regions_seen'].keys() <= {'I', 'unknown'} and doc['final_region'] == 'I'
    assert doc['final_margin'] == pytest.approx(eq.stability.margin, rel=1e-4)
    assert doc['simulated_s'] == pytest.approx(600.0, abs=0.01)
    y0, y1 = doc['vessel']['y_range']
    assert y1 == pytest.approx(eq.state[4] + 5.0, abs=1e-6)  # started 5 m to the side
    assert set(doc['lines']) == {'line1', 'line2', 'line3', 'line4'}


def test_report_writes_plots_and_summary(demo, tmp_path):
    bag, _ = demo
    out = tmp_path / 'report'
    proc = subprocess.run(MOOR + ['report', str(bag), '--output', str(out), '--json'],
                          capture_output=True, text=True, timeout=300, env=_env())
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    names = sorted(Path(p).name for p in doc['plots'])
    assert names == ['buoy_depths.png', 'heading.png', 'line_tensions.png',
                     'margin_region.png', 'vessel_track.png']
    for p in doc['plots']:
        assert Path(p).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and Path(p).stat().st_size > 5000
    text = (out / 'summary.txt').read_text()
    assert 'regions seen' in text
    # paper-g2 has no region change within the ranges of current speed and direction
    for name in ('current_speed.increase', 'current_speed.decrease',
                 'current_direction.increase', 'current_direction.decrease'):
        d = doc['distances'][name]
        assert d['answers'] >= 1 and d['found'] == 0 and d['min_distance'] is None, (name, d)
    assert 'distance to a region change, current_speed increase: none within the range' in text


class _Counter:
    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('moor_test_demo_counter', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.counts = dict.fromkeys(TOPICS, 0)
        self.lock = threading.Lock()
        keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                              reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        for name, cls in TOPICS.items():
            self.node.create_subscription(cls, name, self._count(name),
                                          latched if name in LATCHED else keep_all)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _count(self, name):
        def callback(_msg):
            with self.lock:
                self.counts[name] += 1
        return callback

    def _spin(self):
        deadline = time.monotonic() + 600.0
        while not self.stop.is_set() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)

    def wait_for(self, expected, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if all(self.counts[k] >= v for k, v in expected.items()):
                    break
            time.sleep(0.1)
        with self.lock:
            return dict(self.counts)

    def close(self):
        self.stop.set()
        self.thread.join(timeout=10.0)
        # Fast DDS once hung for good in destroying a publisher here: bounded, a hang warns
        teardown(self.context, self.executor, [self.node], 'the counting node')


def test_replay_republishes_every_message(demo):
    bag, _ = demo
    expected, _ = _metadata_counts(bag)
    counter = _Counter()
    try:
        proc = subprocess.run([sys.executable, '-m', 'moor_ros.ros.replay', str(bag), '--fast',
                               '--wait-for-subscribers', '--no-clock'],
                              capture_output=True, text=True, timeout=300,
                              env=dict(os.environ, **loopback_environment()))
        assert proc.returncode == 0, proc.stderr[-2000:]
        counts = counter.wait_for(expected, 30.0)
    finally:
        counter.close()
    assert counts == expected

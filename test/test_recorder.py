# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""MCAP recorder: bag layout, readers (rosbags, mcap-ros2), signals, SIGKILL loss, in-process.

The recorder runs as a separate process (``python -m moor_ros.ros.recorder``) against a
publisher process (``test/fixtures/publisher.py``) that numbers its messages, so that losses can be
counted. Every process is stopped by the test; every wait is bounded.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time
import warnings

from graph_helpers import teardown
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from moor_ros.bag import (BagError, BagReader, BagWriter, find_interface_file,
                          message_definition, qos_profiles_from_yaml, read_mcap_records,
                          SEPARATOR, topic_matches)
from moor_ros.ros import topics
from moor_ros.ros.dds import loopback_environment
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import get_types_from_msg, get_typestore, Stores
import yaml

with warnings.catch_warnings():
    # mcap_ros2.reader warns about itself on import; read_ros2_messages is what we test.
    warnings.simplefilter('ignore', DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages

HERE = Path(__file__).resolve().parent
PUBLISHER = HERE / 'fixtures' / 'publisher.py'
STATE_HZ = 200.0
PUBLISHER_LIFETIME_S = 60.0
START_TIMEOUT_S = 25.0
STOP_TIMEOUT_S = 20.0
RECORD_S = 2.5
MAX_KILL_LOSS_S = 1.5
EXPECTED_TOPICS = {
    '/moor/state': 'std_msgs/msg/Float64MultiArray',
    '/moor/vessel/odom': 'nav_msgs/msg/Odometry',
    '/moor/scenario': 'std_msgs/msg/String',
    '/moor/stability/region': 'std_msgs/msg/String',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}

pytestmark = [pytest.mark.timeout(120), pytest.mark.xdist_group('ros_realtime')]  # conftest.py


class _Process:
    """A child process whose combined output is collected by a thread."""

    def __init__(self, cmd):
        self.lines = []
        self.proc = subprocess.Popen(cmd, env=loopback_environment(), stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, cwd=str(HERE.parent))
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self):
        for line in self.proc.stdout:
            if len(self.lines) < 100000:
                self.lines.append(line.rstrip('\n'))

    def output(self):
        return '\n'.join(self.lines)

    def wait_for(self, predicate, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate(self.lines):
                return True
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        return predicate(self.lines)

    def stop(self, sig=signal.SIGINT, timeout=STOP_TIMEOUT_S):
        """Signal the process (by PID), wait, kill if needed; return the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=timeout)
        self._thread.join(timeout=5.0)
        return self.proc.returncode


@pytest.fixture
def publisher():
    proc = _Process([sys.executable, str(PUBLISHER), str(PUBLISHER_LIFETIME_S), str(STATE_HZ)])
    try:
        assert proc.wait_for(lambda lines: 'READY' in lines, START_TIMEOUT_S), proc.output()
        yield proc
    finally:
        proc.stop()


def _start_recorder(bag):
    proc = _Process([sys.executable, '-m', 'moor_ros.ros.recorder', '-o', str(bag)])
    subscribed = [f'Subscribed to {name} ' for name in EXPECTED_TOPICS]

    def ready(lines):
        return all(any(s in line for line in lines) for s in subscribed)

    return proc, ready


def _state_values(datas):
    from std_msgs.msg import Float64MultiArray
    return [tuple(deserialize_message(d, Float64MultiArray).data) for d in datas]


def _assert_contiguous(seqs):
    seqs = sorted(int(s) for s in seqs)
    assert seqs, 'no /moor/state message recorded'
    missing = sorted(set(range(seqs[0], seqs[-1] + 1)) - set(seqs))
    assert not missing, f'{len(missing)} /moor/state messages lost: {missing[:10]}...'
    assert len(seqs) == len(set(seqs)), 'duplicate /moor/state messages'


def _load_metadata(bag):
    return yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']


def _check_complete_bag(bag):
    """Every reader agrees with metadata.yaml; return the per-topic counts."""
    meta = _load_metadata(bag)
    assert meta['version'] == 8
    assert meta['storage_identifier'] == 'mcap'
    assert meta['ros_distro'] == 'jazzy'
    assert meta['relative_file_paths'] == [f'{bag.name}_0.mcap']
    assert meta['compression_format'] == '' and meta['compression_mode'] == ''
    meta_counts = {t['topic_metadata']['name']: t['message_count']
                   for t in meta['topics_with_message_count']}
    meta_types = {t['topic_metadata']['name']: t['topic_metadata']['type']
                  for t in meta['topics_with_message_count']}
    assert meta_types == EXPECTED_TOPICS
    assert sum(meta_counts.values()) == meta['message_count']
    assert meta['files'][0]['message_count'] == meta['message_count']
    assert meta['files'][0]['path'] == f'{bag.name}_0.mcap'
    for entry in meta['topics_with_message_count']:
        assert entry['topic_metadata']['serialization_format'] == 'cdr'
        assert entry['topic_metadata']['type_description_hash'].startswith('RIHS01_')
        assert qos_profiles_from_yaml(entry['topic_metadata']['offered_qos_profiles'])

    # rosbags: the directory with metadata.yaml version 8 and MCAP storage.
    with RosbagsReader(bag) as reader:
        assert reader.message_count == meta['message_count']
        conn_counts = {c.topic: c.msgcount for c in reader.connections}
        assert conn_counts == meta_counts
        rosbags_counts = {}
        for connection, _, _ in reader.messages():
            rosbags_counts[connection.topic] = rosbags_counts.get(connection.topic, 0) + 1
    assert {k: v for k, v in meta_counts.items() if v} == rosbags_counts

    # mcap-ros2-support decodes every message with the schemas in the file.
    mcap_path = bag / f'{bag.name}_0.mcap'
    decoded_counts = {}
    state_values = []
    latched = {}
    for item in read_ros2_messages(str(mcap_path)):
        topic = item.channel.topic
        decoded_counts[topic] = decoded_counts.get(topic, 0) + 1
        if topic == '/moor/state':
            state_values.append(tuple(item.ros_msg.data))
        elif topic in ('/moor/scenario', '/moor/stability/region'):
            latched[topic] = item.ros_msg.data
    assert decoded_counts == rosbags_counts
    _assert_contiguous(v[0] for v in state_values)
    assert latched == {'/moor/scenario': 'name: test-scenario\nwater_depth: 100.0\n',
                       '/moor/stability/region': 'I'}

    # Summary section: statistics, chunk and message indexes, the rosbag2 metadata record.
    with open(mcap_path, 'rb') as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        assert header.profile == 'ros2'
        assert 'moor_ros' in header.library
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == meta['message_count']
        assert summary.chunk_indexes
        assert all(index.message_index_offsets for index in summary.chunk_indexes)
        records = [m for m in reader.iter_metadata() if m.name == 'rosbag2']
    assert records and records[-1].metadata['ROS_DISTRO'] == 'jazzy'
    serialized = yaml.safe_load(records[-1].metadata['serialized_metadata'])
    assert serialized['message_count'] == meta['message_count']
    assert serialized['version'] == 8

    schemas = {s.name: s for s in summary.schemas.values()}
    odom = schemas['nav_msgs/msg/Odometry']
    assert odom.encoding == 'ros2msg'
    text = odom.data.decode()
    assert f'{SEPARATOR}\nMSG: geometry_msgs/PoseWithCovariance\n' in text
    assert 'MSG: std_msgs/Header' in text and 'MSG: builtin_interfaces/Time' in text
    channels = {c.topic: c for c in summary.channels.values()}
    for name in ('/moor/scenario', '/moor/stability/region'):
        offered = qos_profiles_from_yaml(channels[name].metadata['offered_qos_profiles'])
        assert offered and all(p['durability'] == 1 and p['reliability'] == 1
                               for p in offered), offered
    assert channels['/moor/state'].metadata['topic_type_hash'].startswith('RIHS01_')
    return meta_counts, state_values


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_finishes_bag(publisher, tmp_path, sig):
    bag = tmp_path / 'run_bag'
    recorder, ready = _start_recorder(bag)
    try:
        assert recorder.wait_for(ready, START_TIMEOUT_S), recorder.output()
        time.sleep(RECORD_S)
    finally:
        code = recorder.stop(sig)
    assert code == 0, recorder.output()
    assert 'Traceback' not in recorder.output()
    counts, state_values = _check_complete_bag(bag)
    # About RECORD_S seconds at STATE_HZ were recorded (wide bounds: loaded CI machines).
    assert counts['/moor/state'] >= 0.5 * RECORD_S * STATE_HZ
    assert counts['/moor/scenario'] == 1 and counts['/moor/stability/region'] == 1
    assert counts['/moor/vessel/odom'] >= 1 and counts['/diagnostics'] >= 1


def test_sigkill_loses_at_most_about_one_second(publisher, tmp_path):
    bag = tmp_path / 'killed_bag'
    recorder, ready = _start_recorder(bag)
    try:
        assert recorder.wait_for(ready, START_TIMEOUT_S), recorder.output()
        time.sleep(RECORD_S + 0.5)
        killed_at = time.time()
        recorder.proc.kill()
    finally:
        recorder.stop()
    mcap_path = bag / f'{bag.name}_0.mcap'
    # A streaming reader needs no summary: it reads every complete chunk.
    schemas, channels, state = {}, {}, []
    with open(mcap_path, 'rb') as stream:
        try:
            for record in StreamReader(stream).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    if channels[record.channel_id].topic == '/moor/state':
                        state.append(record.data)
        except Exception as err:  # noqa: B902 - the file ends in the middle of a chunk
            stopped = err
        else:
            stopped = None
    assert stopped is not None, 'a killed recorder cannot have written the footer'
    values = _state_values(state)
    _assert_contiguous(v[0] for v in values)
    loss = killed_at - max(v[1] for v in values)
    print(f'SIGKILL loss: {loss:.3f} s of /moor/state (limit {MAX_KILL_LOSS_S} s)')
    assert loss <= MAX_KILL_LOSS_S, f'lost {loss:.2f} s of data'
    assert {c.topic for c in channels.values()} == set(EXPECTED_TOPICS)
    # The partial metadata.yaml is usable and never claims more than is on disk.
    meta = _load_metadata(bag)
    assert meta['version'] == 8 and meta['relative_file_paths'] == [mcap_path.name]
    on_disk = dict.fromkeys(EXPECTED_TOPICS, 0)
    records, error = read_mcap_records(mcap_path)
    assert error is not None
    by_id = {r.id: r.topic for r in records if isinstance(r, Channel)}
    for r in records:
        if isinstance(r, Message):
            on_disk[by_id[r.channel_id]] += 1
    for entry in meta['topics_with_message_count']:
        assert entry['message_count'] <= on_disk[entry['topic_metadata']['name']]
    assert on_disk['/moor/state'] == len(state)
    # Our reader plays what is readable and says where it stopped.
    reader = BagReader(bag)
    assert not reader.indexed
    assert sum(1 for _ in reader.messages()) == sum(on_disk.values())
    assert not reader.status.complete and 'stopped reading' in reader.status.describe()


def test_in_process_recorder_close(tmp_path):
    from std_msgs.msg import Float64MultiArray, String
    from moor_ros.ros.recorder import RecorderNode
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    talker = recorder = None
    try:
        talker = rclpy.create_node('moor_test_talker', namespace='/moor', context=context)
        state = talker.create_publisher(Float64MultiArray, topics.STATE, topics.RELIABLE_10)
        scenario = talker.create_publisher(String, topics.SCENARIO, topics.LATCHED)
        scenario.publish(String(data='latched'))
        recorder = RecorderNode(str(tmp_path / 'inproc'), ['/moor/**'], 0.1, context=context)
        executor.add_node(talker)
        executor.add_node(recorder)
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline and len(recorder.recorded_topics) < 2:
            executor.spin_once(timeout_sec=0.05)
        assert set(recorder.recorded_topics) == {'/moor/state', '/moor/scenario'}
        sent = 0
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline and (
                recorder.message_counts().get('/moor/state', 0) < 50
                or recorder.message_counts().get('/moor/scenario', 0) < 1):
            if sent < 50:
                state.publish(Float64MultiArray(data=[float(sent)]))
                sent += 1
            executor.spin_once(timeout_sec=0.01)
        recorder.close()
        recorder.close()
        counts = recorder.message_counts()
        assert counts == {'/moor/state': 50, '/moor/scenario': 1}
    finally:
        teardown(context, executor, [recorder, talker], 'the in-process recorder')
    reader = BagReader(tmp_path / 'inproc')
    assert reader.indexed
    assert {k: v.message_count for k, v in reader.topics().items()} == counts


def test_in_process_recorder_uses_sim_time(tmp_path):
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String
    from moor_ros.ros.recorder import RecorderNode
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    talker = recorder = None
    try:
        talker = rclpy.create_node('moor_test_sim', context=context)
        clock = talker.create_publisher(Clock, '/clock', 10)
        scenario = talker.create_publisher(String, '/moor/scenario', topics.LATCHED)
        scenario.publish(String(data='before the first clock'))
        recorder = RecorderNode(str(tmp_path / 'sim'), None, 0.1, context=context,
                                parameter_overrides=[Parameter('use_sim_time', value=True)])
        executor.add_node(talker)
        executor.add_node(recorder)
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline and not recorder.recorded_topics:
            executor.spin_once(timeout_sec=0.05)
        assert recorder.recorded_topics == {'/moor/scenario': 'std_msgs/msg/String'}
        for _ in range(20):  # the latched message arrives before any /clock
            executor.spin_once(timeout_sec=0.02)
        msg = Clock()
        msg.clock.sec = 42
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline and recorder.get_clock().now().nanoseconds == 0:
            clock.publish(msg)
            executor.spin_once(timeout_sec=0.05)
        scenario.publish(String(data='at 42 s'))
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline and recorder.message_counts()['/moor/scenario'] < 2:
            executor.spin_once(timeout_sec=0.05)
        recorder.close()
    finally:
        teardown(context, executor, [recorder, talker], 'the in-process recorder')
    stamps = [m.log_time for m in BagReader(tmp_path / 'sim').messages()]
    assert stamps == [42_000_000_000, 42_000_000_000]


# -- BagWriter without a ROS graph ------------------------------------------------------------

def _odometry(i):
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.header.frame_id = 'odom'
    msg.header.stamp.sec = 100 + i
    msg.child_frame_id = 'base_link'
    msg.pose.pose.position.x = 1.5 * i
    msg.pose.covariance[7] = 0.25
    msg.twist.twist.angular.z = -0.125 * i
    return msg


def test_bag_writer_roundtrip_decodes_with_both_readers(tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    bag = tmp_path / 'synthetic'
    t0 = 1_700_000_000_000_000_000
    with BagWriter(bag, chunk_size=2048) as writer:
        writer.add_topic('/moor/vessel/odom', 'nav_msgs/msg/Odometry', [topics.RELIABLE_10])
        writer.add_topic('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray',
                         [topics.RELIABLE_10])
        writer.add_topic('/moor/vessel/odom', 'nav_msgs/msg/Odometry')  # again: no-op
        with pytest.raises(BagError):
            writer.add_topic('/moor/vessel/odom', 'std_msgs/msg/String')
        for i in range(40):
            writer.write('/moor/vessel/odom', serialize_message(_odometry(i)),
                         t0 + i * 50_000_000, publish_time=t0 + i * 50_000_000 - 1000)
        diag = DiagnosticArray(status=[DiagnosticStatus(level=DiagnosticStatus.WARN, name='m',
                                                        values=[KeyValue(key='k', value='v')])])
        writer.write('/diagnostics', serialize_message(diag), t0 + 7)
        with pytest.raises(BagError):
            writer.write('/unknown', b'', t0)
    writer.finish()  # a second finish does nothing
    assert writer.finished
    with pytest.raises(BagError):
        writer.write('/diagnostics', serialize_message(diag), t0)

    meta = _load_metadata(bag)
    assert meta['message_count'] == 41
    assert meta['starting_time']['nanoseconds_since_epoch'] == t0
    assert meta['duration']['nanoseconds'] == 39 * 50_000_000

    typestore = get_typestore(Stores.EMPTY)
    with RosbagsReader(bag) as reader:
        for connection in reader.connections:
            typestore.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        xs = []
        for connection, stamp, raw in reader.messages():
            msg = typestore.deserialize_cdr(raw, connection.msgtype)
            if connection.topic == '/moor/vessel/odom':
                xs.append(msg.pose.pose.position.x)
                assert msg.child_frame_id == 'base_link'
            else:
                assert msg.status[0].values[0].value == 'v'
    assert xs == [1.5 * i for i in range(40)]

    decoded = list(read_ros2_messages(str(bag / 'synthetic_0.mcap'),
                                      topics=['/moor/vessel/odom']))
    assert [m.ros_msg.twist.twist.angular.z for m in decoded] == [-0.125 * i for i in range(40)]
    assert decoded[3].ros_msg.pose.covariance[7] == 0.25
    assert decoded[3].publish_time_ns == decoded[3].log_time_ns - 1000
    with open(bag / 'synthetic_0.mcap', 'rb') as stream:
        summary = make_reader(stream).get_summary()
    assert len(summary.chunk_indexes) > 1  # small chunks


def test_message_definition_has_rosbag2_layout():
    encoding, text = message_definition('nav_msgs/msg/Odometry')
    assert encoding == 'ros2msg'
    sections = text.split('\n' + SEPARATOR + '\n')
    assert sections[0] == find_interface_file('nav_msgs/msg/Odometry', '.msg').read_text()
    names = []
    for section in sections[1:]:
        head, body = section.split('\n', 1)
        assert head.startswith('MSG: ')
        names.append(head[len('MSG: '):])
        assert body == find_interface_file(names[-1], '.msg').read_text()
    # Depth first, each dependency once, in sorted order per level (as rosbag2 does).
    assert names == ['geometry_msgs/PoseWithCovariance', 'geometry_msgs/Pose',
                     'geometry_msgs/Point', 'geometry_msgs/Quaternion',
                     'geometry_msgs/TwistWithCovariance', 'geometry_msgs/Twist',
                     'geometry_msgs/Vector3', 'std_msgs/Header', 'builtin_interfaces/Time']
    # Relative type names resolve in the message's own package.
    _, array_text = message_definition('std_msgs/msg/Float64MultiArray')
    assert 'MSG: std_msgs/MultiArrayLayout' in array_text
    assert 'MSG: std_msgs/MultiArrayDimension' in array_text


def test_partial_metadata_and_chunks_reach_disk_while_writing(tmp_path):
    from std_msgs.msg import String
    bag = tmp_path / 'partial'
    writer = BagWriter(bag, flush_period=0.05, metadata_period=0.05)
    try:
        assert _load_metadata(bag)['message_count'] == 0  # written at open
        writer.add_topic('/moor/scenario', 'std_msgs/msg/String', [topics.LATCHED])
        for i in range(10):
            writer.write('/moor/scenario', serialize_message(String(data=str(i))),
                         1000 + i)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and _load_metadata(bag)['message_count'] < 10:
            time.sleep(0.06)
            writer.poll()
        assert _load_metadata(bag)['message_count'] == 10
        records, error = read_mcap_records(bag / 'partial_0.mcap')
        assert error is not None  # no footer yet
        assert sum(isinstance(r, Message) for r in records) == 10
        assert any(isinstance(r, Metadata) and r.name == 'rosbag2' for r in records)
    finally:
        writer.finish()
    assert not list(bag.glob('.*.tmp'))
    with pytest.raises(BagError):
        BagWriter(bag)  # exists and is not empty
    os.makedirs(tmp_path / 'empty')
    BagWriter(tmp_path / 'empty').finish()  # an empty directory is fine


def test_topic_patterns():
    assert topic_matches('/moor/**', '/moor/stability/region')
    assert topic_matches('/moor/*', '/moor/state')
    assert not topic_matches('/moor/*', '/moor/stability/region')
    assert not topic_matches('/moor/**', '/moorx/state')
    assert topic_matches('/diagnostics', '/diagnostics')
    assert not topic_matches('/diagnostics', '/diagnostics_agg')
    assert topic_matches('/moor/lines/?ension', '/moor/lines/tension')

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""DDS stays on loopback: a real publisher/subscriber pair, and the sockets it opens."""

import ipaddress
import os
from pathlib import Path
import selectors
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import uuid

from moor_ros.ros import dds
import pytest

PROCESS_LIFETIME_S = 60.0
RECEIVE_TIMEOUT_S = 20.0
MULTICAST_GROUP = '239.255.0.1'

PUBLISHER_CODE = """
import sys, time
import rclpy
from std_msgs.msg import String
topic, lifetime = sys.argv[1], float(sys.argv[2])
rclpy.init()
node = rclpy.create_node('moor_test_talker')
pub = node.create_publisher(String, topic, 10)
deadline = time.monotonic() + lifetime
count = 0
print('READY', flush=True)
while time.monotonic() < deadline and count < 100000:
    msg = String()
    msg.data = 'hello %d' % count
    pub.publish(msg)
    count += 1
    rclpy.spin_once(node, timeout_sec=0.1)
node.destroy_node()
rclpy.try_shutdown()
"""

SUBSCRIBER_CODE = """
import sys, time
import rclpy
from std_msgs.msg import String
topic, receive_timeout, lifetime = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
rclpy.init()
node = rclpy.create_node('moor_test_listener')
got = []
node.create_subscription(String, topic, lambda m: got.append(m.data), 10)
start = time.monotonic()
reported = False
for _ in range(100000):
    now = time.monotonic()
    if now - start > lifetime or (not got and now - start > receive_timeout):
        break
    rclpy.spin_once(node, timeout_sec=0.1)
    if got and not reported:
        print('RECEIVED %s %.3f' % (got[0], time.monotonic() - start), flush=True)
        reported = True
if not got:
    print('TIMEOUT', flush=True)
node.destroy_node()
rclpy.try_shutdown()
sys.exit(0 if got else 3)
"""


def _decode_v4(hex_addr):
    ip_hex, port_hex = hex_addr.split(':')
    return socket.inet_ntoa(struct.pack('<I', int(ip_hex, 16))), int(port_hex, 16)


def _decode_v6(hex_addr):
    ip_hex, port_hex = hex_addr.split(':')
    raw = bytes.fromhex(ip_hex)
    raw = b''.join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
    return socket.inet_ntop(socket.AF_INET6, raw), int(port_hex, 16)


def process_sockets(pid):
    """Return (protocol, local address, local port) for every inet socket the process owns.

    ``/proc/<pid>/net/*`` lists the whole network namespace, so rows are matched to the
    socket inodes found among the process's own file descriptors.
    """
    inodes = set()
    fd_dir = Path('/proc/%d/fd' % pid)
    for fd in fd_dir.iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith('socket:['):
            inodes.add(target[len('socket:['):-1])
    found = []
    for proto, decode in (('udp', _decode_v4), ('tcp', _decode_v4),
                          ('udp6', _decode_v6), ('tcp6', _decode_v6)):
        table = Path('/proc/%d/net/%s' % (pid, proto))
        if not table.exists():
            continue
        for row in table.read_text().splitlines()[1:]:
            cols = row.split()
            if len(cols) > 9 and cols[9] in inodes:
                address, port = decode(cols[1])
                found.append((proto, address, port))
    return found


def multicast_memberships():
    """Return {device: set of IPv4 groups} from /proc/net/igmp (whole namespace)."""
    groups = {}
    device = None
    for line in Path('/proc/net/igmp').read_text().splitlines()[1:]:
        if not line.startswith('\t'):
            device = line.split()[1]
            groups.setdefault(device, set())
        elif device is not None:
            group_hex = line.split()[0]
            groups[device].add(socket.inet_ntoa(struct.pack('<I', int(group_hex, 16))))
    return groups


def _is_loopback_or_group(address):
    ip = ipaddress.ip_address(address)
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        ip = ip.ipv4_mapped
    return ip.is_loopback or ip.is_multicast


def _start(code, args, log_dir, name):
    stderr = open(Path(log_dir) / (name + '.err'), 'w')
    proc = subprocess.Popen(
        [sys.executable, '-c', code, *[str(a) for a in args]],
        env=dds.loopback_environment(), stdout=subprocess.PIPE, stderr=stderr,
        stdin=subprocess.DEVNULL, start_new_session=True)
    proc.stderr_file = stderr
    return proc


def _read_line(proc, timeout_s):
    """Read one stdout line from ``proc`` within ``timeout_s`` seconds; '' on timeout/EOF."""
    deadline = time.monotonic() + timeout_s
    buf = b''
    with selectors.DefaultSelector() as sel:
        sel.register(proc.stdout, selectors.EVENT_READ)
        for _ in range(10000):
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            if not sel.select(timeout=min(remaining, 0.5)):
                continue
            chunk = os.read(proc.stdout.fileno(), 1)
            if not chunk:
                break
            buf += chunk
            if chunk == b'\n':
                break
    return buf.decode(errors='replace').strip()


def _stop(proc):
    """Stop one child by its PID: SIGINT, then SIGTERM, then SIGKILL, each bounded."""
    if proc is None:
        return
    for sig, wait_s in ((signal.SIGINT, 5.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        if proc.poll() is not None:
            break
        try:
            os.kill(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            continue
    proc.stdout.close()
    proc.stderr_file.close()


def _stderr_of(log_dir, name):
    path = Path(log_dir) / (name + '.err')
    return path.read_text()[-3000:] if path.exists() else ''


def test_loopback_environment_respects_user_values():
    env = dds.loopback_environment({'FASTRTPS_DEFAULT_PROFILES_FILE': '/x.xml'})
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == '/x.xml'
    assert env['RMW_IMPLEMENTATION'] == 'rmw_fastrtps_cpp'
    env = dds.loopback_environment({'RMW_IMPLEMENTATION': 'rmw_other'})
    assert env['RMW_IMPLEMENTATION'] == 'rmw_other'
    assert Path(env['FASTRTPS_DEFAULT_PROFILES_FILE']).is_file()
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(dds.loopback_profile_path())


def test_random_domain_id_range():
    ids = {dds.random_domain_id() for _ in range(500)}
    assert ids <= set(range(1, 101))
    assert 0 not in ids


def test_conftest_put_this_session_on_loopback():
    assert os.environ['FASTRTPS_DEFAULT_PROFILES_FILE']
    assert Path(os.environ['FASTRTPS_DEFAULT_PROFILES_FILE']).is_file()
    assert 0 <= int(os.environ['ROS_DOMAIN_ID']) <= 232


@pytest.mark.timeout(90)
@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='reads /proc')
def test_pub_sub_on_loopback_only(capsys):
    topic = 'moor_loopback_test_' + uuid.uuid4().hex[:8]
    groups_before = multicast_memberships()
    publisher = subscriber = None
    with tempfile.TemporaryDirectory() as log_dir:
        try:
            publisher = _start(PUBLISHER_CODE, [topic, PROCESS_LIFETIME_S], log_dir, 'pub')
            assert _read_line(publisher, 30.0) == 'READY', _stderr_of(log_dir, 'pub')
            subscriber = _start(
                SUBSCRIBER_CODE, [topic, RECEIVE_TIMEOUT_S, PROCESS_LIFETIME_S], log_dir,
                'sub')
            line = _read_line(subscriber, RECEIVE_TIMEOUT_S + 15.0)
            assert line.startswith('RECEIVED hello'), (
                'no message within %.0f s: %r\n%s' % (
                    RECEIVE_TIMEOUT_S, line, _stderr_of(log_dir, 'sub')))

            # Both nodes are alive and matched: look at what they opened.
            assert publisher.poll() is None and subscriber.poll() is None
            report = {}
            for name, proc in (('publisher', publisher), ('subscriber', subscriber)):
                socks = process_sockets(proc.pid)
                report[name] = socks
                assert socks, '%s has no inet sockets?' % name
                outside = [s for s in socks if not _is_loopback_or_group(s[1])]
                assert not outside, '%s bound off loopback: %r' % (name, outside)
            groups_during = multicast_memberships()
            with capsys.disabled():
                print('\n[dds sockets] %s' % report)
                print('[igmp] %s' % {d: sorted(g) for d, g in groups_during.items()})
            # The discovery multicast group may only be joined on loopback devices.
            for device, groups in groups_during.items():
                if device == 'lo' or MULTICAST_GROUP in groups_before.get(device, set()):
                    continue
                assert MULTICAST_GROUP not in groups, (
                    'DDS joined %s on %s' % (MULTICAST_GROUP, device))
        finally:
            _stop(subscriber)
            _stop(publisher)

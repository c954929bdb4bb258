# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Test helper process: publishes the moor interface's message types with sequence numbers.

``python test/_publisher.py LIFETIME_S [STATE_HZ]``

- ``/moor/state`` (std_msgs/Float64MultiArray, reliable 10) at STATE_HZ (default 200):
  ``data = [seq, wall time of publication (s)]``;
- ``/moor/vessel/odom`` (nav_msgs/Odometry) every 10th state: ``pose.pose.position.x = seq``;
- ``/diagnostics`` (diagnostic_msgs/DiagnosticArray) every 100th state, key ``seq``;
- ``/moor/scenario`` and ``/moor/stability/region`` (std_msgs/String, latched) once at start.

Prints ``READY`` once the publishers exist, then publishes until LIFETIME_S has passed or it
is stopped (SIGINT/SIGTERM).
"""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import Float64MultiArray, String

from moor_ros.ros import topics


def main():
    """Publish until the lifetime is over or the process is stopped."""
    lifetime = float(sys.argv[1])
    rate = float(sys.argv[2]) if len(sys.argv) > 2 else 200.0
    rclpy.init()
    node = rclpy.create_node('moor_test_publisher', namespace=topics.NAMESPACE)
    try:
        state = node.create_publisher(Float64MultiArray, topics.STATE, topics.RELIABLE_10)
        odom = node.create_publisher(Odometry, topics.VESSEL_ODOM, topics.RELIABLE_10)
        diagnostics = node.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                            topics.RELIABLE_10)
        scenario = node.create_publisher(String, topics.SCENARIO, topics.LATCHED)
        region = node.create_publisher(String, topics.REGION, topics.LATCHED)
        scenario.publish(String(data='name: test-scenario\nwater_depth: 100.0\n'))
        region.publish(String(data='I'))
        print('READY', flush=True)
        period = 1.0 / rate
        start = time.monotonic()
        seq = 0
        while rclpy.ok() and time.monotonic() - start < lifetime and seq < 10_000_000:
            msg = Float64MultiArray()
            msg.data = [float(seq), time.time()]
            state.publish(msg)
            if seq % 10 == 0:
                o = Odometry()
                o.header.frame_id = 'odom'
                o.child_frame_id = 'base_link'
                o.pose.pose.position.x = float(seq)
                odom.publish(o)
            if seq % 100 == 0:
                d = DiagnosticArray()
                d.status = [DiagnosticStatus(name='moor_test', values=[
                    KeyValue(key='seq', value=str(seq))])]
                diagnostics.publish(d)
            seq += 1
            delay = start + seq * period - time.monotonic()
            if delay > 0:
                time.sleep(delay)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:  # noqa: B902 - publishing raced a signal-driven shutdown
        if rclpy.ok():
            raise
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()

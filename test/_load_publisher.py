# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Test helper process: publishes ``/moor/state`` at a fixed rate for a fixed time.

``python test/_load_publisher.py MODE RATE_HZ DURATION_S [SCENARIO]``

- ``seq``: ``data = [seq, wall time of publication (s)]`` (for counting what a recorder lost);
- ``state``: a labelled state of SCENARIO (default ``paper-g2``) at its equilibrium, with the
  vessel moved ``STEP_M * seq`` metres along x, so the offset a monitor reports names the
  message it analysed.

Both use the interface's QoS (reliable, depth 10). The helper prints ``READY`` once its
publisher exists, waits (at most ``WAIT_S``) for a subscriber, prints ``START``, then publishes
``RATE_HZ * DURATION_S`` messages on a fixed schedule (never sleeping when behind), printing
``AT seq wall_time`` every ``RATE_HZ / 10`` messages. At the end it waits (at most ``ACK_S``)
until every subscriber acknowledged everything and prints ``DONE sent elapsed_s acked``.
"""

import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import Float64MultiArray

from moor_ros.ros import topics

STEP_M = 1e-3
WAIT_S = 30.0
ACK_S = 30.0


def _state_maker(name):
    from moor_ros.model.equilibrium import find_equilibrium
    from moor_ros.model.scenario import load
    from moor_ros.model.system import MooringSystem
    from moor_ros.ros import convert
    system = MooringSystem(load(name))
    base = find_equilibrium(system).state

    def make(seq):
        x = base.copy()
        x[3] += STEP_M * seq
        return convert.state_message(system, x)
    return make


def _seq_message(seq):
    return Float64MultiArray(data=[float(seq), time.time()])


def main():
    """Publish the schedule, then report what was sent."""
    mode, rate, duration = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    make = _state_maker(sys.argv[4] if len(sys.argv) > 4 else 'paper-g2') \
        if mode == 'state' else _seq_message
    total = int(round(rate * duration))
    every = max(1, int(rate // 10))
    rclpy.init()
    node = rclpy.create_node('moor_test_load_publisher', namespace=topics.NAMESPACE)
    try:
        pub = node.create_publisher(Float64MultiArray, topics.STATE, topics.RELIABLE_10)
        print('READY', flush=True)
        deadline = time.monotonic() + WAIT_S
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        period = 1.0 / rate
        start = time.monotonic()
        print(f'START {time.time():.6f}', flush=True)
        for seq in range(total):
            pub.publish(make(seq))
            if seq % every == 0:
                print(f'AT {seq} {time.time():.6f}', flush=True)
            delay = start + (seq + 1) * period - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        elapsed = time.monotonic() - start
        acked = pub.wait_for_all_acked(Duration(seconds=ACK_S))
        print(f'DONE {total} {elapsed:.3f} {int(acked)}', flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor bench`'s load publisher: numbered messages at a fixed rate, or as fast as possible.

``python -m moor_ros.bench.publisher TOPIC RATE_HZ DURATION_S [--depth N]``

Publishes ``std_msgs/msg/Float64MultiArray`` messages whose ``data`` is ``[seq, wall time of
publication (s)]`` (the layout of ``test/fixtures/load_publisher.py``'s ``seq`` mode, so the last
16 bytes of each CDR payload are the two doubles) on TOPIC, reliable, volatile, keep-last
``--depth`` (default 1000: the publisher's own history must not be what loses messages; the
interface's depth 10 covers only 0.5 ms at 20,000 msg/s).

The payload is serialised once and patched in place per message, and published as raw bytes,
so the publisher's own Python cost per message is a few microseconds. ``RATE_HZ`` > 0 keeps a
fixed schedule (publishing every message that is due, then sleeping at most a millisecond;
it never sleeps when behind); ``RATE_HZ`` 0 publishes as fast as it can for DURATION_S.

Protocol on stdout: ``READY`` once the publisher exists; ``START <wall time>`` after the first
subscriber matched (at most ``WAIT_S``); at the end, after waiting (at most ``ACK_S``) for every
subscriber to acknowledge everything, ``DONE <sent> <elapsed_s> <acked 0|1>``. SIGINT/SIGTERM
end it early, still printing ``DONE``.
"""

import argparse
import signal
import struct
import sys
import time

WAIT_S = 30.0
ACK_S = 30.0
DEFAULT_DEPTH = 1000
_BURST_CHECK = 64  # messages between clock reads when publishing flat out


def _parse(argv):
    parser = argparse.ArgumentParser(prog='bench_publisher', description=__doc__.split('\n')[0])
    parser.add_argument('topic')
    parser.add_argument('rate', type=float, help='messages per second; 0: as fast as possible')
    parser.add_argument('duration', type=float, help='seconds to publish')
    parser.add_argument('--depth', type=int, default=DEFAULT_DEPTH,
                        help=f'publisher history depth (default {DEFAULT_DEPTH})')
    return parser.parse_args(argv)


def main(argv=None) -> int:
    """Publish the schedule; returns the exit status."""
    options = _parse(sys.argv[1:] if argv is None else argv)
    from moor_ros.ros.dds import apply_loopback_environment
    apply_loopback_environment()
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Float64MultiArray

    stop = {'signal': None}

    def on_signal(signum, _frame):
        stop['signal'] = signum

    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)
    node = rclpy.create_node('moor_bench_publisher')
    sent = 0
    elapsed = 0.0
    acked = False
    try:
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=options.depth,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
        pub = node.create_publisher(Float64MultiArray, options.topic, qos)
        payload = bytearray(serialize_message(Float64MultiArray(data=[0.0, 0.0])))
        offset = len(payload) - 16
        print('READY', flush=True)
        deadline = time.monotonic() + WAIT_S
        while (pub.get_subscription_count() == 0 and time.monotonic() < deadline
               and stop['signal'] is None):
            time.sleep(0.01)
        if pub.get_subscription_count() == 0:
            print('NOSUBSCRIBER', flush=True)
        print(f'START {time.time():.6f}', flush=True)
        publish = pub.publish
        pack = struct.pack_into
        wall = time.time
        now = time.monotonic
        start = now()
        end = start + options.duration
        if options.rate > 0:
            total = int(round(options.rate * options.duration))
            period = 1.0 / options.rate
            while sent < total and stop['signal'] is None:
                due = min(total, int((now() - start) / period) + 1)
                stamp = wall()
                while sent < due:
                    pack('<dd', payload, offset, float(sent), stamp)
                    publish(bytes(payload))
                    sent += 1
                delay = start + sent * period - now()
                if delay > 0:
                    time.sleep(min(delay, 1e-3))
        else:
            while stop['signal'] is None and now() < end:
                stamp = wall()
                for _ in range(_BURST_CHECK):
                    pack('<dd', payload, offset, float(sent), stamp)
                    publish(bytes(payload))
                    sent += 1
        elapsed = now() - start
        acked = pub.wait_for_all_acked(Duration(seconds=ACK_S))
    finally:
        print(f'DONE {sent} {elapsed:.3f} {int(acked)}', flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())

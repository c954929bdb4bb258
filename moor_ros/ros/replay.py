# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Replay a recorded bag onto the ROS graph: ``moor_replay BAG_DIR [options]``.

Every message is republished as the serialised bytes it was recorded with, on its topic and
type, with the QoS its publishers offered (reliability and durability; latched topics stay
latched), at the recorded pace times ``--rate``. ``--rate 0`` (or ``--fast``) publishes as
fast as the subscribers acknowledge: reliable QoS, deep history, and a wait for
acknowledgements every few messages, so nothing is dropped. ``/clock`` carries the recorded
time (the messages' receive stamps) unless the bag holds its own ``/clock`` or ``--no-clock``.

A bag whose MCAP file was cut short (a killed recorder, a partial copy) plays what is readable
and logs where it stopped. A missing or unreadable bag ends with a one-line error, exit code 2.
"""

import argparse
from dataclasses import dataclass, field
import sys
import threading
import time
from typing import Callable, Dict, Optional, Sequence, Union

from moor_ros.bag import BagError, BagReader, topic_matches, TopicInfo
from moor_ros.model.errors import one_line
from moor_ros.ros import topics as moor_topics
from moor_ros.ros.recorder import import_message_class
import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
import rclpy.logging
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from rosgraph_msgs.msg import Clock

NODE_NAME = 'moor_replay'
DEFAULT_CLOCK_FREQUENCY = 40.0
# Deep writer histories: samples stay available for retransmission until acknowledged (Fast
# DDS acknowledges about every 3 s), so a burst is never overwritten before it is delivered.
REPLAY_DEPTH = 10000
FAST_ACK_EVERY = REPLAY_DEPTH // 2
ACK_TIMEOUT_S = 10.0
_MAX_SLEEP_S = 0.05
_NS_PER_S = 1_000_000_000


@dataclass
class ReplayResult:
    """What a replay did."""

    counts: Dict[str, int] = field(default_factory=dict)
    clock_messages: int = 0
    loops: int = 0
    complete: bool = True
    stopped_at: str = ''
    interrupted: bool = False

    @property
    def message_count(self) -> int:
        """Messages published (``/clock`` ticks not included)."""
        return sum(self.counts.values())


def publisher_qos(info: TopicInfo, fast: bool) -> QoSProfile:
    """Return the QoS to replay a topic with, from the profiles its publishers offered.

    Reliability and durability follow the (first) recorded offer -- reliable and volatile when
    nothing usable was recorded; in fast mode reliability is always reliable. History is keep
    last: the recorded depth for latched (transient-local) topics at a paced rate, else deep
    enough that a burst is still held for retransmission when the subscribers acknowledge it
    (so in fast mode a latched topic's late joiner receives its recent history, not only the
    last message: the price of not losing messages to live subscribers).

    Args:
        info: The recorded topic.
        fast: Replaying as fast as possible.

    Returns:
        The publisher QoS profile.
    """
    profiles = info.qos_profiles()
    reliability = ReliabilityPolicy.RELIABLE
    durability = DurabilityPolicy.VOLATILE
    if profiles:
        if profiles[0]['reliability'] == int(ReliabilityPolicy.BEST_EFFORT) and not fast:
            reliability = ReliabilityPolicy.BEST_EFFORT
        if all(p['durability'] == int(DurabilityPolicy.TRANSIENT_LOCAL) for p in profiles):
            durability = DurabilityPolicy.TRANSIENT_LOCAL
    depth = REPLAY_DEPTH
    if durability == DurabilityPolicy.TRANSIENT_LOCAL and not fast:
        depth = max(1, max((p['depth'] for p in profiles), default=1))
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=reliability,
                      durability=durability)


def _select(topics: Dict[str, TopicInfo], patterns: Optional[Sequence[str]]):
    if not patterns:
        return dict(topics)
    return {name: info for name, info in topics.items()
            if any(topic_matches(p, name) for p in patterns)}


def replay_bag(node: Node, bag: Union[str, BagReader], *, rate: float = 1.0, loops: int = 1,
               topics: Optional[Sequence[str]] = None, clock: bool = True,
               clock_frequency: float = DEFAULT_CLOCK_FREQUENCY, delay: float = 0.0,
               wait_for_subscribers: bool = False, wait_timeout: float = 10.0,
               stop: Optional[Callable[[], bool]] = None,
               keep_publishers: bool = False) -> ReplayResult:
    """Republish a bag's messages from ``node`` (blocks until done).

    Args:
        node: The node that owns the publishers.
        bag: The bag directory (or ``.mcap`` file), or an open :class:`BagReader`.
        rate: Pace factor; 1 is the recorded pace, 0 as fast as subscribers acknowledge.
        loops: Number of passes; 0 repeats until stopped.
        topics: Topic glob patterns to replay (all when None).
        clock: Publish ``/clock`` with the recorded time (not when the bag has ``/clock``).
        clock_frequency: ``/clock`` ticks per recorded second [Hz].
        delay: Wait this long after creating the publishers [s].
        wait_for_subscribers: Before starting, wait until every publisher has a subscriber
            (at most ``wait_timeout`` seconds).
        wait_timeout: Longest wait for subscribers [s].
        stop: Called between messages; a true result ends the replay.
        keep_publishers: Leave the publishers on the node (else destroyed at the end).

    Returns:
        A :class:`ReplayResult` with per-topic counts and where reading stopped, if early.

    Raises:
        BagError: The bag cannot be opened.
        ValueError: A negative rate or a bad clock frequency.
    """
    if rate < 0:
        raise ValueError('rate must be >= 0')
    if clock and clock_frequency <= 0:
        raise ValueError('clock_frequency must be > 0')
    reader = bag if isinstance(bag, BagReader) else BagReader(bag)
    logger = node.get_logger()
    fast = rate == 0
    selected = _select(reader.topics(), topics)
    publishers = {}
    classes = {}
    for name, info in selected.items():
        try:
            classes[name] = import_message_class(info.type)
        except ImportError as err:
            logger.warning(f'not replaying {name}: cannot import {info.type} ({err})')
            continue
        publishers[name] = node.create_publisher(classes[name], name, publisher_qos(info, fast))
    clock_publisher = None
    if clock and moor_topics.CLOCK not in publishers:
        clock_publisher = node.create_publisher(
            Clock, moor_topics.CLOCK,
            QoSProfile(depth=REPLAY_DEPTH if fast else 10,
                       reliability=ReliabilityPolicy.RELIABLE))
    all_publishers = list(publishers.values()) + ([clock_publisher] if clock_publisher else [])
    result = ReplayResult(counts=dict.fromkeys(publishers, 0))

    def stopped() -> bool:
        if not node.context.ok():
            return True
        return bool(stop is not None and stop())

    def sleep_until(deadline: float, on_tick=None) -> bool:
        for _ in range(10_000_000):
            if stopped():
                return False
            now = time.monotonic()
            if now >= deadline:
                return True
            if on_tick is not None:
                on_tick(now)
            time.sleep(min(_MAX_SLEEP_S, deadline - now))
        return True

    try:
        if wait_for_subscribers and all_publishers:
            deadline = time.monotonic() + wait_timeout
            for _ in range(10_000_000):
                if stopped() or all(p.get_subscription_count() > 0 for p in all_publishers):
                    break
                if time.monotonic() >= deadline:
                    missing = [p.topic_name for p in all_publishers
                               if p.get_subscription_count() == 0]
                    logger.warning(f'no subscriber after {wait_timeout:g} s on: '
                                   f'{", ".join(missing)}; replaying anyway')
                    break
                time.sleep(0.02)
        if delay > 0:
            sleep_until(time.monotonic() + delay)
        logger.info(f'Replaying {reader.path}: {len(publishers)} topics, '
                    f'{"as fast as possible" if fast else f"rate {rate:g}"}'
                    f'{", looping" if loops == 0 else ""}')
        pass_index = 0
        while not stopped() and (loops == 0 or pass_index < loops):
            pass_index += 1
            if not _replay_once(reader, publishers, clock_publisher, rate, clock_frequency,
                                result, stopped, sleep_until):
                break
            result.loops = pass_index
            if not reader.status.complete:
                result.complete = False
                result.stopped_at = reader.status.describe()
                logger.warning(result.stopped_at)
                if loops == 0:
                    continue
        result.interrupted = stopped() and (loops == 0 or result.loops < loops)
        if not result.interrupted and not _wait_acked(all_publishers):
            logger.warning('not every subscriber acknowledged every message in time')
    finally:
        if not keep_publishers:
            for publisher in all_publishers:
                try:
                    node.destroy_publisher(publisher)
                except Exception:  # noqa: B902 - context already gone
                    pass
    return result


def _wait_acked(publishers, timeout: float = ACK_TIMEOUT_S) -> bool:
    """Wait (at most ``timeout`` s in all) until every subscriber acknowledged everything."""
    deadline = time.monotonic() + timeout
    for publisher in publishers:
        remaining = deadline - time.monotonic()
        try:
            if remaining <= 0 or not publisher.wait_for_all_acked(
                    Duration(nanoseconds=int(remaining * 1e9))):
                return False
        except Exception:  # noqa: B902 - context already gone
            return False
    return True


def _clock_message(stamp_ns: int) -> Clock:
    msg = Clock()
    sec, nanosec = divmod(max(0, int(stamp_ns)), _NS_PER_S)
    msg.clock.sec = min(sec, 2**31 - 1)
    msg.clock.nanosec = nanosec
    return msg


def _replay_once(reader: BagReader, publishers, clock_publisher, rate: float,
                 clock_frequency: float, result: ReplayResult, stopped, sleep_until) -> bool:
    """One pass over the bag; False when stopped."""
    fast = rate == 0
    clock_period = int(_NS_PER_S / clock_frequency) if clock_publisher else 0
    state = {'clock': None}
    since_ack: Dict[object, int] = {}
    start_wall = None
    start_bag = None

    def publish(publisher, payload) -> None:
        publisher.publish(payload)
        if fast:
            since_ack[publisher] = since_ack.get(publisher, 0) + 1
            if since_ack[publisher] >= FAST_ACK_EVERY:
                publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
                since_ack[publisher] = 0

    def tick_clock(stamp: int, force: bool = False) -> None:
        if clock_publisher is None:
            return
        last = state['clock']
        if force or last is None or stamp - last >= clock_period:
            publish(clock_publisher, _clock_message(stamp))
            state['clock'] = stamp
            result.clock_messages += 1

    def tick_from_wall(now: float) -> None:
        tick_clock(start_bag + int((now - start_wall) * rate * _NS_PER_S))

    last_stamp = None
    for message in reader.messages(topics=list(publishers)):
        if stopped():
            return False
        publisher = publishers.get(message.topic)
        if publisher is None:
            continue
        if start_wall is None:
            start_wall, start_bag = time.monotonic(), message.log_time
        if not fast:
            target = start_wall + (message.log_time - start_bag) / (rate * _NS_PER_S)
            if not sleep_until(target, tick_from_wall if clock_publisher else None):
                return False
        tick_clock(message.log_time)
        try:
            publish(publisher, message.data)
        except Exception:  # noqa: B902 - shutdown raced the publish
            if stopped():
                return False
            raise
        result.counts[message.topic] += 1
        last_stamp = message.log_time if last_stamp is None else max(last_stamp,
                                                                     message.log_time)
    if last_stamp is not None:
        tick_clock(last_stamp, force=state['clock'] != last_stamp)
    return True


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f'{self.prog}: error: {message}\n')


def _parse_args(argv):
    parser = _OneLineParser(
        prog='moor_replay',
        description='Republish a recorded bag (rosbag2 directory with MCAP storage).')
    parser.add_argument('bag', help='bag directory (or .mcap file)')
    parser.add_argument('--rate', type=float, default=1.0,
                        help='pace factor: 1 recorded pace, 0 as fast as possible (default 1)')
    parser.add_argument('--fast', action='store_true', help='same as --rate 0')
    parser.add_argument('--loop', action='store_true', help='repeat until stopped')
    parser.add_argument('--topics', nargs='+', default=None, metavar='PATTERN',
                        help='replay only topics matching these glob patterns')
    parser.add_argument('--no-clock', action='store_true', help='do not publish /clock')
    parser.add_argument('--clock-frequency', type=float, default=DEFAULT_CLOCK_FREQUENCY,
                        metavar='HZ', help='/clock ticks per recorded second (default 40)')
    parser.add_argument('--delay', type=float, default=0.0, metavar='S',
                        help='wait this long after creating the publishers (default 0)')
    parser.add_argument('--wait-for-subscribers', action='store_true',
                        help='wait until every topic has a subscriber before starting')
    parser.add_argument('--wait-timeout', type=float, default=10.0, metavar='S',
                        help='longest wait for subscribers [s] (default 10)')
    options = parser.parse_args(argv)
    if options.fast:
        options.rate = 0.0
    if options.rate < 0 or options.rate != options.rate:
        parser.error('--rate must be >= 0')
    if options.clock_frequency <= 0:
        parser.error('--clock-frequency must be > 0')
    if options.delay < 0 or options.wait_timeout < 0:
        parser.error('--delay and --wait-timeout must be >= 0')
    return options


def main(args=None):
    """Replay a bag; exit 2 with a one-line reason when it cannot be opened.

    Args:
        args: Full command line, program name first (``sys.argv`` when None), ROS arguments
            included.
    """
    argv = list(sys.argv if args is None else args)
    options = _parse_args(remove_ros_args(argv)[1:])
    try:
        reader = BagReader(options.bag)
    except BagError as err:
        sys.stderr.write(f'moor_replay: error: {one_line(err)}\n')
        sys.exit(2)
    rclpy.init(args=argv)
    node = Node(NODE_NAME)
    done = threading.Event()
    try:
        result = replay_bag(node, reader, rate=options.rate, loops=0 if options.loop else 1,
                            topics=options.topics, clock=not options.no_clock,
                            clock_frequency=options.clock_frequency, delay=options.delay,
                            wait_for_subscribers=options.wait_for_subscribers,
                            wait_timeout=options.wait_timeout, stop=done.is_set)
        logger = node.get_logger() if node.context.ok() else \
            rclpy.logging.get_logger(NODE_NAME + '.summary')
        logger.info(f'Replayed {result.message_count} messages on {len(result.counts)} topics'
                    f' ({result.clock_messages} /clock), {result.loops} pass'
                    f'{"es" if result.loops != 1 else ""}'
                    f'{"; interrupted" if result.interrupted else ""}'
                    f'{"; bag incomplete" if not result.complete else ""}')
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()

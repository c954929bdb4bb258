# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""MCAP recorder node: discovers topics, subscribes raw, writes a rosbag2 bag directory.

``moor_recorder [-o DIR] [--topics PATTERN ...] [--ros-args ...]``

Topics are matched by glob patterns (``**`` crosses ``/``, ``*`` does not); the default is
everything under ``/moor`` plus ``/diagnostics``. ``/clock`` is recorded only when a pattern
names it exactly. Each matching topic is subscribed once a publisher is seen, with a QoS that
connects to every publisher (reliable only if all offer reliable, transient-local only if all
offer it, so latched topics such as ``/moor/scenario`` are recorded); the offered profiles go
into the bag for replay. Messages are written as serialised bytes (never deserialised) by a
background thread, so a signal arriving in the executor thread cannot cut a chunk in half.
Each subscription callback also takes the messages already queued behind the one it was
given, so a topic at thousands of messages per second does not outrun its queue.

SIGINT and SIGTERM stop the executable cleanly and the bag is finished (summary, indexes,
final ``metadata.yaml``); a SIGKILL loses at most about ``flush_period`` seconds of data.
"""

import argparse
from datetime import datetime
import functools
import importlib
import queue
import signal
import sys
import threading
import time
from typing import Dict, List, Optional, Sequence

from moor_ros.bag import (BagError, BagWriter, DEFAULT_CHUNK_SIZE, DEFAULT_FLUSH_PERIOD,
                          topic_matches)
from moor_ros.model.errors import one_line
from moor_ros.ros import topics as moor_topics
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
import rclpy.logging
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import get_current_signal_handlers_options, SignalHandlerOptions
from rclpy.utilities import remove_ros_args

NODE_NAME = 'moor_recorder'
DEFAULT_TOPICS = (moor_topics.NAMESPACE + '/**', moor_topics.DIAGNOSTICS)
DEFAULT_REFRESH_PERIOD = 0.5
DEFAULT_QUEUE_DEPTH = 1000
_POLL_PERIOD = 0.1
_MAX_SIM_BACKLOG = 10000
_DRAIN_LIMIT = 1024  # messages taken per pass of a callback
_COALESCE_MIN = 4  # a pass that took this many messages means the topic is busy: take again
_COALESCE_S = 0.001  # [s] pause between passes on a busy topic (messages accumulate)
_COALESCE_WINDOW_S = 0.02  # [s] longest a callback keeps taking before it returns
_NO_INFO: dict = {}


def default_output() -> str:
    """Return the default bag directory, ``./moor_bag_<YYYY_MM_DD-HH_MM_SS>``.

    Returns:
        The path string.
    """
    return datetime.now().strftime('./moor_bag_%Y_%m_%d-%H_%M_%S')


def import_message_class(msg_type: str):
    """Import a message class from its type name, ``pkg/msg/Type``.

    Args:
        msg_type: The type name.

    Returns:
        The message class.

    Raises:
        ImportError: The type cannot be imported.
    """
    parts = msg_type.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ImportError(f'not a message type name: {msg_type}')
    module = importlib.import_module(f'{parts[0]}.{parts[1]}')
    try:
        return getattr(module, parts[2])
    except AttributeError:
        raise ImportError(f'{msg_type} not found in {parts[0]}.{parts[1]}') from None


class _WriterThread(threading.Thread):
    """Owns every file operation of a :class:`BagWriter`, fed through a queue."""

    _STOP = object()

    def __init__(self, writer: BagWriter, logger):
        super().__init__(name='moor_recorder_writer', daemon=True)
        self._writer = writer
        self._logger = logger
        self._queue: 'queue.SimpleQueue' = queue.SimpleQueue()
        self._errors = 0

    def add_topic(self, name, msg_type, qos_profiles, type_hash) -> None:
        self._queue.put(('topic', name, msg_type, qos_profiles, type_hash))

    def write(self, topic, data, log_time, publish_time) -> None:
        self._queue.put(('msg', topic, data, log_time, publish_time))

    def write_batch(self, topic, items) -> None:
        self._queue.put(('batch', topic, items))

    def stop(self, timeout: float) -> bool:
        self._queue.put(self._STOP)
        self.join(timeout)
        return not self.is_alive()

    def run(self) -> None:
        while True:
            try:
                item = self._queue.get(timeout=_POLL_PERIOD)
            except queue.Empty:
                self._guard(self._writer.poll)
                continue
            if item is self._STOP:
                break
            if item[0] == 'batch':
                self._guard(self._writer.write_batch, item[1], item[2])
            elif item[0] == 'msg':
                self._guard(self._writer.write, *item[1:])
            else:
                self._guard(self._writer.add_topic, item[1], item[2], item[3],
                            type_description_hash=item[4])
        self._guard(self._writer.finish)

    def _guard(self, function, *args, **kwargs) -> None:
        try:
            function(*args, **kwargs)
        except Exception as err:  # noqa: B902 - keep recording; report the first few
            self._errors += 1
            if self._errors <= 5:
                self._logger.error(f'bag write failed: {err}')


class RecorderNode(Node):
    """Record matching topics to a rosbag2 bag directory (MCAP storage).

    Usable in-process (add it to an executor beside other nodes, then call :meth:`close`) or
    through :func:`main`. Constructor arguments give the parameters' defaults; parameter
    overrides (``--ros-args -p output:=...``) win over them.

    Parameters: ``output`` (bag directory), ``topics`` (glob patterns), ``refresh_period`` [s]
    (topic discovery period), ``flush_period`` [s], ``chunk_size`` [bytes], ``queue_depth``
    (subscription history depth). With ``use_sim_time`` the receive stamps are ROS time
    (messages arriving before the first ``/clock`` are stamped with its first value).

    Args:
        output: Bag directory to create; ``./moor_bag_<timestamp>`` when None.
        topics: Topic patterns; ``/moor/**`` and ``/diagnostics`` when None.
        refresh_period: Topic discovery period [s].
        node_name: The node name.
        **kwargs: Passed to :class:`rclpy.node.Node` (e.g. ``parameter_overrides``).

    Raises:
        BagError: The bag directory cannot be created.
    """

    def __init__(self, output: Optional[str] = None, topics: Optional[Sequence[str]] = None,
                 refresh_period: Optional[float] = None, *, node_name: str = NODE_NAME,
                 **kwargs):
        super().__init__(node_name, **kwargs)
        self.declare_parameter(
            'output', output or default_output(),
            ParameterDescriptor(type=ParameterType.PARAMETER_STRING, read_only=True,
                                description='Bag directory to create (metadata.yaml + MCAP).'))
        self.declare_parameter(
            'topics', list(topics) if topics is not None else list(DEFAULT_TOPICS),
            ParameterDescriptor(type=ParameterType.PARAMETER_STRING_ARRAY,
                                description='Topic glob patterns (** crosses /, * does not); '
                                            '/clock only when named exactly.'))
        self.declare_parameter(
            'refresh_period', float(refresh_period or DEFAULT_REFRESH_PERIOD),
            ParameterDescriptor(type=ParameterType.PARAMETER_DOUBLE, read_only=True,
                                description='Topic discovery period [s].',
                                floating_point_range=[FloatingPointRange(
                                    from_value=0.05, to_value=60.0)]))
        self.declare_parameter(
            'flush_period', DEFAULT_FLUSH_PERIOD,
            ParameterDescriptor(type=ParameterType.PARAMETER_DOUBLE, read_only=True,
                                description='Longest time data waits before reaching the '
                                            'file [s] (bounds the loss on SIGKILL).',
                                floating_point_range=[FloatingPointRange(
                                    from_value=0.05, to_value=10.0)]))
        self.declare_parameter(
            'chunk_size', DEFAULT_CHUNK_SIZE,
            ParameterDescriptor(type=ParameterType.PARAMETER_INTEGER, read_only=True,
                                description='MCAP chunk size [bytes].',
                                integer_range=[IntegerRange(from_value=1024,
                                                            to_value=64 * 1024 * 1024)]))
        self.declare_parameter(
            'queue_depth', DEFAULT_QUEUE_DEPTH,
            ParameterDescriptor(type=ParameterType.PARAMETER_INTEGER, read_only=True,
                                description='History depth of each subscription.',
                                integer_range=[IntegerRange(from_value=1, to_value=100000)]))
        self._patterns = self._resolve_patterns(self.get_parameter('topics').value)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._lock = threading.RLock()
        self._closed = False
        self._topic_subs: Dict[str, object] = {}
        self._requested: Dict[str, tuple] = {}
        self._types: Dict[str, str] = {}
        self._ignored: Dict[str, str] = {}
        self._counts: Dict[str, int] = {}
        self._sim_backlog: List[tuple] = []

        try:
            self._writer = BagWriter(self.get_parameter('output').value,
                                     chunk_size=self.get_parameter('chunk_size').value,
                                     flush_period=self.get_parameter('flush_period').value)
        except BagError:
            super().destroy_node()
            raise
        self._writer_thread = _WriterThread(self._writer, self.get_logger())
        self._writer_thread.start()
        self.get_logger().info(f'Recording to {self._writer.path} '
                               f'(topics: {", ".join(self._patterns)})')
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._refresh_timer = self.create_timer(self.get_parameter('refresh_period').value,
                                                self._refresh, clock=steady)
        self._refresh()

    # -- public API ---------------------------------------------------------------------------

    @property
    def output(self):
        """The bag directory (a ``pathlib.Path``)."""
        return self._writer.path

    @property
    def recorded_topics(self) -> Dict[str, str]:
        """Topic name to type of every subscribed topic."""
        with self._lock:
            return dict(self._types)

    def matched_publishers(self) -> Dict[str, int]:
        """Return topic name to the number of publishers its subscription has matched.

        A publisher that counts this recorder's subscription may not yet be matched by it (DDS
        discovery runs both ways); what it publishes before is not received.
        """
        with self._lock:
            subs = dict(self._topic_subs)
        out = {}
        for name, sub in subs.items():
            try:
                out[name] = sub.get_publisher_count()
            except Exception:  # noqa: B902 - destroyed meanwhile (closing)
                out[name] = 0
        return out

    def message_counts(self) -> Dict[str, int]:
        """Return the number of messages received per recorded topic.

        After :meth:`close` these are exactly the counts in the bag.

        Returns:
            Topic name to count (subscribed topics without messages included).
        """
        with self._lock:
            if self._closed:
                return self._writer.message_counts()
            return dict(self._counts)

    def close(self, timeout: float = 30.0) -> None:
        """Stop recording and finish the bag (summary, indexes, final metadata.yaml).

        Safe to call more than once and after ``rclpy.shutdown()``.

        Args:
            timeout: Longest wait for the writer thread to drain [s].
        """
        with self._lock:
            if self._closed:
                return
            self._closed = True
            backlog, self._sim_backlog = self._sim_backlog, []
        for topic, data, publish_time in backlog:
            self._writer_thread.write(topic, data, 0, publish_time)
        try:
            self.destroy_timer(self._refresh_timer)
        except Exception:  # noqa: B902 - context already gone: nothing to stop
            pass
        with self._lock:
            subscriptions = list(self._topic_subs.values())
            self._topic_subs.clear()
        for subscription in subscriptions:
            try:
                self.destroy_subscription(subscription)
            except Exception:  # noqa: B902 - context already gone
                pass
        if not self._writer_thread.stop(timeout):
            self._final_logger().error('bag writer did not finish in time; finishing here')
            self._writer.finish()
        counts = self._writer.message_counts()
        self._final_logger().info(f'Recorded {sum(counts.values())} messages on '
                                  f'{len(counts)} topics to {self._writer.path}')

    def destroy_node(self):
        """Finish the bag, then destroy the node."""
        self.close()
        return super().destroy_node()

    # -- internals ----------------------------------------------------------------------------

    def _final_logger(self):
        # After a signal-driven shutdown the node's logger can no longer reach /rosout (and
        # would say so on stderr); a logger of our own still prints to the console.
        if self.context.ok():
            return self.get_logger()
        return rclpy.logging.get_logger(self.get_name() + '.bag')

    def _resolve_patterns(self, patterns) -> List[str]:
        namespace = self.get_namespace().rstrip('/')
        result = []
        for pattern in patterns:
            pattern = str(pattern).strip()
            if not pattern:
                continue
            result.append(pattern if pattern.startswith('/') else f'{namespace}/{pattern}')
        return result

    def _on_set_parameters(self, params: List[Parameter]) -> SetParametersResult:
        for param in params:
            if param.name == 'topics':
                values = param.value
                if not isinstance(values, (list, tuple)) or not all(
                        isinstance(v, str) for v in values):
                    return SetParametersResult(successful=False,
                                               reason='topics must be a list of strings')
        for param in params:
            if param.name == 'topics':
                self._patterns = self._resolve_patterns(param.value)
        return SetParametersResult(successful=True)

    def _wanted(self, topic: str) -> bool:
        if topic == moor_topics.CLOCK:
            return topic in self._patterns
        return any(topic_matches(pattern, topic) for pattern in self._patterns)

    @staticmethod
    def _request_for(infos) -> tuple:
        reliable = all(info.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                       for info in infos)
        latched = all(info.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                      for info in infos)
        return (ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)

    def _refresh(self) -> None:
        if self._closed:
            return
        try:
            names_and_types = self.get_topic_names_and_types()
        except Exception:  # noqa: B902 - shutting down
            return
        for name, types in names_and_types:
            if not types or name in self._ignored or not self._wanted(name):
                continue
            try:
                infos = [info for info in self.get_publishers_info_by_topic(name)
                         if info.topic_type in types]
            except Exception:  # noqa: B902 - shutting down
                return
            if not infos:
                continue
            request = self._request_for(infos)
            current = self._requested.get(name)
            if current is not None:
                # Only ever widen the request, so that a new best-effort or volatile
                # publisher is connected too.
                widened = (min(current[0], request[0], key=self._reliability_rank),
                           min(current[1], request[1], key=self._durability_rank))
                if widened != current:
                    self._subscribe(name, self._types[name], infos, widened)
                continue
            self._start_topic(name, types, infos, request)

    @staticmethod
    def _reliability_rank(policy) -> int:
        return 1 if policy == ReliabilityPolicy.RELIABLE else 0

    @staticmethod
    def _durability_rank(policy) -> int:
        return 1 if policy == DurabilityPolicy.TRANSIENT_LOCAL else 0

    def _start_topic(self, name: str, types: List[str], infos, request: tuple) -> None:
        msg_type = types[0]
        if len(types) > 1:
            self.get_logger().warning(f'{name} has several types {types}; recording {msg_type}')
        try:
            import_message_class(msg_type)
        except ImportError as err:
            self._ignored[name] = str(err)
            self.get_logger().warning(f'not recording {name}: cannot import {msg_type} ({err})')
            return
        type_hash = ''
        for info in infos:
            text = str(info.topic_type_hash)
            if info.topic_type == msg_type and text.startswith('RIHS'):
                type_hash = text
                break
        self._writer_thread.add_topic(name, msg_type, [info.qos_profile for info in infos
                                                       if info.topic_type == msg_type],
                                      type_hash or None)
        with self._lock:
            self._types[name] = msg_type
            self._counts.setdefault(name, 0)
        self._subscribe(name, msg_type, infos, request)

    def _subscribe(self, name: str, msg_type: str, infos, request: tuple) -> None:
        reliability, durability = request
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST,
                         depth=self.get_parameter('queue_depth').value,
                         reliability=reliability, durability=durability)
        with self._lock:
            if self._closed:
                return
            old = self._topic_subs.pop(name, None)
            if old is not None:
                self.destroy_subscription(old)
            self._topic_subs[name] = self.create_subscription(
                import_message_class(msg_type), name,
                functools.partial(self._on_message, name), qos, raw=True)
            self._requested[name] = request
        self.get_logger().info(
            f'{"Re-subscribed" if old is not None else "Subscribed"} to {name} [{msg_type}] '
            f'({reliability.name.lower()}, {durability.name.lower()}, '
            f'{len(infos)} publisher{"s" if len(infos) != 1 else ""})')

    def _on_message(self, topic: str, data: bytes, info) -> None:
        # The executor hands over one message per wait, and a wait costs far more than
        # recording a message, so a fast topic (thousands of messages per second) would spend
        # its time in the executor and outrun the subscription's queue. So the callback takes
        # what else is already waiting, hands it to the writer thread as one batch, and while
        # the topic keeps delivering (a pass found at least _COALESCE_MIN messages) it sleeps
        # _COALESCE_S and takes again, for at most _COALESCE_WINDOW_S before it returns to the
        # executor (timers, other topics). A slow topic never waits.
        if self._closed:
            return
        batch = [(data, info)]
        subscription = self._topic_subs.get(topic)
        try:
            if subscription is None:
                return
            with subscription.handle:
                take = subscription.handle.take_message
                msg_type = subscription.msg_type
                deadline = time.monotonic() + _COALESCE_WINDOW_S
                while True:
                    append = batch.append
                    for _ in range(_DRAIN_LIMIT):
                        taken = take(msg_type, True)
                        if taken is None:
                            break
                        append(taken)
                    more = len(batch) >= _COALESCE_MIN
                    self._hand_off(topic, batch)
                    batch = []
                    if not more or self._closed or time.monotonic() >= deadline:
                        return
                    time.sleep(_COALESCE_S)
        except Exception:  # noqa: B902 - the subscription was destroyed meanwhile
            pass
        finally:
            if batch:  # whatever was taken is recorded, even when a signal interrupts
                self._hand_off(topic, batch)

    def _hand_off(self, topic: str, batch) -> None:
        """Count and queue taken ``(data, info)`` pairs for the writer thread."""
        if self._closed:
            return
        if self.get_clock().ros_time_is_active:
            for data, info in batch:
                self._record(topic, data, info)
            return
        now = time.time_ns()
        items = []
        append = items.append
        for data, info in batch:
            info = info or _NO_INFO
            log_time = info.get('received_timestamp') or now
            append((data, log_time, info.get('source_timestamp') or log_time))
        with self._lock:
            self._counts[topic] = self._counts.get(topic, 0) + len(items)
        self._writer_thread.write_batch(topic, items)

    def _record(self, topic: str, data: bytes, info) -> None:
        """Record one message (the simulated-time path)."""
        if self._closed:
            return
        clock = self.get_clock()
        if clock.ros_time_is_active:
            log_time = clock.now().nanoseconds
            if log_time == 0:
                with self._lock:
                    if len(self._sim_backlog) < _MAX_SIM_BACKLOG:
                        self._sim_backlog.append((topic, data, None))
                        self._counts[topic] = self._counts.get(topic, 0) + 1
                return
            publish_time = log_time
            if self._sim_backlog:
                with self._lock:
                    backlog, self._sim_backlog = self._sim_backlog, []
                for item in backlog:
                    self._writer_thread.write(item[0], item[1], log_time, log_time)
        else:
            log_time = (info or {}).get('received_timestamp') or time.time_ns()
            publish_time = (info or {}).get('source_timestamp') or log_time
        with self._lock:
            self._counts[topic] = self._counts.get(topic, 0) + 1
        self._writer_thread.write(topic, data, log_time, publish_time)


def _parse_args(argv: List[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='moor_recorder',
        description='Record ROS topics to a rosbag2 bag directory (metadata.yaml + MCAP).')
    parser.add_argument('-o', '--output', default=None,
                        help='bag directory to create (default ./moor_bag_<timestamp>)')
    parser.add_argument('--topics', nargs='+', default=None, metavar='PATTERN',
                        help='topic glob patterns (default: /moor/** /diagnostics)')
    parser.add_argument('--refresh-period', type=float, default=None, metavar='S',
                        help='topic discovery period [s] (default 0.5)')
    return parser.parse_args(argv)


def _set_signal(sig, handler) -> None:
    try:
        signal.signal(sig, handler)
    except ValueError:  # not the main thread: leave signals alone
        pass


def main(args=None):
    """Run the recorder until SIGINT/SIGTERM, then finish the bag.

    Args:
        args: Full command line, program name first (``sys.argv`` when None), ROS arguments
            included.
    """
    argv = list(sys.argv if args is None else args)
    options = _parse_args(remove_ros_args(argv)[1:])
    rclpy.init(args=argv)
    if get_current_signal_handlers_options() not in (SignalHandlerOptions.SIGTERM,
                                                     SignalHandlerOptions.ALL):
        # rclpy normally turns SIGTERM into a shutdown itself; make sure it does.
        _set_signal(signal.SIGTERM, lambda *_: rclpy.try_shutdown())
    try:
        node = RecorderNode(options.output, options.topics, options.refresh_period)
    except BagError as err:
        sys.stderr.write(f'moor_recorder: error: {one_line(err)}\n')
        rclpy.try_shutdown()
        sys.exit(2)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:  # noqa: B902 - SIGTERM's shutdown raced the executor's wait set
        if node.context.ok():
            raise
    finally:
        # A second signal must not cut the finishing bag short.
        for sig in (signal.SIGINT, signal.SIGTERM):
            _set_signal(sig, signal.SIG_IGN)
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()

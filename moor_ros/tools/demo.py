# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor demo`: simulator + monitor + recorder in one process, faster than real time.

DDS stays on loopback (the package's Fast DDS profile) and on a random domain id unless the
user set ``FASTRTPS_DEFAULT_PROFILES_FILE`` / ``ROS_DOMAIN_ID``. The run is recorded into a
rosbag2 directory; on Ctrl-C or SIGTERM the bag is finished properly before exiting. If the
nodes cannot start, the new bag directory is removed again.

With ``field`` the simulator plays a real vessel (``sensors_only``, default noise) and the
given failures are injected at their simulated times (:mod:`moor_ros.tools.demo_field`).
"""

import collections
import math
import os
from pathlib import Path
import shutil
import signal
import sys
import threading
import time

from moor_ros.tools.outputs import OutputError

RECORDED = ['/moor/**', '/diagnostics', '/clock']
PUBLISH_RATE = 10.0  # [Hz] samples per simulated second


def prepare_output(output: str, force: bool) -> Path:
    """Check the bag directory can be written; with ``force`` remove an old bag there."""
    path = Path(output)
    if path.exists():
        if not force:
            raise OutputError(f'{output} exists; pass --force to replace it')
        looks_like_bag = path.is_dir() and (any(path.glob('*.mcap')) or
                                            (path / 'metadata.yaml').exists())
        if not looks_like_bag:
            raise OutputError(f'{output} exists and is not a bag directory; not replacing it')
        shutil.rmtree(path)
    if not path.parent.exists():
        raise OutputError(f'cannot write {output}: folder {path.parent} does not exist')
    try:  # a bag directory can be made there (checked before any node starts)
        path.mkdir()
        path.rmdir()
    except OSError as err:
        raise OutputError(f'cannot create bag directory {output}: {err.strerror}') from None
    return path


def _wait_until(predicate, timeout):
    deadline = time.monotonic() + timeout
    while not predicate() and time.monotonic() < deadline:
        time.sleep(0.05)


def _wait_for_quiet(recorder, timeout=10.0):
    """Wait until the recorder has taken every message in flight (its counts stop growing)."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        counts = sum(recorder.message_counts().values())
        if counts == last:
            return
        last = counts
        time.sleep(0.3)


def _matched(recorder, nodes, ours) -> bool:
    """Tell whether the recorder and our publishers have matched each other, both ways.

    Discovery runs both ways: a publisher that counts the recorder's subscription may not yet
    be matched by it, and what it publishes before that is not received (seen once in CI: 6000
    of 6001 states recorded; that run did not wait for this nor for :func:`_received`).
    """
    if not all(p.get_subscription_count() > 0 for node in nodes for p in node.publishers):
        return False
    matched = recorder.matched_publishers()
    return all(matched.get(topic, 0) >= n for topic, n in ours.items())


def _received(recorder, published) -> bool:
    """Tell whether the recorder has received every sample the simulator published."""
    counts = recorder.message_counts()
    return all(counts.get(topic, 0) >= n for topic, n in published.items())


def _spin(executor, stop):
    while not stop['done']:
        executor.spin_once(timeout_sec=0.05)


def _pause_at(pending, duration):
    """Return the simulator's ``end_time``.

    It pauses at its first sample at or after the next injection time (> 0), else it stops at
    the duration.
    """
    times = [math.ceil(i.at_s * PUBLISH_RATE - 1e-9) / PUBLISH_RATE for i in pending]
    return min([t for t in times if t > 0.0] + [float(duration)])


def _damage(condition) -> list:
    """Return the simulator's damage parameters for a condition."""
    from rclpy.parameter import Parameter
    return [Parameter(name, value=names or [''])  # [''], not []: a typed empty string array
            for name, names in condition.parameters().items()]


def _inject(simulator, injection, end_time):
    """Set the simulator's damage parameters to an injection's condition and next ``end_time``.

    Returns '' when accepted, else the reason.
    """
    from rclpy.parameter import Parameter
    result = simulator.set_parameters_atomically(
        _damage(injection.condition) + [Parameter('end_time', value=float(end_time))])
    return '' if result.successful else result.reason or 'refused'


def run_demo(scenario: str, overrides: dict, duration: float, output: str, time_scale: float,
             force: bool, perturbation=(), progress=sys.stderr, field: bool = False,
             failures=(), monitor_rate: float = 5.0) -> dict:
    """Run the three nodes until ``duration`` simulated seconds; returns the bag's summary.

    ``monitor_rate``: the monitor's ``update_rate`` and ``integrity_rate`` [Hz, simulated].

    With ``field`` the simulator runs ``sensors_only`` and the ``failures``
    (:class:`moor_ros.tools.demo_field.Injection`) are injected when the simulated time passes
    theirs; the summary gains ``integrity``.
    """
    from moor_ros.ros.dds import apply_loopback_environment, random_domain_id
    apply_loopback_environment()
    os.environ.setdefault('ROS_DOMAIN_ID', str(random_domain_id()))
    bag = prepare_output(output, force)
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from moor_ros.ros.monitor_node import MonitorNode
    from moor_ros.ros.recorder import RecorderNode
    from moor_ros.ros.simulator_node import SimulatorNode
    from moor_ros.tools.demo_field import integrity_summary, read_integrity_statuses
    from moor_ros.tools.report import read_run, summary

    at_start = [i for i in failures if i.at_s == 0.0]  # damage acting from t = 0
    pending = [i for i in failures if i.at_s > 0.0]
    injected = [(0.0, i.condition) for i in at_start]
    params = [Parameter('scenario', value=scenario), Parameter('time_scale', value=time_scale),
              Parameter('publish_rate', value=PUBLISH_RATE),
              Parameter('end_time', value=_pause_at(pending, duration)),
              Parameter('perturbation', value=list(perturbation) or ['']),
              Parameter('sensors_only', value=bool(field))]
    params += [Parameter(k, value=float(v)) for k, v in overrides.items()]
    params += _damage(at_start[-1].condition) if at_start else []
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    nodes = []
    stop = {'signal': None, 'done': False}

    def on_signal(signum, _frame):
        stop['signal'] = signum

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    start = time.monotonic()
    recording = None
    running = False
    refused = ''
    try:
        # The recorder spins in its own thread so that the simulator's work never starves its
        # subscriptions (a starved reliable reader stops receiving).
        recorder = RecorderNode(output=str(bag), topics=RECORDED, context=context)
        nodes.append(recorder)
        rec_executor = SingleThreadedExecutor(context=context)
        rec_executor.add_node(recorder)
        recording = threading.Thread(target=_spin, args=(rec_executor, stop), daemon=True)
        recording.start()
        time.sleep(1.0)  # the recorder's discovery runs every 0.5 s
        executor = SingleThreadedExecutor(context=context)
        simulator = SimulatorNode(parameter_overrides=params, context=context)
        nodes.append(simulator)
        monitor = MonitorNode(parameter_overrides=[Parameter('update_rate', value=monitor_rate),
                                                   Parameter('distance_rate',
                                                             value=min(1.0, monitor_rate)),
                                                   Parameter('integrity_rate',
                                                             value=monitor_rate)],
                              context=context)
        nodes.append(monitor)
        ours = collections.Counter(p.topic_name for node in (simulator, monitor)
                                   for p in node.publishers)
        _wait_until(lambda: _matched(recorder, (simulator, monitor), ours), 10.0)
        executor.add_node(simulator)
        executor.add_node(monitor)
        running = True
        shown = -1.0
        wall_limit = 120.0 + 20.0 * duration / time_scale
        while (simulator.sim_time < duration - 1e-9 and simulator.failure is None
               and stop['signal'] is None and time.monotonic() - start < wall_limit
               and not refused):
            executor.spin_once(timeout_sec=0.05)
            while pending and simulator.sim_time >= pending[0].at_s - 1e-9:
                injection = pending.pop(0)
                refused = _inject(simulator, injection, _pause_at(pending, duration))
                if refused:
                    refused = f'{injection.added.label} at {injection.at_s:g} s refused: {refused}'
                    break
                injected.append((simulator.sim_time, injection.condition))
            if progress is not None and simulator.sim_time - shown >= duration / 20.0:
                shown = simulator.sim_time
                progress.write(f'\rmoor demo: {min(shown, duration):7.1f} / {duration:g} s '
                               f'simulated, region {monitor.last[0] if monitor.last else "-"}')
                progress.flush()
        executor.remove_node(simulator)
        for _ in range(20):  # the monitor's last update
            executor.spin_once(timeout_sec=0.01)
        _wait_until(lambda: _received(recorder, simulator.published_counts()), 30.0)
        _wait_for_quiet(recorder)
        if progress is not None:
            progress.write('\n')
        failure = simulator.failure or refused
        interrupted = stop['signal']
    finally:
        stop['done'] = True
        if recording is not None:
            recording.join(timeout=10.0)
        for node in reversed(nodes):
            if hasattr(node, 'close'):
                node.close()
            node.destroy_node()
        rclpy.try_shutdown(context=context)
        for s, handler in previous.items():
            signal.signal(s, handler)
        if not running:  # the nodes could not start: leave no empty bag behind
            shutil.rmtree(bag, ignore_errors=True)
    doc = summary(read_run(bag))
    if field:
        doc['integrity'] = integrity_summary(injected, read_integrity_statuses(bag))
    doc.update({'bag': str(bag), 'wall_s': time.monotonic() - start,
                'scenario': scenario, 'requested_s': duration})
    if failure:
        doc['failure'] = failure
    if interrupted:
        doc['interrupted'] = signal.Signals(interrupted).name
    return doc

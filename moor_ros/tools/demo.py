# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor demo`: simulator + monitor + recorder in one process, faster than real time.

DDS stays on loopback (the package's Fast DDS profile) and on a random domain id unless the
user set ``FASTRTPS_DEFAULT_PROFILES_FILE`` / ``ROS_DOMAIN_ID``. The run is recorded into a
rosbag2 directory; on Ctrl-C or SIGTERM the bag is finished properly before exiting.
"""

import os
from pathlib import Path
import shutil
import signal
import sys
import time

from moor_ros.tools.outputs import OutputError

RECORDED = ['/moor/**', '/diagnostics', '/clock']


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
    return path


def run_demo(scenario: str, overrides: dict, duration: float, output: str, time_scale: float,
             force: bool, perturbation=(), progress=sys.stderr) -> dict:
    """Run the three nodes until ``duration`` simulated seconds; returns the bag's summary."""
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
    from moor_ros.tools.report import read_run, summary

    params = [Parameter('scenario', value=scenario), Parameter('time_scale', value=time_scale),
              Parameter('perturbation', value=list(perturbation) or [''])]
    params += [Parameter(k, value=float(v)) for k, v in overrides.items()]
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    nodes = []
    stop = {'signal': None}

    def on_signal(signum, _frame):
        stop['signal'] = signum

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    start = time.monotonic()
    try:
        recorder = RecorderNode(output=str(bag), topics=RECORDED, context=context)
        nodes.append(recorder)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(recorder)
        for _ in range(20):  # let the recorder's discovery timer run before data flows
            executor.spin_once(timeout_sec=0.01)
        simulator = SimulatorNode(parameter_overrides=params, context=context)
        nodes.append(simulator)
        monitor = MonitorNode(parameter_overrides=[Parameter('update_rate', value=5.0)],
                              context=context)
        nodes.append(monitor)
        executor.add_node(simulator)
        executor.add_node(monitor)
        shown = -1.0
        wall_limit = 120.0 + 20.0 * duration / time_scale
        while (simulator.sim_time < duration and simulator.failure is None
               and stop['signal'] is None and time.monotonic() - start < wall_limit):
            executor.spin_once(timeout_sec=0.05)
            if progress is not None and simulator.sim_time - shown >= duration / 20.0:
                shown = simulator.sim_time
                progress.write(f'\rmoor demo: {min(shown, duration):7.1f} / {duration:g} s '
                               f'simulated, region {monitor.last[0] if monitor.last else "-"}')
                progress.flush()
        for _ in range(40):  # let the last messages reach the recorder
            executor.spin_once(timeout_sec=0.01)
        if progress is not None:
            progress.write('\n')
        failure = simulator.failure
        interrupted = stop['signal']
    finally:
        for node in reversed(nodes):
            if hasattr(node, 'close'):
                node.close()
            node.destroy_node()
        rclpy.try_shutdown(context=context)
        for s, handler in previous.items():
            signal.signal(s, handler)
    doc = summary(read_run(bag))
    doc.update({'bag': str(bag), 'wall_s': time.monotonic() - start,
                'scenario': scenario, 'requested_s': duration})
    if failure:
        doc['failure'] = failure
    if interrupted:
        doc['interrupted'] = signal.Signals(interrupted).name
    return doc

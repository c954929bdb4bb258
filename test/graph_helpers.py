# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Helpers for tests that start nodes as processes and listen on the graph (loopback DDS)."""

import contextlib
import signal
import subprocess
import sys
import threading
import time
import warnings

from diagnostic_msgs.msg import DiagnosticArray
from moor_ros.ros import topics
from moor_ros.ros.dds import loopback_environment
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64, Float64MultiArray, String


def node_process(module, *ros_args, log=None):
    """Start ``python -m module --ros-args ...`` with the loopback environment."""
    cmd = [sys.executable, '-m', module]
    if ros_args:
        cmd += ['--ros-args', *ros_args]
    return subprocess.Popen(cmd, env=loopback_environment(), stdout=log or subprocess.DEVNULL,
                            stderr=subprocess.STDOUT if log else subprocess.DEVNULL)


def stop(proc, sig=signal.SIGINT, timeout=20.0):
    """Stop a process this test started, by PID: signal, wait, then kill."""
    if proc.poll() is None:
        proc.send_signal(sig)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=timeout)
    return proc.returncode


@contextlib.contextmanager
def processes(*procs):
    """Stop every process on exit, whatever happened."""
    try:
        yield procs
    finally:
        for proc in procs:
            stop(proc)


@contextlib.contextmanager
def closing(thing):
    """``thing`` in a with-block, its ``close()`` called on the way out, whatever happened."""
    try:
        yield thing
    finally:
        thing.close()


TEARDOWN_TIMEOUT = 30.0  # [s] for a test node's DDS teardown (see teardown)


def teardown(context, executor=None, nodes=(), what='a test node', timeout=TEARDOWN_TIMEOUT):
    """Shut ``executor`` down, destroy ``nodes`` and shut ``context`` down, bounded in time.

    Fast DDS once hung for good while destroying a publisher (the suite then waited on that
    worker): the teardown runs in a thread of its own and a hang past ``timeout`` [s] is a
    warning rather than a stuck run (the teardown is not what a test checks). A node that is
    None (never made) is left out. Returns whether the teardown finished.
    """
    def run():
        if executor is not None:
            for node in nodes:
                if node is not None:
                    executor.remove_node(node)
            executor.shutdown()
        for node in nodes:
            if node is not None:
                node.destroy_node()
        rclpy.try_shutdown(context=context)

    thread = threading.Thread(target=run, name=f'teardown of {what}', daemon=True)
    thread.start()
    thread.join(timeout)
    if thread.is_alive():
        warnings.warn(f'{what} did not finish its DDS teardown in {timeout:g} s')
        return False
    return True


def spin_until(executor, predicate, timeout, step=0.05):
    """Spin until predicate() is true or timeout [s] passes; returns predicate()."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        executor.spin_once(timeout_sec=step)
    return predicate()


class Listener:
    """A test node recording what the simulator and monitor publish (loopback DDS)."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('moor_test_listener', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.odom, self.regions, self.margins, self.scenarios = [], [], [], []
        self.distances, self.diagnostics = [], []  # (wall receive time, message)
        self.margin_times = []  # wall receive times of the margins
        ns = topics.NAMESPACE
        self.node.create_subscription(Odometry, f'{ns}/{topics.VESSEL_ODOM}',
                                      self.odom.append, topics.RELIABLE_10)
        self.node.create_subscription(String, f'{ns}/{topics.REGION}',
                                      lambda m: self.regions.append(m.data), topics.LATCHED)
        self.node.create_subscription(Float64, f'{ns}/{topics.MARGIN}', self._on_margin,
                                      topics.RELIABLE_10)
        self.node.create_subscription(
            Float64MultiArray, f'{ns}/{topics.DISTANCES}',
            lambda m: self.distances.append((time.monotonic(), m)), topics.RELIABLE_10)
        self.node.create_subscription(
            DiagnosticArray, topics.DIAGNOSTICS,
            lambda m: self.diagnostics.append((time.monotonic(), m)), topics.RELIABLE_10)
        self.node.create_subscription(String, f'{ns}/{topics.SCENARIO}',
                                      lambda m: self.scenarios.append(m.data), topics.LATCHED)
        self.params = self.node.create_client(SetParameters,
                                              f'{ns}/moor_simulator/set_parameters')

    def _on_margin(self, msg):
        self.margins.append(msg.data)
        self.margin_times.append(time.monotonic())

    def spin_until(self, predicate, timeout):
        return spin_until(self.executor, predicate, timeout)

    def set_double(self, name, value):
        return self.set_value(name, ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                   double_value=value))

    def set_value(self, name, value: ParameterValue):
        """Set one simulator parameter; returns the SetParametersResult."""
        assert self.spin_until(self.params.service_is_ready, 30.0)
        request = SetParameters.Request(parameters=[ParameterMsg(name=name, value=value)])
        future = self.params.call_async(request)
        assert self.spin_until(future.done, 30.0)
        return future.result().results[0]

    def close(self):
        teardown(self.context, self.executor, [self.node], 'the test listener')

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Helpers for tests that start nodes as processes and listen on the graph (loopback DDS)."""

import contextlib
import signal
import subprocess
import sys
import time

from moor_ros.ros.dds import loopback_environment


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


def spin_until(executor, predicate, timeout, step=0.05):
    """Spin until predicate() is true or timeout [s] passes; returns predicate()."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        executor.spin_once(timeout_sec=step)
    return predicate()


# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Test-wide set-up: every test (and every process it starts) stays on loopback DDS.

This runs at import time, before any test module imports rclpy, so the middleware reads the
loopback-only Fast DDS profile and a ``ROS_DOMAIN_ID`` of this run's own.

The domain id: a value already set by the user or by colcon is kept; otherwise a random one in
[101, 232] is chosen, above the [1, 100] of :func:`moor_ros.ros.dds.random_domain_id` that the
package gives the child processes it starts, so that those never land on a test run's domain.

Under pytest-xdist every worker is a process of its own, started by the controlling process
with the controller's environment (so with its domain id). Two workers sharing a domain would
see each other's nodes and topics, so the controller gives worker N (``gwN``) the domain
``base + N``, wrapped into [101, 232] for a chosen base, into [1, 232] for the user's value
(Fast DDS accepts 0 to 232; worker 0 keeps the base). A worker sets its domain id before
collection, i.e. before any test module is imported; the nodes its tests start inherit it.
"""

import fcntl
import os
import shutil
import signal
import tempfile

from moor_ros.ros.dds import apply_loopback_environment
import pytest

DOMAIN_ENV = 'ROS_DOMAIN_ID'
MAX_DOMAIN_ID = 232  # Fast DDS: the ports of higher domain ids do not fit in 16 bits
OWN_DOMAINS = range(101, MAX_DOMAIN_ID + 1)  # above random_domain_id()'s [1, 100]
WORKER_INPUT_KEY = 'moor_ros_domain_id'
LOCK_INPUT_KEY = 'moor_ros_lock_folder'

apply_loopback_environment()
_OWN_DOMAIN = not os.environ.get(DOMAIN_ENV)
if _OWN_DOMAIN:
    os.environ[DOMAIN_ENV] = str(
        OWN_DOMAINS[int.from_bytes(os.urandom(4), 'little') % len(OWN_DOMAINS)])


def _worker_domain(base, worker_id):
    """Return the domain id of xdist worker ``worker_id`` (``gwN``) on a run based at ``base``.

    Args:
        base: The run's domain id (the controller's ``ROS_DOMAIN_ID``).
        worker_id: The xdist worker id, ``gw`` followed by its index N.

    Returns:
        ``base + N``, wrapped into [101, 232] when the base was chosen here, into [1, 232]
        when it is the user's (worker 0 keeps the user's value, whatever it is).
    """
    index = int(worker_id[len('gw'):])
    if index == 0:
        return base
    low = OWN_DOMAINS.start if _OWN_DOMAIN else 1
    return low + (base - low + index) % (MAX_DOMAIN_ID + 1 - low)


# The folder of the xdist run's test locks (see pytest_runtest_protocol), None without xdist.
_lock_folder = None


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node):
    """Give each xdist worker a domain id of its own and the run's lock folder (controller)."""
    global _lock_folder
    if _lock_folder is None:
        _lock_folder = tempfile.mkdtemp(prefix='moor_ros_xdist_')
    node.workerinput[WORKER_INPUT_KEY] = str(
        _worker_domain(int(os.environ[DOMAIN_ENV]), node.workerinput['workerid']))
    node.workerinput[LOCK_INPUT_KEY] = _lock_folder


def pytest_configure(config):
    """In an xdist worker, move to the domain id the controller gave this worker."""
    global _lock_folder
    workerinput = getattr(config, 'workerinput', None)
    if workerinput and WORKER_INPUT_KEY in workerinput:
        os.environ[DOMAIN_ENV] = workerinput[WORKER_INPUT_KEY]
        _lock_folder = workerinput[LOCK_INPUT_KEY]


def pytest_unconfigure(config):
    """In the xdist controller, remove the run's lock folder."""
    if getattr(config, 'workerinput', None) is None and _lock_folder is not None:
        shutil.rmtree(_lock_folder, ignore_errors=True)


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_protocol(item, nextitem):
    """Under xdist, run a test marked ``exclusive`` with no other test running alongside it.

    Every test holds the run's lock while it runs (set-up and teardown included): shared, or
    exclusive for an ``exclusive`` test. A test waiting for the exclusive lock holds the
    turnstile meanwhile, so that the other workers cannot start a test and keep it waiting.
    The wait comes before the test's own timeout starts (tryfirst: the outermost wrapper).
    """
    if _lock_folder is None:
        return (yield)
    mode = fcntl.LOCK_EX if item.get_closest_marker('exclusive') else fcntl.LOCK_SH
    with open(os.path.join(_lock_folder, 'turnstile'), 'a') as turnstile, \
            open(os.path.join(_lock_folder, 'tests'), 'a') as lock:
        fcntl.flock(turnstile, fcntl.LOCK_EX)
        try:
            fcntl.flock(lock, mode)
        finally:
            fcntl.flock(turnstile, fcntl.LOCK_UN)
        try:
            return (yield)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


# Scheduling under pytest-xdist (setup.cfg runs it with --dist loadgroup): the tests of an
# ``xdist_group`` run one after the other on one worker. A module whose module-scoped fixture is
# costly (a colcon build, a 600 s demo, Dask clusters) is a group, so that the fixture runs
# once; the ROS end-to-end tests that assert rates, throughput or losses are one group,
# ``ros_realtime``, so that they never run alongside each other. xdist hands out the work units
# (a group, or one test) in the order of the collection, which setup.cfg keeps: the workers'
# collection is sorted here, longest unit first (the durations of test/durations.txt, summed
# over a group), so that no long unit is left to the end while the other worker is idle. A test
# that file does not name counts as UNKNOWN_S. The load tests (``ros_load``, marked
# ``exclusive``: they need the whole machine, as in a serial run) come last, when the other
# workers have little left to do and would soon be idle anyway.
DURATIONS = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'durations.txt')
UNKNOWN_S = 0.5  # [s] the expected duration of a test durations.txt does not name
GROUPS_LAST = ('ros_load',)


def _group(item):
    """Return the name of ``item``'s ``xdist_group``, or None."""
    mark = item.get_closest_marker('xdist_group')
    if mark is None:
        return None
    return mark.args[0] if mark.args else mark.kwargs.get('name')


def read_durations(path=DURATIONS) -> dict:
    """Return {test node id: seconds} from ``path`` (lines ``SECONDS NODEID``; # comments)."""
    durations = {}
    try:
        with open(path) as handle:
            for line in handle:
                line = line.split('#', 1)[0].strip()
                if line:
                    seconds, nodeid = line.split(None, 1)
                    durations[nodeid] = durations.get(nodeid, 0.0) + float(seconds)
    except OSError:
        pass  # no file: the collection order stays
    return durations


def schedule(items, durations):
    """Sort ``items`` (in place) for xdist: longest unit first, ``GROUPS_LAST`` at the end.

    A unit is a group (its tests stay in their order) or one test; units of equal length
    keep the order of the collection.
    """
    units = [_group(item) or item.nodeid for item in items]
    total, first = {}, {}
    for k, (item, unit) in enumerate(zip(items, units)):
        total[unit] = total.get(unit, 0.0) + durations.get(item.nodeid, UNKNOWN_S)
        first.setdefault(unit, k)
    keys = {id(item): (unit in GROUPS_LAST, -total[unit], first[unit])
            for item, unit in zip(items, units)}
    items.sort(key=lambda item: keys[id(item)])


def pytest_collection_modifyitems(config, items):
    """In an xdist worker, put the longest units first and the load tests last."""
    if getattr(config, 'workerinput', None) is not None:
        schedule(items, read_durations())


SIGNAL_HANDLERS = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
"""The handlers the test process started with."""


@pytest.fixture(autouse=True)
def signal_handlers_restored():
    """Give every test the SIGINT and SIGTERM handlers the test process started with, unblocked.

    Code run in-process can leave other handlers: a node's ``main()`` (the recorder ignores a
    second signal while it finishes its bag), a local Dask cluster's preload, a C library that
    blocks signals in the thread that calls it. An ignored or blocked SIGINT is inherited by
    every child process a later test starts, which then never sees Ctrl-C: the Ctrl-C tests'
    children ran on to the end in the full suite.
    """
    for sig, handler in SIGNAL_HANDLERS.items():
        if handler is not None:  # always: a C library may have changed it behind Python
            signal.signal(sig, handler)
    # a blocked signal stays blocked in every child started from this thread, too
    signal.pthread_sigmask(signal.SIG_UNBLOCK, tuple(SIGNAL_HANDLERS))
    yield


def default_signals():
    """Give a child process (``preexec_fn``) default SIGINT/SIGTERM, none blocked.

    Whatever the test process inherited or was left with, the Ctrl-C tests' children must see
    the signal the way a user's shell gives it.
    """
    for sig in SIGNAL_HANDLERS:
        signal.signal(sig, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_SETMASK, ())

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Sweeps on Dask distributed: the one way `moor catastrophe` and `moor sensitivity` run.

This process, the client, plans the sets, submits their tasks (grid column 0, a grid row, the
crossings along a row of grid edges, a boundary trace: :mod:`moor_ros.model.catastrophe.plan`),
assembles the results as they arrive and writes every output file. The tasks run on the
workers of a Dask cluster: by default a :class:`distributed.LocalCluster` of worker processes
started here for the run (bound to 127.0.0.1, no dashboard, one thread and one BLAS thread per
process, no statistical profiler); with ``--scheduler ADDRESS`` or ``DASK_SCHEDULER_ADDRESS``, an
existing cluster.

What parallelism cannot change: every task is a pure function of its inputs, and the planner's
merge does not depend on the order of arrival, so a set is the same, bit for bit, in process, on
one local worker or on a cluster (of machines with the same moor_ros, numpy and scipy). A
worker that dies costs time only: the scheduler runs its tasks again on another worker (up to
``distributed.scheduler.allowed-failures`` times, 3 by default). A task that raises ends the
sweep with a one-line :class:`SweepError` naming the set, the task and the grid point. Ctrl-C
cancels the outstanding tasks; the sets finished by then are kept by the caller.

distributed is imported only when a sweep starts, so `moor --help` and refused input stay fast.
"""

import contextlib
import logging
import os
import re
import signal
import threading
import time
import uuid

from moor_ros.model.errors import one_line, SweepError, TaskError

SCHEDULER_VARIABLE = 'DASK_SCHEDULER_ADDRESS'
LOCAL_HOST = '127.0.0.1'
MAX_WORKERS = 64
ONE_BLAS_THREAD = {'OMP_NUM_THREADS': '1', 'OPENBLAS_NUM_THREADS': '1', 'MKL_NUM_THREADS': '1'}
WORKER_WAIT_S = 60.0  # how long a sweep waits for the first worker of an existing cluster [s]
THREADS_REFRESH_S = 2.0  # how often the cluster's thread count is asked for again [s]
_ADDRESS = re.compile(r'^((tcp|tls)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9.-]+):[0-9]{1,5}$')


def machine_workers() -> int:
    """Return the CPUs this process may run on.

    A default local cluster has as many workers, at most :data:`MAX_WORKERS`.
    """
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def choose_cluster(workers, scheduler, environ=None) -> tuple:
    """Check ``--workers`` / ``--scheduler`` before anything starts.

    Args:
        workers: ``--workers`` (None: the machine's CPUs when the cluster is local).
        scheduler: ``--scheduler`` (None: ``DASK_SCHEDULER_ADDRESS`` if set, else local).
        environ: the environment to read (default ``os.environ``).

    Returns:
        ``(workers, None)`` for a local cluster of that many processes, or
        ``(None, address)`` for an existing cluster.
    """
    environ = os.environ if environ is None else environ
    option = '--scheduler'
    if scheduler is None and environ.get(SCHEDULER_VARIABLE, '').strip():
        scheduler, option = environ[SCHEDULER_VARIABLE].strip(), SCHEDULER_VARIABLE
    if scheduler is not None:
        if not _ADDRESS.match(scheduler):
            raise SweepError(f'{option} {scheduler!r}: expected PROTOCOL://HOST:PORT, e.g. '
                             f'tcp://10.0.0.5:8786')
        if workers is not None:
            raise SweepError(f'--workers sizes the local cluster: drop it with {option} '
                             f'(the cluster at {scheduler} has its own workers)')
        return None, scheduler if '://' in scheduler else f'tcp://{scheduler}'
    workers = min(machine_workers(), MAX_WORKERS) if workers is None else workers
    if not 1 <= workers <= MAX_WORKERS:
        raise SweepError(f'--workers {workers}: must lie in 1..{MAX_WORKERS}')
    return workers, None


EVENT_LOOP_LOGGERS = ('asyncio', 'tornado', 'tornado.application', 'tornado.general')
"""The event loop's loggers under a local cluster's Dask: ``silence_logs`` covers only
``distributed``'s, and these log a callback's error at shutdown with its traceback."""


def dask_setup(worker):
    """Set up a local Dask worker: Ctrl-C belongs to the client, the log to the cluster.

    The Dask preload hook of the local workers: the client cancels the tasks and stops the
    cluster, and the event loop's loggers are silenced below CRITICAL like Dask's own
    (``worker``: the Dask worker, unused).
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    for name in EVENT_LOOP_LOGGERS:
        logging.getLogger(name).setLevel(logging.CRITICAL)


@contextlib.contextmanager
def _event_loop_logs_silenced():
    """Silence :data:`EVENT_LOOP_LOGGERS` below CRITICAL in this process, then restore them."""
    loggers = [logging.getLogger(name) for name in EVENT_LOOP_LOGGERS]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


@contextlib.contextmanager
def sweep_client(workers: int = None, scheduler: str = None):
    """Return a :class:`distributed.Client` for sweeps; a local cluster is stopped on leaving.

    Args:
        workers: worker processes of a new local cluster (when ``scheduler`` is None).
        scheduler: address of an existing cluster's scheduler (see :func:`choose_cluster`).

    Raises:
        SweepError: the scheduler cannot be reached, or has no worker within
            :data:`WORKER_WAIT_S`.
    """
    import dask
    from distributed import Client, LocalCluster
    environ = dict(dask.config.get('distributed.nanny.pre-spawn-environ', {}), **ONE_BLAS_THREAD)
    with contextlib.ExitStack() as stack:  # leaving it closes the client, then the cluster
        # no statistical profiler in the workers: sampling the task's Python stack 100 times a
        # second slowed these pure-Python tasks by about 10 %
        with dask.config.set({'distributed.nanny.pre-spawn-environ': environ,
                              'distributed.worker.profile.enabled': False}):
            if scheduler is None:
                # no dashboard; the scheduler's health/metrics HTTP endpoint (which Dask starts
                # anyway, on port 8787 unless told) on a free loopback port. The cluster's own
                # log is silenced below CRITICAL: on Ctrl-C a worker's heartbeat in flight when
                # the scheduler stops is logged as an ERROR with a traceback (a shutdown race
                # seen on a loaded machine), and a failed task or a lost worker reaches the
                # user anyway, as a one-line error through its future (the event loop's
                # loggers too: here, and in the workers by dask_setup)
                stack.enter_context(_event_loop_logs_silenced())
                cluster = stack.enter_context(LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, host=LOCAL_HOST,
                    dashboard_address=None,
                    scheduler_kwargs={'dashboard_address': f'{LOCAL_HOST}:0'},
                    silence_logs=logging.CRITICAL, preload=[__name__]))
                client = stack.enter_context(Client(cluster))
            else:
                client = stack.enter_context(_connect(Client, scheduler))
        yield client


def _connect(client_class, scheduler):
    try:
        client = client_class(scheduler)
    except (OSError, TimeoutError, ValueError) as err:
        raise SweepError(f'scheduler {scheduler}: cannot connect: {one_line(err)}') from None
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except (OSError, TimeoutError):
        client.close()
        raise SweepError(f'scheduler {scheduler}: no worker joined within '
                         f'{WORKER_WAIT_S:g} s') from None
    return client


def run_planners(client, planners, accept, report=None):
    """Run every planner's tasks on the cluster until all planners are done.

    Tasks are submitted as soon as a planner releases them, earlier sets first (Dask priority);
    a planner's speculative task only when the cluster has an idle thread. Results are handed
    to ``accept(outcome)`` here, in the order they arrive (the planners do not depend on it);
    a task that became unneeded is cancelled.

    Args:
        client: a :class:`distributed.Client`.
        planners: :class:`~moor_ros.model.catastrophe.plan.SetPlanner` s; a task's
            ``set_index`` is its planner's position in the list.
        accept: called with ``(task, result, evaluations, restarts, seconds)`` of each task.
        report: called after each result (a progress bar), or None.

    Raises:
        SweepError: a task raised (the message names the set, task and grid point).
        KeyboardInterrupt: Ctrl-C; every outstanding task has been cancelled.
    """
    from distributed import as_completed
    from moor_ros.model.catastrophe.plan import run_task
    running = {}  # future key -> (future, task)
    # on this client's loop, not the default client's: another client may be the default
    arrivals = as_completed(loop=client.loop, with_results=True, raise_errors=False)
    threads = _Threads(client)

    def submit(task, priority):
        future = client.submit(run_task, task, key=f'moor-{task.kind}-{uuid.uuid4().hex}',
                               priority=priority, pure=False)
        running[future.key] = (future, task)
        arrivals.add(future)

    def feed():
        for planner in planners:
            for task in planner.pending():
                submit(task, -task.set_index)
        if len(running) < threads.count():  # an idle thread: take a gamble
            for planner in planners:
                gamble = planner.speculative()
                if gamble:
                    submit(gamble[0], -len(planners) - gamble[0].set_index)
                    break

    try:
        feed()
        while running:
            future, result = next(arrivals)
            entry = running.pop(future.key, None)
            if entry is None:
                continue  # cancelled as unneeded
            if future.status != 'finished':
                raise SweepError(_failure(entry[1], result))
            accept(result)
            for key, (other, task) in list(running.items()):
                if planners[task.set_index].stale(task):
                    other.cancel()
                    del running[key]
            feed()
            if report is not None:
                report()
        if not all(p.done for p in planners):
            raise SweepError('sweep stalled with nothing to run')  # a planner bug, not input
    finally:
        if running:
            client.cancel([future for future, _ in running.values()])


def map_ordered(client, function, jobs, names) -> list:
    """``function(job)`` for every job on the cluster, the results in the jobs' order.

    Args:
        client: a :class:`distributed.Client`.
        function: a picklable function of one job.
        jobs: the jobs.
        names: what each job is, for the error message if it raises.

    Raises:
        SweepError: a job raised. KeyboardInterrupt: Ctrl-C (outstanding jobs cancelled).
    """
    futures = [client.submit(function, job, key=f'moor-job-{uuid.uuid4().hex}', pure=False,
                             priority=-k) for k, job in enumerate(jobs)]
    try:
        out = []
        for future, name in zip(futures, names):
            try:
                out.append(future.result())
            except Exception as err:  # noqa: B902 - whatever a job raised, in one line
                raise SweepError(f'{name}: failed: {one_line(err, named=True)}') from None
        return out
    finally:
        client.cancel([future for future in futures if not future.done()])


class _Threads:
    """The cluster's worker thread count, asked for at most every :data:`THREADS_REFRESH_S`."""

    def __init__(self, client):
        self.client = client
        self.asked = -THREADS_REFRESH_S
        self.value = 0

    def count(self) -> int:
        now = time.monotonic()
        if now - self.asked >= THREADS_REFRESH_S:
            self.value = sum(self.client.nthreads().values())
            self.asked = now
        return self.value


def _failure(task, error) -> str:
    """Return one line for a failed task.

    Its own message (it names the grid point) or the cluster's (a worker that died too often, a
    worker without moor_ros), prefixed with the task.
    """
    from moor_ros.model.catastrophe.plan import describe
    exc = error[1] if isinstance(error, tuple) else error
    if isinstance(exc, TaskError):
        return one_line(exc)
    return f'{describe(task)}: failed: {one_line(exc, named=True)}'

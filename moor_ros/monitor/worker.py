# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""A model computation in a worker process of its own, fed by a thread of the node.

The process is supervised: when it ends (killed, crashed), the thread restarts it after a
backoff (:data:`RESTART_BACKOFF`) and hands it the job it lost again (a job that ended the
process :data:`MAX_LOST` times is reported as failed instead). Until the new process runs,
:attr:`ModelWorker.down` says why, for the status of what it computes.
"""

import multiprocessing
import signal
import threading
import time

from moor_ros.model.errors import one_line

RESTART_BACKOFF = (1.0, 2.0, 5.0, 10.0, 30.0)  # [s] waits before the n-th restart in a row
WATCH_INTERVAL = 1.0  # [s] how often an idle worker's process is looked at
HEALTHY_AFTER = 60.0  # [s] a process alive this long (or answering) resets the backoff
MAX_LOST = 3  # a job whose computation ended the process this many times is given up


def exit_text(code) -> str:
    """Say how a process ended from its exit code (negative: the signal)."""
    if code is None:
        return 'still running'
    if code < 0:
        try:
            return f'killed by {signal.Signals(-code).name}'
        except ValueError:
            return f'killed by signal {-code}'
    return f'exit code {code}'


class ModelWorker:
    """Runs model jobs in a process of its own, the newest job only.

    One job at a time; its own process means no contention with the node for Python's lock.

    A thread of the node hands each job to the process over a pipe and waits for the answer
    (waiting releases the lock), then calls ``done(context, payload, elapsed)``. The process is
    started with ``spawn`` (never a fork of a process with DDS threads), runs ``serve`` (a model
    function answering ``('done' | 'failed' | 'cancelled', payload, elapsed)`` per job; ``None``
    ends it), imports the model only, and ends when the node closes the pipe or is gone. A
    process that ends otherwise is restarted (see the module).

    Args:
        serve: the model's loop, e.g. :func:`moor_ros.model.catastrophe.distances.serve`.
        done: called with (context, payload, elapsed [s]) from the worker's thread.
        logger: the node's logger.
        name: what the process and thread are called.
        failed: called with (context, reason) when a job failed (default: a warning).
    """

    def __init__(self, serve, done, logger, name: str, failed=None):
        self._done, self._logger, self._name = done, logger, name
        self._failed = failed
        self._serve = serve
        self._lock = threading.Lock()
        self._send_lock = threading.Lock()
        self._life_lock = threading.Lock()  # a process is started or ended under it: see close
        self._job = None
        self._busy = False
        self._wake = threading.Event()
        self._closing = threading.Event()
        self._spawn = multiprocessing.get_context('spawn')
        self.down = None  # why the process is not there (restarting), or None
        self.restarts = 0
        self._in_a_row = 0  # restarts since the process was last healthy
        self._lost = 0  # times the job in hand ended the process
        self._start_process()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def _start_process(self):
        self._pipe, child = self._spawn.Pipe()
        self._process = self._spawn.Process(target=self._serve, args=(child,), daemon=True,
                                            name=self._name)
        self._process.start()
        self._started = time.monotonic()
        child.close()

    @property
    def pid(self) -> int:
        """The worker process's id (the present one)."""
        return self._process.pid

    @property
    def busy(self) -> bool:
        """A job is waiting or running."""
        with self._lock:
            return self._busy or self._job is not None

    def submit(self, context, job):
        """Queue ``job`` with a ``context`` handed back to ``done``.

        ``job`` is what ``serve`` receives; it replaces a job not yet started.
        """
        with self._lock:
            self._job = (context, job)
            self._lost = 0
        self._wake.set()

    def close(self, grace: float = 0.2, timeout: float = 2.0):
        """End the process and the thread promptly; a computation in progress is abandoned.

        The process is asked to end (an idle loop ends at once, a cancellable computation at
        its next check); if it is still running after ``grace`` [s], e.g. inside a long
        computation that never looks at the pipe, it is terminated (our own child, by its
        PID). ``timeout`` [s] bounds each further wait.

        Close wins over a restart under way: the restart starts its process under the same
        lock as this ends it, and only when closing has not begun, so no process is left
        running after ``close()`` returns.
        """
        self._closing.set()
        self._wake.set()
        with self._life_lock:  # a restart past its check has started its process: end that one
            if self._send_lock.acquire(timeout=grace):  # not behind a job stuck in a full pipe
                try:
                    self._pipe.send(None)  # cancels a computation, then ends the loop
                except (OSError, ValueError):
                    pass
                finally:
                    self._send_lock.release()
            self._process.join(grace)
            if self._process.is_alive():
                self._process.terminate()
                self._process.join(timeout)
            if self._process.is_alive():
                self._process.kill()
                self._process.join(timeout)
        self._thread.join(timeout)  # its pipe ended with the process: it returns now
        self._pipe.close()

    def _run(self):
        while not self._closing.is_set():
            self._wake.wait(WATCH_INTERVAL)
            self._wake.clear()
            if self._closing.is_set():
                return
            if not self._process.is_alive():
                self._restart(None, 'found ended')
                continue
            if self._in_a_row and time.monotonic() - self._started >= HEALTHY_AFTER:
                self._in_a_row = 0
            with self._lock:
                job, self._job = self._job, None
                self._busy = job is not None
            if job is None:
                continue
            context, payload = job
            try:
                with self._send_lock:
                    if self._closing.is_set():
                        return
                    self._pipe.send(payload)
                kind, answer, elapsed = self._pipe.recv()
                self._in_a_row = self._lost = 0
                if kind == 'done' and not self._closing.is_set():
                    self._done(context, answer, elapsed)
                elif kind == 'failed':
                    self._logger.warning(f'{self._name} failed: {answer}')
                    if self._failed is not None:
                        self._failed(context, answer)
            except (EOFError, OSError, ValueError) as err:
                if self._closing.is_set():
                    return
                self._restart(job, one_line(err, named=True))
            finally:
                with self._lock:
                    self._busy = False

    def _restart(self, job, why: str):
        """Restart the ended process after the backoff; hand it the lost ``job`` again."""
        self._process.join(1.0)  # reap it (no defunct process)
        ended = exit_text(self._process.exitcode)
        delay = RESTART_BACKOFF[min(self._in_a_row, len(RESTART_BACKOFF) - 1)]
        self.down = f'the process ended ({ended}); restarting in {delay:g} s'
        self._logger.error(f'{self._name} worker ended ({why}; {ended}): restarting in '
                           f'{delay:g} s')
        try:
            self._pipe.close()
        except OSError:
            pass
        if self._closing.wait(delay):
            return
        with self._life_lock:
            if self._closing.is_set():  # close() began during the backoff's last moment
                return
            self._in_a_row += 1
            self.restarts += 1
            try:
                self._start_process()
            except OSError as err:
                self.down = f'cannot restart the process: {one_line(err)}'
                self._logger.error(f'{self._name}: {self.down}')
                return
        self.down = None
        self._logger.warning(f'{self._name} worker restarted (pid {self._process.pid}, '
                             f'restart {self.restarts})')
        if job is None:
            return
        self._lost += 1
        if self._lost >= MAX_LOST:
            reason = f'the computation ended the worker process {self._lost} times ({ended})'
            self._logger.warning(f'{self._name} failed: {reason}')
            if self._failed is not None:
                self._failed(job[0], reason)
            return
        with self._lock:
            if self._job is None:
                self._job = job  # the lost job again, unless a newer one is waiting
        self._wake.set()

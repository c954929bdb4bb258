# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The model worker's supervision: a close during a restart leaves no process behind."""

import threading

from moor_ros.monitor import worker as worker_module
from moor_ros.monitor.worker import ModelWorker


class Logger:
    """A node's logger stand-in, keeping what was said."""

    def __init__(self):
        self.said = []

    def error(self, text):
        self.said.append(('error', text))

    def warning(self, text):
        self.said.append(('warning', text))


class LateClosing(threading.Event):
    """The closing event: its first wait answers 'not closing' once close() has begun.

    That is the race: the restart's backoff ends (not closing) just before close() sets the
    event; the restart then goes on while close() runs.
    """

    def __init__(self):
        super().__init__()
        self.entered = threading.Event()  # the restart is in its backoff
        self.resume = threading.Event()  # the test lets the restart go on

    def wait(self, timeout=None):
        if self.entered.is_set():
            return super().wait(timeout)
        self.entered.set()
        self.resume.wait(30.0)
        return False  # this wait ended before close() set the event


class Watched(ModelWorker):
    """A worker keeping every process it starts; its closing event is :class:`LateClosing`."""

    def _start_process(self):
        if not hasattr(self, 'started'):  # from __init__: before the thread starts
            self.started = []
            self._closing = LateClosing()
        super()._start_process()
        self.started.append(self._process)


def test_close_wins_over_a_restart_under_way(monkeypatch):
    monkeypatch.setattr(worker_module, 'WATCH_INTERVAL', 0.02)  # find the ended process soon
    logger = Logger()
    # id(connection): a serve loop that ends at once, so the thread restarts it
    worker = Watched(id, lambda *args: None, logger, 'race-test')
    try:
        assert worker._closing.entered.wait(30.0), logger.said  # the restart is waiting
        assert worker.started[0].exitcode == 0
        worker.close(grace=0.2, timeout=0.5)
        worker._closing.resume.set()  # the restart goes on after close() has returned
        worker._thread.join(10.0)
        assert not worker._thread.is_alive()
        assert len(worker.started) == 1 and worker.restarts == 0, logger.said
        assert not any(process.is_alive() for process in worker.started)
        assert any('restarting in' in text for _, text in logger.said), logger.said
        assert not any('restarted' in text for _, text in logger.said), logger.said
    finally:
        worker._closing.resume.set()
        worker._thread.join(10.0)
        for process in worker.started:  # our own children, by their PID
            if process.is_alive():
                process.kill()
                process.join(5.0)

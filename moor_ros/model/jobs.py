# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The loop of a model worker process: jobs in, answers out, over a ``multiprocessing`` pipe."""

import time

from moor_ros.model.errors import Cancelled, ModelError, one_line


def serve_jobs(connection, answer) -> None:
    """Answer the jobs received on ``connection`` until told to stop.

    Each with ``answer(job, connection)``, until ``None`` arrives, the parent closes the pipe,
    or Ctrl-C.

    Each answer is sent as ``('done', result, elapsed_s)``, ``('failed', reason, elapsed_s)``
    for a model error (one line), or ``('cancelled', None, elapsed_s)`` when ``answer`` raised
    :class:`Cancelled` (it may poll the connection to notice a new message).
    """
    try:
        while True:
            job = connection.recv()
            if job is None:
                return
            started = time.monotonic()
            try:
                reply = ('done', answer(job, connection))
            except Cancelled:
                reply = ('cancelled', None)
            except (ModelError, ValueError, ArithmeticError) as err:
                reply = ('failed', one_line(err))
            connection.send(reply + (time.monotonic() - started,))
    except (EOFError, BrokenPipeError, KeyboardInterrupt):
        return

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The one error hierarchy of moor_ros: every error raised on purpose derives from MoorError.

Every error class of the package is defined here (a test checks it), and :func:`one_line` is
the one way an error becomes a line for the user. Each error carries a one-line reason; at the
command line (``moor``) any of them ends with that line and exit status 2. The model's errors
are also ``ValueError`` s, so callers can treat them as bad input.

The module imports nothing, so every part of the package (the bag package too) may import it.
"""


def one_line(error: BaseException, named: bool = False, first_line: bool = False) -> str:
    """Return the message of ``error`` on one line: every run of white space becomes one space.

    Args:
        error: the exception.
        named: prefix the line with the exception's type, ``TypeName: message`` (for an error
            that was not raised on purpose, whose type is part of the reason); the type alone
            when the message is empty.
        first_line: keep only the message's first line (a third-party reader's error, such as
            YAML's, goes on with the context of where it happened).
    """
    text = str(error).strip()
    if first_line:
        text = text.splitlines()[0] if text else ''
    text = ' '.join(text.split())
    if not named:
        return text
    return f'{type(error).__name__}: {text}' if text else type(error).__name__


class MoorError(Exception):
    """Base class of every error moor_ros raises on purpose (a one-line reason)."""


# --- the model's ----------------------------------------------------------------------------

class ModelError(MoorError, ValueError):
    """Base class of every error the model raises on purpose."""


class ScenarioError(ModelError):
    """A scenario file, field or override is invalid; the message names the field and value."""


class MoorDynFileError(ScenarioError):
    """A MoorDyn input file is malformed or describes what has no equivalent here.

    The message names the file and its line number.
    """


class LineSolveError(ModelError):
    """A line segment has no static solution (e.g. taut: shorter than the chord)."""


class Cancelled(ModelError):
    """A model worker's job gave up because something arrived on the pipe meanwhile."""


class CatastropheError(ModelError):
    """Invalid catastrophe-set input; the message names the field and value."""


class TaskError(CatastropheError):
    """A catastrophe task raised: the message names the set, the task and the grid point."""


class DistanceError(ModelError):
    """Invalid distance input; the message names the field and value."""


class DistanceCancelled(DistanceError, Cancelled):
    """The caller's ``stop`` callable asked the distance computation to end."""


# --- the command line's, the files', the nodes' ---------------------------------------------

class UsageError(MoorError):
    """Bad command-line usage (exit 2)."""


class OutputError(MoorError):
    """An output file cannot be written (exit 2)."""


class BagError(MoorError):
    """A bag cannot be written or read; the message is a one-line reason."""


class SweepError(MoorError):
    """A sweep on Dask that cannot start, or a task of it that failed (one line; exit 2)."""


class SetupError(MoorError, ValueError):
    """Node parameters given at start that do not fit together."""


class MonitorSetupError(SetupError):
    """Parameters of the monitor node given at start that do not fit together."""

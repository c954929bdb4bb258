# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The one error hierarchy of moor_ros: every error raised on purpose derives from MoorError.

Each carries a one-line reason; at the command line (``moor``) any of them ends with that line
and exit status 2. The model's errors are also ``ValueError`` s, so callers can treat them as bad
input.
"""


class MoorError(Exception):
    """Base class of every error moor_ros raises on purpose (a one-line reason)."""


class ModelError(MoorError, ValueError):
    """Base class of every error the model raises on purpose."""


class ScenarioError(ModelError):
    """A scenario file, field or override is invalid; the message names the field and value."""


class LineSolveError(ModelError):
    """A line segment has no static solution (e.g. taut: shorter than the chord)."""


class UsageError(MoorError):
    """Bad command-line usage (exit 2)."""


class OutputError(MoorError):
    """An output file cannot be written (exit 2)."""


class BagError(MoorError):
    """A bag cannot be written or read; the message is a one-line reason."""


class SetupError(MoorError, ValueError):
    """Node parameters given at start that do not fit together."""

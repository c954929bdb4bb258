# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Exceptions of the model; all are `ValueError`s so callers can treat them as bad input."""


class ModelError(ValueError):
    """Base class of every error the model raises on purpose."""


class ScenarioError(ModelError):
    """A scenario file, field or override is invalid; the message names the field and value."""


class LineSolveError(ModelError):
    """A line segment has no static solution (e.g. taut: shorter than the chord)."""

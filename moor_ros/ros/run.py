# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The shared entry-point body of the nodes: spin until Ctrl-C or SIGTERM, one-line errors."""

import sys

from moor_ros.model.errors import ModelError, one_line
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException


def run_node(factory, label: str, args=None, errors=()) -> int:
    """Create a node with ``factory()``, spin it, and return the exit status.

    Ctrl-C and SIGTERM end it with 0. A :class:`ModelError`, a ``ParameterException`` or one of
    ``errors`` (bad scenario or parameters, raised while the node is made) prints
    ``LABEL: error: reason`` on one line and returns 2.
    """
    rclpy.init(args=args)
    node = None
    try:
        node = factory()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ModelError, ParameterException) + tuple(errors) as err:
        print(f'{label}: error: {one_line(err)}', file=sys.stderr)
        return 2
    except Exception:  # noqa: B902 - SIGTERM's shutdown raced the executor's wait set
        if node is None or node.context.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Choose the input the stability monitor analyses, and its state vector.

No ROS here but the messages it is handed, read through :mod:`moor_ros.ros.convert`.

Only the newest input is kept: a simulator's full ``/moor/state`` (``state``), odometry with
``/moor/buoys`` (``odometry``) while no full state is fresh, and odometry alone (``sensors``, a
real vessel: the buoys from the model) when neither is fresh.
"""

import time

from moor_ros.model.assess import state_from_pose
from moor_ros.ros import convert


class LiveInput:
    """The newest input of each kind.

    Args:
        sensors: the monitor's :class:`~moor_ros.ros.sensors.SensorInputs` (odometry alone).
        stale_timeout: ``stale_timeout()`` gives the age [s, wall time] after which an input
            is no longer fresh.
    """

    def __init__(self, sensors, stale_timeout):
        self._sensors = sensors
        self._timeout = stale_timeout
        self._state = None  # (source, message(s), wall receive time)
        self._odom = None  # the newest accepted odometry message

    def add_state(self, msg):
        """Add a full state message."""
        self._state = ('state', msg, time.monotonic())

    def add_odometry(self, msg):
        """Add an odometry message the sensor inputs accepted."""
        self._odom = msg

    def add_buoys(self, msg):
        """Add a buoy message: with the newest odometry, the input unless a full state is fresh."""
        recent_state = self._state is not None and self._state[0] == 'state' and \
            time.monotonic() - self._state[2] < self._timeout()
        if self._odom is not None and not recent_state:
            self._state = ('odometry', (self._odom, msg), time.monotonic())

    def newest(self):
        """Return (source, data, wall receive time) of the newest input, or None.

        A full state or odometry with buoys while they are fresh, else odometry alone
        (``sensors``); None when there is none.
        """
        odometry = self._sensors.odometry
        if self._state is not None and (time.monotonic() - self._state[2] <= self._timeout()
                                        or odometry is None):
            return self._state
        if odometry is not None:
            return ('sensors', odometry, odometry[0])
        return None


def state_vector(system, source: str, data, previous) -> tuple:
    """Return (state vector, sensor time [s] or None) of an input of ``system``.

    ``previous``: the last equilibrium (the buoys of odometry alone start from it), or None.

    Raises:
        ValueError: a malformed or non-finite input.
        ModelError: no buoy positions for the pose.
    """
    if source == 'state':
        return convert.state_from_message(system, data), None
    if source == 'odometry':
        return convert.state_from_odometry(system, *data), convert.seconds(data[0].header.stamp)
    _, sample = data  # the sensors' odometry: (wall receive time, SensorSample)
    return state_from_pose(system, sample.pose, sample.velocity,
                           previous.state if previous is not None else None), sample.t

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Which current the stability monitor uses, and the one scenario under it (no ROS here).

The measured ``/moor/current`` is low-pass filtered by :class:`~moor_ros.ros.sensors.
SensorInputs`. With ``current_source`` ``auto`` the filtered current replaces the scenario's
while it is fresh (younger than ``current_timeout``) and the input is not a simulator's full
state; ``measured`` uses it for every input; ``scenario`` never.

A change of the current in use gives exactly one :class:`~moor_ros.model.scenario.Scenario`
(:meth:`CurrentInUse.scenario`, a current-only :meth:`~moor_ros.model.scenario.Scenario.
with_values`, nothing parsed), and every consumer takes that object: the analysis (in the
identified condition's layout), the condition signatures and the distances (their worker
processes receive the object, not its source to parse). The filtered current is followed in
steps of :data:`CURRENT_REBUILD`: a smaller move keeps the scenario (and the system built for
it).
"""

import math

from moor_ros.model.integrity.signatures import with_current
from moor_ros.model.scenario import Scenario

CURRENT_SOURCES = ('auto', 'measured', 'scenario')
CURRENT_TIME_CONSTANT = 300.0
"""The default low-pass time constant of the measured current [s] (sensor time): the monitor's
``current_time_constant`` and the one ``moor field-eval`` uses."""
CURRENT_REBUILD = 0.005  # [m/s] the analysis follows the filtered current in steps this small


class CurrentInUse:
    """The current the monitor's analysis uses, and the scenario under it.

    Args:
        sensors: the monitor's :class:`~moor_ros.ros.sensors.SensorInputs` (the filtered
            measured current and its age).
        parameter: ``parameter(name)`` gives the node's parameter value (``current_source``,
            ``current_timeout``).
    """

    def __init__(self, sensors, parameter):
        self._sensors = sensors
        self._parameter = parameter
        self._cached = (None, None)  # ((base scenario, speed, direction), Scenario)

    def measured_used(self, source: str = None) -> bool:
        """Tell whether the filtered measured current is used for an input ``source``.

        ``source``: ``state``, ``odometry``, ``sensors``; None: any but a full state.
        """
        choice = self._parameter('current_source')
        if choice == 'scenario' or self._sensors.filtered_current() is None:
            return False
        if self._sensors.current_age() > self._parameter('current_timeout'):
            return False
        return choice == 'measured' or source != 'state'

    def used(self, base: Scenario, source: str) -> tuple:
        """Return (speed [m/s], direction [rad], measured) of the current in use.

        The current the analysis of ``source`` uses: the filtered measured one when it is used,
        else the scenario's.
        """
        if self.measured_used(source):
            cx, cy = self._sensors.filtered_current()
            return math.hypot(cx, cy), math.atan2(cy, cx), True
        return base.current_speed, base.current_direction, False

    def scenario(self, base: Scenario, source: str) -> Scenario:
        """Return the scenario ``base`` under the current ``source``'s analysis uses.

        ``base`` itself under its own current, else the one scenario made for the filtered
        current (the same object while the current moves less than :data:`CURRENT_REBUILD`).
        """
        speed, direction, measured = self.used(base, source)
        key, scenario = self._cached
        if key is not None and key[0] is base and (
                math.hypot(key[1] * math.cos(key[2]) - speed * math.cos(direction),
                           key[1] * math.sin(key[2]) - speed * math.sin(direction))
                <= CURRENT_REBUILD if measured else (key[1], key[2]) == (speed, direction)):
            return scenario
        scenario = base
        if (speed, direction) != (base.current_speed, base.current_direction):
            scenario = with_current(base, speed, direction)
        self._cached = ((base, speed, direction), scenario)
        return scenario

    def values(self, scenario: Scenario, source: str) -> dict:
        """Return the diagnostic values of the current the analysis of ``source`` uses.

        ``scenario``: the one it is analysed under.
        """
        return {'current_source': self.source_text(source),
                'current_speed_used': f'{scenario.current_speed:.6f}',
                'current_direction_used_deg': f'{math.degrees(scenario.current_direction):.4f}',
                'current_age_s': f'{self._sensors.current_age():.3f}'}

    def source_text(self, source: str) -> str:
        """Say where the current of ``source`` comes from.

        ``measured (filtered)`` or ``scenario``.
        """
        return 'measured (filtered)' if self.measured_used(source) else 'scenario'

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Which current and wind the stability monitor uses, and the scenario under them (no ROS).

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

The measured ``/moor/wind`` is handled the same way by :class:`WindInUse` (parameters
``wind_source``, ``wind_timeout``; rebuilt in steps of :data:`WIND_REBUILD`); the monitor applies
it on the current's scenario, so without wind messages the scenario's wind stays.
"""

import math

from moor_ros.model.integrity.signatures import with_current, with_wind
from moor_ros.model.scenario import Scenario

CURRENT_SOURCES = ('auto', 'measured', 'scenario')
CURRENT_TIME_CONSTANT = 300.0
"""The default low-pass time constant of the measured current [s] (sensor time): the monitor's
``current_time_constant`` and the one ``moor field-eval`` uses."""
WIND_TIME_CONSTANT = 150.0
"""The default low-pass time constant of the measured wind [s] (sensor time): the monitor's
``wind_time_constant``. Shorter than the current's: a wind changes in minutes. From trial runs of
paper-g2-ocimf's 10-minute 10 m/s rise at 60, 150, 220 and 300 s: 60 s runs ahead of the
vessel's slow turn, 300 s behind its drift (test/test_wind_identify.py)."""
_HANDED_OUT_KEPT = 8  # scenarios whose source a status can still name (analyses in flight)
CURRENT_REBUILD = 0.005  # [m/s] the analysis follows the filtered current in steps this small
WIND_REBUILD = 0.05  # [m/s] the analysis follows the filtered wind in steps this small


class MeasuredInUse:
    """A measured horizontal velocity (current or wind) the analysis uses, and its scenario.

    Args:
        sensors: the monitor's :class:`~moor_ros.ros.sensors.SensorInputs`.
        parameter: ``parameter(name)`` gives the node's parameter value (``<what>_source``,
            ``<what>_timeout``).
        what: ``current`` or ``wind``: the names of the parameters, of the sensors' filtered
            value (``filtered_<what>``, ``<what>_age``) and of the scenario's attributes
            (``<what>_speed``, ``<what>_direction``).
        apply: ``apply(scenario, speed, direction)`` gives the scenario under another value.
        rebuild: the filtered value is followed in steps this small [m/s].
    """

    def __init__(self, sensors, parameter, what: str, apply, rebuild: float):
        self._sensors = sensors
        self._parameter = parameter
        self._what = what
        self._apply = apply
        self._rebuild = rebuild
        self._cached = (None, None)  # ((base scenario, speed, direction), Scenario)
        # (speed, direction) of the scenarios handed out lately -> whether each was handed out
        # for the measured value (a cached scenario can serve both: within the rebuild step)
        self._handed_out = {}

    def _filtered(self):
        return getattr(self._sensors, f'filtered_{self._what}')()

    def _age(self) -> float:
        return getattr(self._sensors, f'{self._what}_age')()

    def _base(self, base: Scenario) -> tuple:
        return (getattr(base, f'{self._what}_speed'), getattr(base, f'{self._what}_direction'))

    def measured_used(self, source: str = None) -> bool:
        """Tell whether the filtered measured value is used for an input ``source``.

        ``source``: ``state``, ``odometry``, ``sensors``; None: any but a full state.
        """
        choice = self._parameter(f'{self._what}_source')
        if choice == 'scenario' or self._filtered() is None:
            return False
        if self._age() > self._parameter(f'{self._what}_timeout'):
            return False
        return choice == 'measured' or source != 'state'

    def used(self, base: Scenario, source: str) -> tuple:
        """Return (speed [m/s], direction [rad], measured) of the value in use.

        The one the analysis of ``source`` uses: the filtered measured one when it is used,
        else the scenario's.
        """
        if self.measured_used(source):
            vx, vy = self._filtered()
            return math.hypot(vx, vy), math.atan2(vy, vx), True
        return (*self._base(base), False)

    def scenario(self, base: Scenario, source: str) -> Scenario:
        """Return the scenario ``base`` under the value ``source``'s analysis uses.

        ``base`` itself under its own value, else the one scenario made for the filtered
        value (the same object while it moves less than the rebuild step).
        """
        speed, direction, measured = self.used(base, source)
        key, scenario = self._cached
        if key is not None and key[0] is base and (
                math.hypot(key[1] * math.cos(key[2]) - speed * math.cos(direction),
                           key[1] * math.sin(key[2]) - speed * math.sin(direction))
                <= self._rebuild if measured else (key[1], key[2]) == (speed, direction)):
            return self._hand_out(scenario, measured)
        scenario = base
        if (speed, direction) != self._base(base):
            scenario = self._apply(base, speed, direction)
        self._cached = ((base, speed, direction), scenario)
        return self._hand_out(scenario, measured)

    def _hand_out(self, scenario: Scenario, measured: bool) -> Scenario:
        key = self._base(scenario)
        self._handed_out.pop(key, None)
        self._handed_out[key] = measured
        while len(self._handed_out) > _HANDED_OUT_KEPT:
            self._handed_out.pop(next(iter(self._handed_out)))
        return scenario

    def values(self, scenario: Scenario, source: str) -> dict:
        """Return the diagnostic values of the value the analysis of ``source`` uses.

        ``scenario``: the one it is analysed under. The source is that scenario's (the value
        may have gone stale since the analysis began: its speed and source still belong
        together).
        """
        speed, direction = self._base(scenario)
        w = self._what
        measured = self._handed_out.get((speed, direction))
        text = (self.source_text(source) if measured is None else self._SOURCES[measured])
        return {f'{w}_source': text,
                f'{w}_speed_used': f'{speed:.6f}',
                f'{w}_direction_used_deg': f'{math.degrees(direction):.4f}',
                f'{w}_age_s': f'{self._age():.3f}'}

    def source_text(self, source: str) -> str:
        """Say where the value of ``source`` comes from.

        ``measured (filtered)`` or ``scenario``.
        """
        return self._SOURCES[self.measured_used(source)]

    _SOURCES = {True: 'measured (filtered)', False: 'scenario'}


class CurrentInUse(MeasuredInUse):
    """The current the monitor's analysis uses, and the scenario under it.

    Args:
        sensors: the monitor's :class:`~moor_ros.ros.sensors.SensorInputs` (the filtered
            measured current and its age).
        parameter: ``parameter(name)`` gives the node's parameter value (``current_source``,
            ``current_timeout``).
    """

    def __init__(self, sensors, parameter):
        super().__init__(sensors, parameter, 'current', with_current, CURRENT_REBUILD)


class WindInUse(MeasuredInUse):
    """The wind the monitor's analysis uses (``wind_source``, ``wind_timeout``)."""

    def __init__(self, sensors, parameter):
        super().__init__(sensors, parameter, 'wind', with_wind, WIND_REBUILD)

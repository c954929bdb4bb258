# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The stability monitor's plausibility checks, computed once per equilibrium (no ROS here).

The checks of :mod:`moor_ros.model.checks`: the scenario-only ones (units, anchor reach, the
still-water offset, which solves one more equilibrium) once per intact scenario, the state ones
(utilisation, buoys, anchor uplift, clearances, crossings) once per analysed equilibrium: again
only when the analysed system changes (another scenario, condition or current in use) or the
equilibrium moves by more than :data:`REFRESH_OFFSET` or :data:`REFRESH_HEADING`.
:func:`moor_ros.monitor.stability_status.raise_for_checks` puts them on the status.
"""

import math

from moor_ros.model.checks import Check, ordered, scenario_checks, state_checks
from moor_ros.model.errors import ModelError, one_line

REFRESH_OFFSET = 1.0
"""[m] The state checks are computed again when the equilibrium moves farther than this."""
REFRESH_HEADING = math.radians(0.5)
"""[rad] ... or turns by more than this."""


class PlausibilityChecks:
    """The checks of the monitor's analysed equilibrium, cached."""

    def __init__(self):
        self._scenario = (None, ())  # (intact scenario, its checks)
        self._state = (None, None, ())  # (system, equilibrium pose, its checks)

    def checks(self, intact, system, state, allowed: float) -> list:
        """Return the checks of the equilibrium ``state`` of ``system``, most severe first.

        Args:
            intact: the intact scenario (its scenario-only checks; a damaged condition is not
                a design mistake).
            system: the analysed system (in the identified condition's layout).
            state: the analysed equilibrium state.
            allowed: the allowed utilisation of the condition [-].
        """
        if self._scenario[0] is not intact:
            self._scenario = (intact, tuple(_guarded(lambda: scenario_checks(intact))))
        pose = (float(state[3]), float(state[4]), float(state[5]))
        cached_system, cached_pose, found = self._state
        if (cached_system is not system or cached_pose is None
                or math.hypot(pose[0] - cached_pose[0], pose[1] - cached_pose[1])
                > REFRESH_OFFSET or abs(pose[2] - cached_pose[2]) > REFRESH_HEADING):
            found = tuple(_guarded(lambda: state_checks(system, state, allowed)))
            self._state = (system, pose, found)
        return ordered(list(self._scenario[1]) + list(found))


def _guarded(compute) -> list:
    """Return the checks ``compute()`` finds; a model failure is a finding, never a crash."""
    try:
        return compute()
    except (ModelError, ArithmeticError) as err:
        return [Check('checks_incomplete', 'warn', f'plausibility checks failed: '
                      f'{one_line(err)}', {'reason': one_line(err)})]

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Make the stability monitor's ``moor_monitor: stability`` status.

Level, message and values of one analysis (no ROS here; :func:`moor_ros.ros.convert.diagnostics`
makes the message).

The level is ERROR outside region I, WARN for a margin below ``warn_margin``, a distance to the
stability boundary below its ``distance_warn.<parameter>`` threshold or a drag formulation that
can inject energy, else OK; the line utilisation may raise it further
(:mod:`moor_ros.monitor.utilisation`), and a plausibility check of severity warn or error raises
an OK status to WARN (:func:`raise_for_checks`; docs/validation.md §9).
"""

import math

from moor_ros.model.diagnostics import dissipativity


def stability_status(system, result, source: str, age: float, condition, current: dict,
                     warn_margin: float, near: list) -> tuple:
    """(level, message, values) of an analysis.

    Args:
        system: the analysed system.
        result: its :func:`~moor_ros.model.assess.assess_near` answer (ok).
        source: the input (``state``, ``odometry``, ``sensors``).
        age: wall time since the input arrived [s].
        condition: the identified condition the system is in, or None (not sensor input).
        current: diagnostic values of the current it is analysed under.
        warn_margin: WARN below this margin [1/s].
        near: texts of the distances below their threshold
            (:meth:`~moor_ros.monitor.distances.LiveDistances.near`).
    """
    st = result.stability
    named = f'{condition.label} mooring: ' if condition is not None and \
        condition.damaged else ''
    if st.region != 'I':
        kind = 'static' if st.region == 'II' else 'dynamic'
        level, message = 'ERROR', f'{named}region {st.region}: {kind} loss of stability'
    elif st.margin < warn_margin:
        level, message = 'WARN', f'{named}region I, small margin {st.margin:.3e} 1/s'
    else:
        level, message = 'OK', f'{named}region I, margin {st.margin:.3e} 1/s'
    if near and level == 'OK':
        level, message = 'WARN', f'{message}; near the stability boundary: {near[0]}'
    lam = st.critical
    eq = result.equilibrium.state
    values = {'region': st.region, 'margin': f'{st.margin:.6e}',
              'critical_eigenvalue': f'{lam.real:.6e}{lam.imag:+.6e}j',
              'static_loss': st.static_loss, 'dynamic_loss': st.dynamic_loss,
              'equilibrium_x': f'{eq[3]:.3f}', 'equilibrium_y': f'{eq[4]:.3f}',
              'equilibrium_yaw_deg': f'{math.degrees(eq[5]):.4f}',
              'offset_from_equilibrium_m': f'{result.offset:.3f}', 'input': source,
              'state_age_s': f'{age:.3f}', 'scenario': system.scenario.name,
              'condition': condition.label if condition is not None else 'as the scenario',
              'newton_iterations': result.equilibrium.iterations}
    values.update(current)
    energy = dissipativity(system, eq, jacobian=st.jacobian)
    values.update({'dissipativity': f'{energy.minimum:.6e}',
                   'dissipative': energy.dissipative})
    if not energy.dissipative and level == 'OK':
        level, message = 'WARN', (f'{message}; the drag formulation can inject energy '
                                  f'(dissipativity {energy.minimum:.3e} kg/s)')
    return level, message, values


def check_key(check, taken) -> str:
    """Return the status key of a check: ``check.<code>[.<line or buoy>]``, unique in ``taken``."""
    values = check.values
    subject = next((str(values[k]) for k in ('line', 'buoy', 'lines', 'line_type', 'clump')
                    if k in values), None)
    key = f'check.{check.code}' + (f'.{subject}' if subject else '')
    unique, n = key, 1
    while unique in taken:
        n += 1
        unique = f'{key}.{n}'
    return unique


def raise_for_checks(checks, level: str, message: str, values: dict) -> tuple:
    """Return (level, message) of a status with the plausibility checks added to ``values``.

    Each check becomes ``check.<code>[.<subject>]: '<severity>: <message>'``, and ``checks``
    counts them (``none``, or e.g. ``2 warn, 1 error``). A warn or error check raises OK to
    WARN, its message appended; WARN gets the count appended; ERROR and STALE stay as they are
    (a check never hides them).
    """
    counts = {}
    for check in checks:
        counts[check.severity] = counts.get(check.severity, 0) + 1
        values[check_key(check, values)] = f'{check.severity}: {check.message}'
    values['checks'] = ', '.join(f'{n} {severity}' for severity, n in counts.items()) or 'none'
    serious = [c for c in checks if c.severity in ('warn', 'error')]
    if not serious:
        return level, message
    more = f' (+{len(serious) - 1} more)' if len(serious) > 1 else ''
    if level == 'OK':
        return 'WARN', f'{message}; plausibility: {serious[0].message}{more}'
    if level == 'WARN':
        return level, f'{message}; {len(serious)} plausibility warning' + \
            ('s' if len(serious) > 1 else '')
    return level, message

# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Make the stability monitor's ``moor_monitor: stability`` status.

Level, message and values of one analysis (no ROS here; :func:`moor_ros.ros.convert.diagnostics`
makes the message).

The level is ERROR outside region I, WARN for a margin below ``warn_margin``, a distance to the
stability boundary below its ``distance_warn.<parameter>`` threshold or a drag formulation that
can inject energy, else OK; the line utilisation may raise it further
(:mod:`moor_ros.monitor.utilisation`).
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

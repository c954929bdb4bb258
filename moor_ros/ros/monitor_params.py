# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Declare, check and interpret the stability monitor's parameters.

Their declaration (names, defaults, ranges, texts), the checks of those given at start, and what
is made of them (the mooring frame, the safety factors, the identifier's tuning). Each function
takes the node, or ``value(name)`` giving a parameter's value.
"""

from moor_ros.model.catastrophe.distances import check_parameters
from moor_ros.model.errors import MonitorSetupError
from moor_ros.model.integrity.settings import IdentifySettings
from moor_ros.model.parameters import CANONICAL, PARAMETERS
from moor_ros.monitor.current import CURRENT_SOURCES, CURRENT_TIME_CONSTANT, WIND_TIME_CONSTANT
from moor_ros.ros import convert
from moor_ros.ros.params import distance_warn_descriptor, double, text, text_array

INTEGRITY_SETTINGS = {  # parameter: (IdentifySettings field, description)
    'integrity.min_shift': ('min_shift', 'smallest shift of the mean position (heading scaled '
                                         'by half the hull length) that is an event [m]'),
    'integrity.min_tension_change': ('min_tension_change', 'smallest relative fairlead '
                                                           'tension change that is an event [-]'),
    'integrity.pose_time_constant': ('pose_time_constant', 'low-pass time constant of '
                                                           'position, heading, tensions [s]'),
    'integrity.baseline_lag': ('baseline_lag', 'the baseline is the filtered pose this long '
                                               'ago [s]'),
    'integrity.confirm_time': ('confirm_time', 'a verdict must hold this long [s]'),
    'integrity.model_allowance': ('model_allowance', 'tolerated error of a predicted tension '
                                                     'change, relative [-]'),
}


def declare_parameters(node) -> None:
    """Declare every parameter of the monitor on ``node`` (docs/interface.md §5, §7)."""
    node.declare_parameter('scenario', '', text(
        'built-in scenario or YAML file; empty: follow /moor/scenario'))
    node.declare_parameter('update_rate', 2.0, double('analysis rate, wall time [Hz]',
                                                      0.01, 100.0))
    node.declare_parameter('warn_margin', 1e-4, double(
        'WARN on /diagnostics when the margin is below this [1/s]', 0.0, 1.0))
    node.declare_parameter('stale_timeout', 2.0, double(
        'STALE when no state arrived for this long, wall time [s]', 0.01, 3600.0))
    node.declare_parameter('distance_rate', 0.2, double(
        'rate of the distances to the stability boundary, wall time [Hz]; 0: off; at most '
        'update_rate', 0.0, 100.0))
    node.declare_parameter('distance_parameters', ['current_speed', 'current_direction'],
                           text_array('parameters of the distances, any of '
                                      + ', '.join(CANONICAL)))
    for name, parameter in PARAMETERS.items():
        node.declare_parameter(f'distance_warn.{name}', parameter.warn,
                               distance_warn_descriptor(name))
    node.declare_parameter('navigation_frame', convert.ODOM_FRAME, text(
        'frame_id odometry and current must come in (others are refused)', read_only=True))
    for axis in ('x', 'y'):
        node.declare_parameter(f'mooring_frame.{axis}', 0.0, double(
            f'{axis} of the mooring frame origin in the navigation frame [m]', -1e7, 1e7,
            read_only=True))
    node.declare_parameter('mooring_frame.rotation', 0.0, double(
        'mooring frame x axis from the navigation frame x axis, counter-clockwise [deg]',
        -360.0, 360.0, read_only=True))
    node.declare_parameter('current_source', 'auto', text(
        'auto: the measured /moor/current when fresh (scenario current with /moor/state '
        'input); measured; scenario'))
    node.declare_parameter('current_time_constant', CURRENT_TIME_CONSTANT, double(
        'low-pass time constant of the measured current, sensor time [s]', 1.0, 86400.0,
        read_only=True))
    node.declare_parameter('current_timeout', 10.0, double(
        'the measured current is stale after this long without a sample, wall time [s]',
        0.01, 3600.0))
    node.declare_parameter('wind_source', 'auto', text(
        'auto: the measured /moor/wind when fresh (scenario wind with /moor/state input); '
        'measured; scenario'))
    node.declare_parameter('wind_time_constant', WIND_TIME_CONSTANT, double(
        'low-pass time constant of the measured wind, sensor time [s]', 1.0, 86400.0,
        read_only=True))
    node.declare_parameter('wind_timeout', 10.0, double(
        'the measured wind is stale after this long without a sample, wall time [s]',
        0.01, 3600.0))
    node.declare_parameter('integrity_rate', 1.0, double(
        'rate of the failure identification, wall time [Hz]; 0: off', 0.0, 100.0,
        read_only=True))
    node.declare_parameter('safety_factor.intact', 1.67, double(
        'safety factor on the breaking strength, intact (allowed utilisation 1/SF) [-]',
        1.0, 10.0, read_only=True))
    node.declare_parameter('safety_factor.damaged', 1.25, double(
        'safety factor on the breaking strength, one line damaged [-]', 1.0, 10.0,
        read_only=True))
    node.declare_parameter('utilisation_warn', 0.9, double(
        "WARN when a line's utilisation exceeds this share of the allowed [-]", 0.0, 1.0))
    defaults = IdentifySettings()
    for name, (field, what) in INTEGRITY_SETTINGS.items():
        node.declare_parameter(name, float(getattr(defaults, field)),
                               double(what, 1e-6, 1e6, read_only=True))


def check_setup(value) -> None:
    """Check that the parameters given at start fit together.

    Raises MonitorSetupError (or DistanceError for the distance parameters) with the reason.
    """
    refused = rates_refused(value('distance_rate'), value('update_rate'))
    if refused:
        raise MonitorSetupError(refused)
    check_parameters(value('distance_parameters'))
    for name in ('current_source', 'wind_source'):
        source = value(name)
        if source not in CURRENT_SOURCES:
            raise MonitorSetupError(f'{name} = {source!r}: must be one of '
                                    f'{", ".join(CURRENT_SOURCES)}')


def rates_refused(distance_rate: float, update_rate: float) -> str:
    """Say why the rates [Hz] do not fit together, or return None.

    The distances must be computed at most as often as the analysis.
    """
    if distance_rate > update_rate:
        return (f'distance_rate = {distance_rate:g} Hz: must be at most update_rate = '
                f'{update_rate:g} Hz')
    return None


def mooring_frame(value) -> convert.MooringFrame:
    """Return the mooring frame in the navigation frame.

    From ``navigation_frame`` and ``mooring_frame.*``.
    """
    return convert.MooringFrame(value('navigation_frame'),
                                (value('mooring_frame.x'), value('mooring_frame.y')),
                                value('mooring_frame.rotation'))


def safety_factors(value) -> tuple:
    """(intact, damaged) safety factors on the breaking strength [-]."""
    return value('safety_factor.intact'), value('safety_factor.damaged')


def identify_settings(value, system) -> IdentifySettings:
    """Return the identifier's tuning from the ``integrity.*`` parameters.

    The heading is weighted by half the hull length of ``system`` when given; the filters'
    time constants of the current and the wind are the monitor's own.
    """
    values = {field: value(name) for name, (field, _) in INTEGRITY_SETTINGS.items()}
    values['current_filter_time_constant'] = value('current_time_constant')  # its lag undone
    values['wind_filter_time_constant'] = value('wind_time_constant')
    if system is not None:
        values['heading_length'] = 0.5 * system.scenario.vessel.hull.length
    return IdentifySettings(**values)

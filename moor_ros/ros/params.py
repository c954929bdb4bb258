# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Parameter descriptors shared by the nodes, and the canonical scenario overrides."""

import math

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType

from moor_ros.model.field import ModelError, SensorNoise
from moor_ros.model.scenario import CANONICAL

# name: (description with unit, lowest, highest)
CANONICAL_RANGES = {
    'water_depth': ('water depth h [m]', 10.0, 12000.0),
    'buoy_diameter': ('diameter D_B of every buoy [m]', 0.01, 50.0),
    'suspended_length': ("suspended length l_w2, fairlead to the nearest buoy [m]", 0.01, 1e5),
    'current_speed': ('current speed U_c [m/s]', 0.0, 10.0),
    'current_direction': ('direction the current flows toward, inertial [deg]', -360.0, 360.0),
}

# simulator in sensors_only mode, name: (SensorNoise field, description with unit, highest)
NOISE_PARAMETERS = {
    'noise.position': ('position', 'DGPS position noise per axis, standard deviation [m]',
                       100.0),
    'noise.heading': ('heading', 'heading noise, standard deviation [deg]', 10.0),
    'noise.current': ('current', 'current meter noise per component, standard deviation '
                                 '[m/s]', 5.0),
    'noise.tension': ('tension', 'load cell noise, standard deviation relative to the line\'s '
                                 'intact fairlead tension [-]', 1.0),
    'noise.velocity': ('velocity', 'velocity-over-ground noise per axis, standard deviation '
                                   '[m/s]', 5.0),
    'noise.yaw_rate': ('yaw_rate', 'yaw rate noise, standard deviation [deg/s]', 10.0),
}
# name: (description with unit, default, lowest, highest)
MODEL_ERROR_PARAMETERS = {
    'model_error.hull_scale': ('real / nominal hull coefficients [-]', 1.0, 0.01, 100.0),
    'model_error.chain_weight_scale': ('real / nominal chain weight in water [-]', 1.0, 0.01,
                                       100.0),
    'model_error.external_load_surge': ("steady surge load added to the scenario's, body "
                                        "frame [N]", 0.0, -1e9, 1e9),
    'model_error.external_load_sway': ("steady sway load added to the scenario's, body "
                                       "frame [N]", 0.0, -1e9, 1e9),
    'model_error.external_load_yaw': ("steady yaw moment added to the scenario's [N m]", 0.0,
                                      -1e12, 1e12),
}


def field_settings(values: dict):
    """(SensorNoise, ModelError) from the ``noise.*`` and ``model_error.*`` values."""
    noise = SensorNoise(**{field: float(values[name])
                           for name, (field, _, _) in NOISE_PARAMETERS.items()})
    load = tuple(float(values[f'model_error.external_load_{axis}'])
                 for axis in ('surge', 'sway', 'yaw'))
    return noise, ModelError(hull_scale=float(values['model_error.hull_scale']),
                             chain_weight_scale=float(values['model_error.chain_weight_scale']),
                             external_load=load)


def double(description: str, low: float, high: float, read_only: bool = False):
    """Descriptor of a double parameter with a range."""
    return ParameterDescriptor(
        description=description, type=ParameterType.PARAMETER_DOUBLE, read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=low, to_value=high, step=0.0)])


def text(description: str, read_only: bool = False):
    """Descriptor of a string parameter."""
    return ParameterDescriptor(description=description, type=ParameterType.PARAMETER_STRING,
                               read_only=read_only)


def text_array(description: str, read_only: bool = False):
    """Descriptor of a string-array parameter."""
    return ParameterDescriptor(description=description,
                               type=ParameterType.PARAMETER_STRING_ARRAY, read_only=read_only)


def scenario_defaults(raw: dict) -> dict:
    """Values of the canonical parameters as a raw scenario gives them (first line/buoy)."""
    water = raw.get('water') or {}
    current = raw.get('current') or {}
    out = {'water_depth': water.get('depth'), 'current_speed': current.get('speed'),
           'current_direction': current.get('direction')}
    for line in raw.get('lines') or []:
        buoys = (line or {}).get('buoys') or []
        if buoys:
            out['buoy_diameter'] = buoys[0].get('diameter')
            out['suspended_length'] = buoys[0].get('distance_from_fairlead')
            break
    return {k: float(v) for k, v in out.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool)}


def changed_overrides(values: dict, defaults: dict) -> dict:
    """The canonical overrides whose value differs from the scenario's own."""
    return {k: v for k, v in values.items()
            if k in CANONICAL and (k not in defaults or not math.isclose(v, defaults[k],
                                                                        rel_tol=1e-12,
                                                                        abs_tol=1e-12))}

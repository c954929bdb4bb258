# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Hold the tuning of the identifier of a failed line or a lost buoy.

The tuning of :mod:`moor_ros.model.integrity.identify` and of the fit of the conditions' transients
(:mod:`moor_ros.model.integrity.fit`); the monitor's ``integrity.*`` parameters set some of them.
"""

from dataclasses import dataclass
import math


@dataclass(frozen=True)
class IdentifySettings:
    """Tuning of the identifier (times in the sensor clock)."""

    pose_time_constant: float = 60.0  # [s] low-pass of position, heading, tensions
    baseline_lag: float = 1200.0  # [s] how far back the baseline is taken
    min_shift: float = 2.0  # [m] smallest shift that is an event; the pose tolerance
    heading_length: float = 130.0  # [m/rad] weight of heading against position (~ L/2)
    min_tension_change: float = 0.05  # [-] relative fairlead tension change that is an event
    model_allowance: float = 0.35  # [-] tolerated error of a predicted tension change, relative
    magnitude_range: tuple = (0.75, 1.3)  # [-] free factor on each condition's predicted pose
    # shift: the model's size of a shift is uncertain (hull, chain weight, steady loads)
    shape_allowance: float = 0.15  # [-] tolerated error along the predicted shift once scaled
    direction_allowance: float = 0.25  # [-] tolerated error across a predicted shift, relative
    accept: float = 1.0  # residual up to which a condition is consistent
    reject: float = 1.5  # residual from which a condition is ruled out ...
    separation: float = 2.0  # ... and which must exceed this many times the best one's
    confirm_time: float = 60.0  # [s] a verdict must hold this long
    min_share: float = 0.2  # [-] without a tension signature, a verdict needs the shift to
    # have grown to this share of the condition's predicted peak (at the lowest magnitude)
    unexplained_after: float = 1800.0  # [s] after the event with no consistent condition
    max_onset_lead: float = 900.0  # [s] the failure may precede the event by this much
    onset_step: float = 30.0  # [s] grid of the onset time
    time_scales: tuple = (0.5, 0.7, 1.0, 1.4, 2.0)  # [-] the model's transient may
    # run slower or faster (hull damping and line dynamics differ)
    current_deadband: float = 0.01  # [m/s] current changes below this (or below five times
    # the filtered current's own standard error) are not corrected for
    wind_deadband: float = 0.1  # [m/s] the same for the filtered measured wind
    history_interval: float = 10.0  # [s] decimation of the filtered history
    history_length: float = 7200.0  # [s] history kept
    jump_gate: float = 30.0  # [m] a sample this far beyond where the vessel can be is rejected
    max_speed: float = 3.0  # [m/s] fastest a moored vessel moves (for the jump gate)
    jump_reset: float = 30.0  # [s] a jump persisting this long restarts the baseline
    settle_time: float = 600.0  # [s] the vessel has come to rest when its filtered shift has
    # stayed this long within min_shift + settle_share of it (about as long as paper-g2's
    # overshoot peaks stay there); then each condition's new EQUILIBRIUM must match it too
    settle_share: float = 0.05  # [-] band of the shift's change that still counts as at rest
    current_filter_time_constant: float = 300.0  # [s] of the filter the measured current comes
    # through (the monitor's current_time_constant): the intact response to it undoes its lag
    wind_filter_time_constant: float = 150.0  # [s] the same for the wind (wind_time_constant)
    environment_allowance: float = 0.1  # [-] the pose tolerance grows by this share of the
    # intact response to the environment predicted since the baseline (the linear model's error
    # on a big swing: 5-7 % of a 0.3 m/s current change's 60 m swing on paper-g2-ocimf)

    def __post_init__(self):
        """Every number must be finite and positive (ValueError naming it)."""
        for name, value in self.__dict__.items():
            values = value if isinstance(value, tuple) else (value,)
            if not values or not all(isinstance(v, (int, float)) and math.isfinite(v)
                                     and v > 0 for v in values):
                raise ValueError(f'{name} = {value!r}: must be finite and > 0')
        if len(self.magnitude_range) != 2 or self.magnitude_range[0] > self.magnitude_range[1]:
            raise ValueError(f'magnitude_range = {self.magnitude_range!r}: must be (low, high) '
                             f'with 0 < low <= high')
        if self.reject < self.accept:
            raise ValueError(f'reject = {self.reject}: must be >= accept = {self.accept}')

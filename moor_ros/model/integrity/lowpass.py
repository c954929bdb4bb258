# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Provide the identifier's low-pass filter.

On sampled data (:class:`LowPass`, the monitor's measured current and the identifier's pose and
tensions) and on a predicted signal as that filter would show it (:func:`filtered_signal`, the
condition signatures the identifier fits).
"""

import math

import numpy as np


class LowPass:
    """Exponential mean of a vector sampled at irregular times, with its own uncertainty.

    Until one time constant of data has arrived it is the plain mean of the samples so far, so
    the first sample's noise does not linger. :attr:`uncertainty` is the standard error of the
    mean for white noise: the samples' spread over the root of the number of samples it
    averages (n, then about 2 tau / dt).

    Args:
        time_constant: [s].
    """

    def __init__(self, time_constant: float):
        self.tau = time_constant
        self.t = None
        self.first = None
        self.value = None
        self._count = 0
        self._spread = None  # mean square deviation of the samples, per component
        self._weight = 1.0  # the last sample's weight in the mean

    def add(self, t: float, value):
        """Add a sample at time ``t`` [s]; a sample not after the last one is ignored."""
        value = np.asarray(value, dtype=float)
        if self.value is None:
            self.t = self.first = t
            self.value = value.copy()
            self._spread = np.zeros_like(value)
            self._count = 1
            return
        if t <= self.t:
            return
        self._count += 1
        a = max(1.0 - math.exp(-(t - self.t) / self.tau), 1.0 / self._count
                if t - self.first < self.tau else 0.0)
        deviation = value - self.value
        self.value = self.value + a * deviation
        self._spread = (1.0 - a) * (self._spread + a * deviation * deviation)
        self._weight = a
        self.t = t

    @property
    def uncertainty(self) -> float:
        """Standard error of the mean, largest component (0 before a second sample)."""
        if self.value is None or self._count < 2:
            return 0.0
        samples = min(self._count, (2.0 - self._weight) / self._weight)
        return float(math.sqrt(float(self._spread.max()) / samples))


def filtered_signal(times, values, time_constant: float, step: float = 1.0):
    """Return a predicted signal as the identifier's low-pass filter would show it.

    The signal is zero before ``times[0]``; returns (times, values) on a grid of ``step`` [s]
    from ``times[0] - step``.
    """
    grid = np.arange(times[0] - step, times[-1] + 0.5 * step, step)
    raw = np.stack([np.interp(grid, times, values[:, c], left=0.0)
                    for c in range(values.shape[1])], axis=-1)
    a = 1.0 - math.exp(-step / time_constant)
    out = np.empty_like(raw)
    mean = np.zeros(values.shape[1])
    for k in range(len(grid)):
        mean += a * (raw[k] - mean)
        out[k] = mean
    return grid, out

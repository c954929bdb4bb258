# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""What the stability monitor keeps of a vessel's sensors.

No ROS here but the messages it is handed through :mod:`moor_ros.ros.convert`.

- Odometry: the newest accepted sample (mooring frame) and its wall receive time.
- Current: a low-pass filter of the measured current (time constant in the sensor clock) and
  the wall time of the last accepted sample; stale after ``current_timeout`` wall seconds.
- Load cells: the newest fairlead tensions.
Every rejected sample is counted with its reason, so ``/diagnostics`` can say what was
ignored; none of them reaches the analysis or the identifier.
"""

import math
import time

from moor_ros.model.integrity.lowpass import LowPass
from moor_ros.ros import convert


class SensorInputs:
    """The newest accepted sensor samples, and the reasons of the rejected ones.

    Args:
        frame: the mooring frame in the navigation frame.
        current_time_constant: low-pass time constant of the measured current [s].
    """

    def __init__(self, frame: convert.MooringFrame, current_time_constant: float):
        self.frame = frame
        self.current_filter = LowPass(current_time_constant)
        self.odometry = None  # (wall, t, pose, velocity)
        self.current = None  # (wall, t) of the last accepted current sample
        self.tensions = None  # (wall, t, {line: N})
        self.rejected = {}  # input: (count, last reason)

    def _reject(self, what, reason):
        count = self.rejected.get(what, (0, ''))[0] + 1
        self.rejected[what] = (count, reason)
        return reason

    def add_odometry(self, msg, check_pose=None):
        """Accept an odometry message; returns (t, pose) or None when rejected.

        ``check_pose(t, pose)`` may reject it further (returns a reason, e.g. a jump).
        """
        try:
            t, pose, velocity = convert.sensor_pose(msg, self.frame)
        except ValueError as err:
            self._reject('odometry', str(err))
            return None
        if check_pose is not None:
            reason = check_pose(t, pose)
            if reason:
                self._reject('odometry', reason)
                return None
        self.odometry = (time.monotonic(), t, pose, velocity)
        return t, pose

    def add_current(self, msg):
        """Accept a current message into the filter.

        Returns the filtered (cx, cy) and its standard error [m/s], or None.
        """
        try:
            t, value = convert.sensor_current(msg, self.frame)
        except ValueError as err:
            self._reject('current', str(err))
            return None
        if self.current_filter.t is not None and t <= self.current_filter.t:
            self._reject('current', f'stamp {t:.3f} s not after the last '
                                    f'({self.current_filter.t:.3f} s)')
            return None
        self.current_filter.add(t, value)
        self.current = (time.monotonic(), t)
        return tuple(float(v) for v in self.current_filter.value) + (
            self.current_filter.uncertainty,)

    def add_tensions(self, msg):
        """Accept a tension message (load cells); returns (t, {line: N}) or None.

        An entry that is not a finite number is dropped (with the reason); a small negative
        reading (within 5 % of the largest reading of the message: a slack or broken line's
        load cell reads zero plus noise) counts as zero, a larger one is dropped.
        """
        try:
            values = convert.fairlead_tensions(msg)
        except ValueError as err:
            self._reject('tension', str(err))
            return None
        finite = {k: v for k, v in values.items() if math.isfinite(v)}
        floor = -0.05 * max([abs(v) for v in finite.values()] or [0.0])
        accepted = {k: max(v, 0.0) for k, v in finite.items() if v >= floor}
        bad = sorted(set(values) - set(accepted))
        if bad:
            self._reject('tension', f'tension of {", ".join(bad)} not a finite non-negative '
                                    f'number')
        if not accepted:
            return None
        t = self.odometry[1] if self.odometry is not None else 0.0
        self.tensions = (time.monotonic(), t, accepted)
        return t, accepted

    def current_age(self) -> float:
        """Wall seconds since the last accepted current sample (inf when none)."""
        return math.inf if self.current is None else time.monotonic() - self.current[0]

    def filtered_current(self):
        """Return the filtered current (cx, cy) [m/s] in the mooring frame, or None."""
        if self.current_filter.value is None:
            return None
        return tuple(float(v) for v in self.current_filter.value)

    def fresh_tensions(self, timeout: float):
        """Return the newest tensions when younger than ``timeout`` wall seconds, else None."""
        if self.tensions is None or time.monotonic() - self.tensions[0] > timeout:
            return None
        return self.tensions[2]

    def rejection_values(self) -> dict:
        """Diagnostic key/values of what was rejected."""
        out = {}
        for what, (count, reason) in self.rejected.items():
            out[f'rejected.{what}'] = count
            out[f'rejected.{what}.last'] = reason
        return out

"""White-noise sensors sampled at a fixed rate, with an optional drop-out window (§3.6, Table 3.5).

Every measurement is the truth plus zero-mean normal noise of the configured variance: inertial
position p [m], velocity p' [m/s], acceleration p'' [m/s^2], body rates w [rad/s] and the
(unnormalised) quaternion q. Inside the drop-out window nothing is delivered.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from octospar.params import Sensors

#: Measurement names and sizes, in the order of :attr:`Measurement.vector`.
MEASUREMENTS = (("p", 3), ("v", 3), ("a", 3), ("w", 3), ("q", 4))


@dataclass(frozen=True)
class Measurement:
    """One sample of all sensors at time ``t`` [s]; ``valid`` is False inside a drop-out."""

    t: float
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    w: np.ndarray
    q: np.ndarray
    valid: bool = True

    @property
    def vector(self) -> np.ndarray:
        """[p, v, a, w, q], 16 entries."""
        return np.concatenate([self.p, self.v, self.a, self.w, self.q])


class SensorSuite:
    """Samples noisy measurements from the true state.

    Parameters
    ----------
    settings
        Rates, variances and drop-out window.
    rng
        Seeded generator; draws are consumed once per sample, in time order.
    """

    def __init__(self, settings: Sensors, rng: np.random.Generator):
        self.settings = settings
        self._rng = rng
        s = settings
        self._std = np.sqrt(np.repeat(
            [s.var_position_m2, s.var_velocity_m2_s2, s.var_acceleration_m2_s4, s.var_rate_rad2_s2,
             s.var_quaternion], [3, 3, 3, 3, 4]))  # fmt: skip

    def in_dropout(self, t: float) -> bool:
        """True if no measurement is delivered at time t."""
        d = self.settings.dropout
        return d is not None and d[0] <= t < d[0] + d[1]

    def measure(self, t: float, state: np.ndarray, accel: np.ndarray) -> Measurement:
        """Measurement of the 13-entry true ``state`` and acceleration ``accel`` at time t."""
        truth = np.concatenate([state[3:6], state[0:3], accel, state[6:9], state[9:13]])
        y = truth + self._std * self._rng.standard_normal(16)
        return Measurement(t, y[0:3], y[3:6], y[6:9], y[9:12], y[12:16], valid=not self.in_dropout(t))

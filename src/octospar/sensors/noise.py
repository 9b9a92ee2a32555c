"""White-noise sensors sampled at a fixed rate, with faults: drop-outs, spikes, a position bias (§3.6, Table 3.5).

Every measurement is the truth plus zero-mean normal noise of the configured variance: inertial
position p [m], velocity p' [m/s], acceleration p'' [m/s^2], body rates w [rad/s] and the
(unnormalised) quaternion q. Inside a drop-out window (the one ``dropout`` and the repeated ones
of ``dropout_period_s``) nothing is delivered. A spike adds ``outlier_sigma`` standard deviations,
with a random sign, to every entry of a sample; the position carries a bias that may drift.
Spikes draw from their own stream, so turning them on leaves the noise draws as they were.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from octospar.model.blocks import Measurement
from octospar.model.layout import MEASUREMENT, STATE
from octospar.params import Sensors

_ACCEL = MEASUREMENT.slice("a")
#: where in a measurement, and where in the state, what the state gives a measurement is: p, v, w and q
_INTO, _OF = (np.concatenate([np.arange(lay.size)[lay.slice(k)] for k in ("p", "v", "w", "q")])
              for lay in (MEASUREMENT, STATE))  # fmt: skip


def dropout_windows(settings: Sensors, until_s: float) -> list[tuple[float, float]]:
    """The drop-out windows (start [s], length [s]) that begin by ``until_s`` [s], in time order;
    :meth:`SensorSuite.in_dropout` is the per-sample test of the same windows."""
    windows = [] if settings.dropout is None else [(float(settings.dropout[0]), float(settings.dropout[1]))]
    period = settings.dropout_period_s
    if period is not None:
        windows += [(k * period, settings.dropout_length_s) for k in range(1, int(until_s // period) + 1)]
    return sorted(w for w in windows if w[0] <= until_s)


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
        variance: dict[str, Any] = {"p": s.var_position_m2, "v": s.var_velocity_m2_s2, "a": s.var_acceleration_m2_s4,
                                    "w": s.var_rate_rad2_s2, "q": s.var_quaternion}  # fmt: skip
        self._std = np.sqrt(MEASUREMENT.pack(**variance))
        self._noise, self._next = np.zeros((0, MEASUREMENT.size)), 0  # the noise of a block of samples
        self._spikes = rng.spawn(1)[0] if s.outlier_probability > 0 else None
        self._bias = np.zeros(MEASUREMENT.size)
        self._bias[MEASUREMENT.slice("p")] = s.position_bias_m
        self._drift = np.zeros(MEASUREMENT.size)
        self._drift[MEASUREMENT.slice("p")] = s.position_drift_m_s
        self._biased = bool(np.any(self._bias) or np.any(self._drift))

    def in_dropout(self, t: float) -> bool:
        """True if no measurement is delivered at time t [s]."""
        s, d = self.settings, self.settings.dropout
        if d is not None and d[0] <= t < d[0] + d[1]:
            return True
        period = s.dropout_period_s
        return period is not None and t >= period and round(t % period, 9) % period < s.dropout_length_s

    def measure(self, t: float, state: np.ndarray, accel: np.ndarray) -> Measurement:
        """Measurement of the 13-entry true ``state`` and acceleration ``accel`` at time t."""
        y = np.empty(MEASUREMENT.size)
        y[_INTO] = state[_OF]
        y[_ACCEL] = accel
        if self._next == len(self._noise):  # draws come in blocks: the same numbers as one at a time
            self._noise, self._next = self._std * self._rng.standard_normal((256, MEASUREMENT.size)), 0
        y += self._noise[self._next]
        if self._biased:  # in the order of truth + noise + bias + t drift
            y += self._bias
            y += t * self._drift
        self._next += 1
        if self._spikes is not None and self._spikes.random() < self.settings.outlier_probability:
            y = y + self.settings.outlier_sigma * self._std * self._spikes.choice([-1.0, 1.0], MEASUREMENT.size)
        out = self.in_dropout(t)
        return Measurement.from_vector(t, y, valid=not (out and self.settings.dropout_channels == "all"),
                                       position_valid=not out)  # fmt: skip

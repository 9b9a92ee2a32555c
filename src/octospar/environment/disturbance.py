"""Random body torques (§3.5.2, Table 3.3): zero-mean normal draws held between draws."""

from __future__ import annotations

import numpy as np

from octospar.params import Disturbance


class TorqueProcess:
    """Piecewise-constant random torques drawn from a seeded Generator.

    A new draw with variance ``multiplier * torque_variance`` [N^2 m^2] is made every
    1/hold_rate seconds. Draws are consumed strictly in order, so cutting a flight into
    chunks of any length gives the same torques.
    """

    def __init__(self, settings: Disturbance, dt: float, rng: np.random.Generator):
        self._std = np.sqrt(settings.multiplier * np.asarray(settings.torque_variance_Nm2))
        self._per_draw = max(1, int(round(1.0 / (settings.hold_rate_hz * dt))))
        self._rng = rng
        self._values = np.zeros((0, 3))
        self._off = settings.multiplier == 0

    def sample(self, start_step: int, n_steps: int) -> np.ndarray:
        """Torques for plant steps ``start_step .. start_step + n_steps - 1``, shape (3, n) [N m]."""
        if self._off:
            return np.zeros((3, n_steps))
        draw = np.arange(start_step, start_step + n_steps) // self._per_draw
        need = draw[-1] + 1 - len(self._values)
        if need > 0:
            self._values = np.vstack([self._values, self._rng.standard_normal((need, 3)) * self._std])
        return self._values[draw].T

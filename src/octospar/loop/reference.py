"""The flight reference (§2.2, §7.4, App. G.2): a y ramp after a wait, x and z on the centre line.

As in App. G.2 the reference is zero until ``t_wait``; then y_ref = v_y (t - t_wait) and
(x_ref, z_ref) is the blade's deflection at y_ref and t (:func:`octospar.environment.oscillation`).
The velocity reference is zero, as flown.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from octospar.environment import oscillation
from octospar.params import Blade


@dataclass(frozen=True)
class Reference:
    """Reference position as a function of time."""

    blade: Blade
    speed_y_m_s: float
    t_wait_s: float = 1.0

    def position(self, t) -> np.ndarray:
        """[x, y, z]_ref at time(s) t, shape (..., 3) [m]."""
        t = np.asarray(t, dtype=float)
        y = self.speed_y_m_s * np.maximum(t - self.t_wait_s, 0.0)
        x, z = oscillation(self.blade, y, t)
        moving = t >= self.t_wait_s
        return np.stack([np.where(moving, x, 0.0), y, np.where(moving, z, 0.0)], axis=-1)

    def preview(self, t: float, n: int, step_s: float) -> np.ndarray:
        """[p'_ref, p_ref] at t + k step_s, k = 1..n, shape (n, 6) (Assumption 24)."""
        out = np.zeros((n, 6))
        out[:, 3:] = self.position(t + step_s * np.arange(1, n + 1))
        return out

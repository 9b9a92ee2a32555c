"""A mission's reference: minimum-jerk legs in depth along a planned path, and the camera's turns.

Each move between two stations is the rest-to-rest minimum-jerk polynomial in depth,
s(τ) = s0 + (s1 - s0)(10τ³ - 15τ⁴ + 6τ⁵), τ = (t - t0)/T, whose peak speed is 1.875 |Δs|/T and peak
acceleration 5.7735 |Δs|/T²; T is the shortest that keeps both within the limits. It starts and
ends at rest with zero acceleration, so holds join it smoothly. Across the section the path follows
the flown geometry's centre line, which moves with the blade, plus the planner's offset around
obstacles (a function of depth). The velocity and acceleration are central differences over
±50 ms, as the thesis scenarios' reference's (:mod:`octospar.loop.reference`), so the blade's motion is in
them too. The attitude is level except where a station looks: there it turns by the smallest
rotation that points the camera, with the same polynomial in angle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from octospar.environment import centre_line
from octospar.loop.reference import Differentiated
from octospar.params import Blade

#: peak speed and acceleration of the unit minimum-jerk move over unit time
PEAK_SPEED, PEAK_ACCELERATION = 1.875, 5.773502691896258


def min_jerk(tau):
    """The rest-to-rest minimum-jerk profile on [0, 1], held outside [-]."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def move_time(distance_m: float, speed_m_s: float, acceleration_m_s2: float) -> float:
    """The shortest minimum-jerk move over ``distance_m`` within the peak speed and acceleration [s]."""
    d = abs(distance_m)
    return max(PEAK_SPEED * d / speed_m_s, float(np.sqrt(PEAK_ACCELERATION * d / acceleration_m_s2)), 0.2)


@dataclass(frozen=True)
class Leg:
    """One part of a mission: a move (``s0`` to ``s1``), a hold, or the hover at either end.

    Attributes
    ----------
    kind
        ``hover``, ``move`` or ``hold``.
    name
        What it is ("in to station 2 (20 m)", "hold at station 2", "out", "home").
    t0_s, t1_s
        When it starts and ends [s].
    s0_m, s1_m
        Its depths at start and end [m].
    look
        For a hold that looks: (unit rotation axis, angle [rad]) from level; else None.
    """

    kind: str
    name: str
    t0_s: float
    t1_s: float
    s0_m: float
    s1_m: float
    look: tuple[tuple[float, float, float], float] | None = None
    station: int | None = None


@dataclass(frozen=True, eq=False)
class MissionTrajectory(Differentiated):
    """The mission's reference as a :class:`~octospar.model.blocks.Trajectory` (with ``attitude``).

    Parameters
    ----------
    blade
        The flown blade (its geometry and motion).
    legs
        The legs, back to back from t = 0.
    offset_depth_m, offset_xz_m
        The planned path's offset from the centre line (n, 2) [m] at increasing depths (n,) [m].
    turn_s
        Time to turn the camera to a look (and back) [s].
    """

    blade: Blade
    legs: tuple[Leg, ...]
    offset_depth_m: np.ndarray
    offset_xz_m: np.ndarray
    turn_s: float = 1.5
    _t0: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "_t0", np.array([leg.t0_s for leg in self.legs]))

    @property
    def duration_s(self) -> float:
        """When the last leg ends [s]."""
        return self.legs[-1].t1_s

    def depth(self, t) -> np.ndarray:
        """Depth s(t) along the centre line [m]."""
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self._t0, t, side="right") - 1, 0, len(self.legs) - 1)
        t0 = self._t0[i]
        t1 = np.array([leg.t1_s for leg in self.legs])[i]
        s0 = np.array([leg.s0_m for leg in self.legs])[i]
        s1 = np.array([leg.s1_m for leg in self.legs])[i]
        return s0 + (s1 - s0) * min_jerk((t - t0) / np.maximum(t1 - t0, 1e-9))

    def offset(self, s) -> tuple[np.ndarray, np.ndarray]:
        """The planned offset (x, z) from the centre line at depth(s) s [m]."""
        d, o = self.offset_depth_m, self.offset_xz_m
        return np.interp(s, d, o[:, 0]), np.interp(s, d, o[:, 1])

    def position(self, t) -> np.ndarray:
        """[x, y, z]_ref at time(s) t, shape (..., 3) [m]."""
        t = np.asarray(t, dtype=float)
        s = self.depth(t)
        cx, cz = centre_line(self.blade, s, t)
        ox, oz = self.offset(s)
        return np.stack([cx + ox, s, cz + oz], axis=-1)

    def lookahead(self, t: float, n: int, step_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`preview`, and the velocity [m/s] and acceleration [m/s²] at t + k step_s, k = 0..n-1,
        from one evaluation of the position (on the lookahead's grid the last two are read-only views: copy what
        you change)."""
        return self._lookahead(t, n, step_s, True)

    def preview(self, t: float, n: int, step_s: float) -> np.ndarray:
        """[v_ref, p_ref] at t + k step_s, k = 1..n, shape (n, 6) [m/s, m]."""
        ts = t + step_s * np.arange(1, n + 1)
        return np.hstack([self.velocity(ts), self.position(ts)])

    def attitude(self, t) -> np.ndarray:
        """Reference quaternion [q0, q1, q2, q3] at time(s) t, shape (..., 4): level, or turned to look."""
        t = np.asarray(t, dtype=float)
        out = np.zeros((*t.shape, 4))
        out[..., 0] = 1.0
        for leg in self.legs:
            if leg.look is None:
                continue
            axis, angle = leg.look
            turn = min(self.turn_s, (leg.t1_s - leg.t0_s) / 2)
            up = min_jerk((t - leg.t0_s) / turn) * min_jerk((leg.t1_s - t) / turn)
            inside = (t >= leg.t0_s) & (t <= leg.t1_s)
            half = np.where(inside, angle * up / 2, 0.0)
            out[..., 0] = np.where(inside, np.cos(half), out[..., 0])
            for k in range(3):
                out[..., k + 1] = np.where(inside, np.sin(half) * axis[k], out[..., k + 1])
        return out

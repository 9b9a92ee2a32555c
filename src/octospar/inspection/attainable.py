"""Checking a mission's reference against what the rotors can give, before it flies.

At every 0.2 s of the reference, the body wrench that flies it (the force m (a + g e_z) + C_d v
rotated into the reference attitude, no torque) must be realised by rotor forces within their bounds
(:func:`~octospar.control.constrained.rotor_bounds`: each keeps its hover sign, no reversal). A linear
programme per distinct wrench finds the largest margin t [N] with lb + t <= f <= ub - t and V f = w;
a negative margin means the reference asks more than the rotors give. The torques the turns need,
the random torques and the tracking errors are not counted: the margin is what is left for them.

A fully actuated vehicle may also tilt to give a force its level attitude cannot. With
``limits.tilt_deg`` > 0 the check also tries the attitude turned toward the force it needs, by 1/4,
1/2, 3/4 and all of the angle between the force and the body's z axis, at most ``tilt_deg``, and
keeps the best margin: a reference is refused only where no attitude tried can fly it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from octospar.control.constrained import rotor_bounds
from octospar.inspection.trajectory import MissionTrajectory
from octospar.model import force_to_fly
from octospar.model.quaternion import rotation_np
from octospar.model.vehicle import VehicleModel
from octospar.params import Config

STEP_S = 0.2


@dataclass(frozen=True)
class Attainability:
    """The smallest rotor margin along the reference [N], and when it occurs [s]."""

    margin_N: float
    time_s: float

    def to_dict(self) -> dict:
        """JSON-ready."""
        return {"margin_N": self.margin_N, "time_s": self.time_s}


def margin(vehicle: VehicleModel, lb: np.ndarray, ub: np.ndarray, wrench: np.ndarray) -> float:
    """Largest t [N] with lb + t <= f <= ub - t and V f = ``wrench`` (negative: out of reach)."""
    return _solve(vehicle, lb, ub, wrench)[0]


def _solve(
    vehicle: VehicleModel, lb: np.ndarray, ub: np.ndarray, wrench: np.ndarray
) -> tuple[float, np.ndarray | None]:
    """:func:`margin` and the forces f that attain it (None when out of reach)."""
    n = vehicle.n_rotors
    eye = np.eye(n)
    res = linprog(np.r_[np.zeros(n), -1.0], A_ub=np.block([[eye, np.ones((n, 1))], [-eye, np.ones((n, 1))]]),
                  b_ub=np.r_[ub, -lb], A_eq=np.hstack([vehicle.cam, np.zeros((6, 1))]), b_eq=wrench,
                  bounds=[(None, None)] * (n + 1), method="highs")  # fmt: skip
    return (float(res.x[-1]), res.x[:n]) if res.status == 0 else (-np.inf, None)


def _tilted(body: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Body forces (n, 3) as seen after turning the body by ``angle`` (n,) [rad] toward each force, about
    z x F (Rodrigues): the force's angle to the body's z axis shrinks by ``angle``."""
    f = np.linalg.norm(body, axis=1)
    axis = np.cross(np.array([0.0, 0.0, 1.0]), body)
    s = np.linalg.norm(axis, axis=1)
    k = np.where(s[:, None] > 1e-12, axis / np.maximum(s, 1e-12)[:, None], 0.0)
    c, sn = np.cos(-angle)[:, None], np.sin(-angle)[:, None]  # the force turns back by the body's turn
    out = body * c + np.cross(k, body) * sn + k * np.sum(k * body, axis=1, keepdims=True) * (1 - c)
    return np.where((f[:, None] > 0) & (s[:, None] > 1e-12), out, body)  # along z already: nothing to turn


def check(config: Config, vehicle: VehicleModel, trajectory: MissionTrajectory, tilt_deg: float = 0.0) -> Attainability:
    """The rotor margin along ``trajectory`` (every :data:`STEP_S`), the best over the tilts tried when
    ``tilt_deg`` [deg] > 0 (module docstring)."""
    v = config.vehicle
    lb, ub = rotor_bounds(vehicle, v.hover_force_N, config.allocator)
    t = np.arange(0.0, trajectory.duration_s + 1e-9, STEP_S)
    world = force_to_fly(trajectory.acceleration(t), trajectory.velocity(t), 0.0, mass=v.mass_kg,
                         drag=v.drag_N_s_m, gravity=v.gravity_m_s2)  # fmt: skip
    rot = np.array([rotation_np(q) for q in trajectory.attitude(t)])
    body = np.einsum("nij,ni->nj", rot, world)  # R^T F
    off = np.arccos(np.clip(body[:, 2] / np.maximum(np.linalg.norm(body, axis=1), 1e-12), -1.0, 1.0))
    angle = np.minimum(off, np.radians(tilt_deg))
    shares = (0.25, 0.5, 0.75, 1.0) if tilt_deg > 0 else ()
    tried = np.round(np.stack([body, *(_tilted(body, s * angle) for s in shares)]), 4)  # (shares, n, 3)
    return _smallest(vehicle, lb, ub, tried, t)


def _smallest(
    vehicle: VehicleModel, lb: np.ndarray, ub: np.ndarray, forces: np.ndarray, t: np.ndarray
) -> Attainability:
    """min over the times of the max over the attitudes tried of :func:`margin`, ``forces`` (attitudes, times, 3).

    Any f that gives the force F' and the forces f + pinv(V) (F - F') giving F bound F's margin from below.
    Starting from the least-norm forces, every LP solved tightens those bounds at all times, and the times
    are solved from the lowest bound up until every bound left is above the smallest margin found: the
    same minimum with a few LPs.
    """
    pinv = vehicle.pinv()[:, :3]

    def bound_from(f: np.ndarray, F: np.ndarray) -> np.ndarray:  # (times,) the lower bound from f giving F
        g = f[None, None, :] + (forces - F) @ pinv.T  # (attitudes, times, rotors)
        return np.minimum(g - lb, ub - g).min(axis=2).max(axis=0)

    bound = bound_from(np.zeros(len(lb)), np.zeros(3))
    lowest, when = np.inf, 0.0
    solved = np.zeros(len(t), dtype=bool)
    while True:
        k = int(np.argmin(np.where(solved, np.inf, bound)))
        if solved[k] or bound[k] > lowest:
            return Attainability(float(lowest), when)
        solved[k] = True
        best, f_best, F_best = -np.inf, None, forces[0, k]
        for F in forces[:, k]:
            m, f = _solve(vehicle, lb, ub, np.r_[F, 0.0, 0.0, 0.0])
            if m > best:
                best, f_best, F_best = m, f, F
        if best < lowest:
            lowest, when = best, float(t[k])
        if f_best is not None:
            bound = np.maximum(bound, bound_from(f_best, F_best))

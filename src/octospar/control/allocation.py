"""Control allocation (§4.4) and the input bounds it implies (E15).

The wrench [F_b, tau_b] is mapped to rotor forces with the Moore-Penrose pseudo-inverse of the
real CAM and clipped at +-K_F; saturations and rotor sign changes are counted.

E15: App. G.1 bounds the torques at +-15 N m, far beyond what the rotors can give. Here the
bounds come from the rotors: with the hover force allocated, each rotor has K_F - |f_hover,i|
left; ``torque_share`` of it goes to a box of torques |tau_i| <= b_tau, the rest to a box of
body-force deviations |F_i - F_hover,i| <= b_F, so that every corner of both boxes together
stays within +-K_F.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from octospar.errors import InputError
from octospar.model.vehicle import VehicleModel, least_norm


@dataclass(frozen=True)
class InputBounds:
    """Boxes for the MPCs: torques |tau_i| <= torque_Nm (or ``torque_box_Nm`` per axis); body force
    F_hover +- force_dev_N: a number for every axis, one per axis (3,), or (2, 3) below/above [N, N m]."""

    torque_Nm: float
    force_dev_N: float | np.ndarray
    hover_force_N: np.ndarray
    torque_box_Nm: np.ndarray | None = None

    def force_box_N(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) body-force bounds (3,) [N]."""
        dev = np.broadcast_to(np.asarray(self.force_dev_N, dtype=float), (2, 3))
        return self.hover_force_N - dev[0], self.hover_force_N + dev[1]

    @property
    def torque_per_axis_Nm(self) -> np.ndarray:
        """|tau_i| bound per axis [N m]."""
        return np.full(3, self.torque_Nm) if self.torque_box_Nm is None else self.torque_box_Nm


def check_hover(P: np.ndarray, K_F: float, weight_N: float, margin_N: float = 0.0) -> np.ndarray:
    """The least-norm hover forces P [0, 0, m g, 0, 0, 0] [N], if every rotor can give its share.

    Raises
    ------
    InputError
        When some rotor needs more than K_F - margin in hover (K_F too small for the mass).
    """
    f = P[:, 2] * weight_N
    spare = K_F - margin_N - np.abs(f)
    if np.any(spare <= 0):
        worst = int(np.argmin(spare))
        raise InputError(f"rotor.K_F_N: {K_F:g} N cannot hold the vehicle's weight of {weight_N:.3g} N "
                         f"(rotor {worst + 1} needs {abs(f[worst]):.3g} N in hover)")  # fmt: skip
    return f


def derive_bounds(cam_real: np.ndarray, K_F: float, weight_N: float, torque_share: float) -> InputBounds:
    """Largest uniform torque and force-deviation boxes that the rotors can always realise (E15).

    Raises
    ------
    InputError
        When some rotor cannot even carry its share of the hover force (K_F too small for the mass).
    """
    P = np.linalg.pinv(cam_real)
    hover = np.array([0.0, 0.0, weight_N])
    spare = K_F - np.abs(check_hover(P, K_F, weight_N))  # per rotor
    torque_gain = np.abs(P[:, 3:]).sum(axis=1)  # rotor force per N m of a full torque box corner
    force_gain = np.abs(P[:, :3]).sum(axis=1)
    b_tau = float(np.min(torque_share * spare / torque_gain))
    b_F = float(np.min((1 - torque_share) * spare / force_gain))
    return InputBounds(b_tau, b_F, hover)


class Allocator:
    """pinv(V) allocation with saturation and counters.

    Attributes
    ----------
    saturations : int
        Rotor commands clipped at +-K_F so far (counted once per new wrench).
    sign_changes : int
        Changes of sign of the rotor commands so far.
    """

    def __init__(self, vehicle: VehicleModel):
        self.P = vehicle.pinv()
        self.V = vehicle.cam
        self.K_F = vehicle.K_F_N
        self.saturations = 0
        self.sign_changes = 0
        self._last: np.ndarray | None = None

    def __call__(self, wrench: np.ndarray) -> np.ndarray:
        """Rotor force commands [N] for a body wrench [N, N m]."""
        f = least_norm(self.P, self.V, wrench)
        if f.max() > self.K_F or f.min() < -self.K_F:
            self.saturations += int(np.count_nonzero(np.abs(f) > self.K_F))
            f = np.clip(f, -self.K_F, self.K_F)
        if self._last is not None:
            self.sign_changes += int(np.count_nonzero(f * self._last < 0))
        self._last = f
        return f

    def summary(self) -> dict[str, Any]:
        """Saturations and sign changes of the commands."""
        return {"saturations": self.saturations, "command_sign_changes": self.sign_changes}

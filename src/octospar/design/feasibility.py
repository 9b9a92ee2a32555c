"""Actuation capability across blade roll angles (Eq. 2.20-2.23, Table B.3).

When the blade sits at another pitch position the vehicle keeps its body y axis along the
blade, so seen from the inertial frame the rotors are rotated about x. The sum of |V| along
each row of the rotated CAM measures how much the rotors can push along that axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from octospar.design.cam import cam, rotation_x
from octospar.params import FeasibilitySettings

AXES = ("vx", "vy", "vz", "vroll", "vpitch", "vyaw")


@dataclass(frozen=True)
class FeasibilityRow:
    """Row sums of |V(phi)| at one roll angle (one line of Table B.3)."""

    angle_deg: float
    vx: float
    vy: float
    vz: float
    vroll: float
    vpitch: float
    vyaw: float


def row_sums_at(directions: np.ndarray, positions: np.ndarray, kappa_m: float, angle_deg: float) -> np.ndarray:
    """sum_j |V_ij(phi)| for the CAM rotated by ``angle_deg`` about x, shape (6,) [-]."""
    R = rotation_x(np.radians(angle_deg))
    return np.abs(cam(R @ directions, R @ positions, kappa_m)).sum(axis=1)


def feasibility(
    directions: np.ndarray, positions: np.ndarray, kappa_m: float, settings: FeasibilitySettings
) -> list[FeasibilityRow]:
    """Table B.3 for a design.

    Parameters
    ----------
    directions
        Thrust directions X, shape (3, N) [-].
    positions
        Rotor positions P, shape (3, N); the thesis uses the normalised S/sqrt(3) [-].
    kappa_m
        Thrust-to-drag coefficient [m].
    settings
        Angle range and step [deg].
    """
    n = int(np.floor((settings.angle_max_deg - settings.angle_min_deg) / settings.angle_step_deg + 1e-9)) + 1
    angles = settings.angle_min_deg + settings.angle_step_deg * np.arange(n)
    rows = []
    for angle in angles:
        sums = row_sums_at(directions, positions, kappa_m, float(angle))
        rows.append(FeasibilityRow(float(angle), *(float(v) for v in sums)))
    return rows

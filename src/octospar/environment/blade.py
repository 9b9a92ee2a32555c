"""The blade interior: oscillating centre line, walls and collisions (§1.2, §2.2, E10, Tables B.1-B.2).

Two geometries:

* ``thesis``: the linear tube of Eq. 3.41-3.42, walls at z = c_z +- (0.615 - 0.012 y) about the
  moving centre line, a point vehicle, walls in z only (as the thesis flies);
* ``spar``: the square box spar of Table B.2 (side H_cs(y), linear between sections), centred
  on Table B.1's section centres (relative to the first section) plus the oscillation, with
  the vehicle's radius; walls in x and z.

The centre-line functions take ``sin`` so they build CasADi expressions as well as numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from octospar.environment.spar import SECTION_X_M, SECTION_Z_M, SPAR_HEIGHT_M, SPAR_LENGTH_M
from octospar.params import Blade


def oscillation(blade: Blade, y, t, sin=np.sin):
    """Deflection of the centre line (x, z) at depth y [m] and time t [s] (Eq. 2.1-2.2 or E10)."""
    w = 2 * np.pi * blade.frequency_hz
    s = (y / blade.length_m) ** 2
    phase = w * (t - blade.phase_time_s)
    if blade.trajectory == "code":  # App. G.2: half the deflection, x leads by pi/2
        return 0.5 * blade.deflection_x_m * s * sin(phase + np.pi / 2), 0.5 * blade.deflection_z_m * s * sin(phase)
    return blade.deflection_x_m * s * sin(phase), blade.deflection_z_m * s * sin(phase + np.pi / 2)


def centre_line(blade: Blade, y, t):
    """Centre (x, z) of the cross-section at depth y and time t, numeric [m]."""
    dx, dz = oscillation(blade, y, t)
    if blade.geometry == "spar":
        dx = dx + np.interp(y, SPAR_LENGTH_M, SECTION_X_M) - SECTION_X_M[0]
        dz = dz + np.interp(y, SPAR_LENGTH_M, SECTION_Z_M) - SECTION_Z_M[0]
    return dx, dz


def half_width(blade: Blade, y):
    """Distance from the centre line to a wall at depth y [m] (<= 0 where the tube has closed)."""
    if blade.geometry == "spar":
        return np.interp(y, SPAR_LENGTH_M, SPAR_HEIGHT_M) / 2
    return blade.wall_offset_m - blade.wall_slope * np.asarray(y)


def walled_axes(blade: Blade) -> tuple[int, ...]:
    """Inertial axes (0: x, 2: z) with a wall on either side: z in the thesis's tube, x and z in the spar."""
    return (0, 2) if blade.geometry == "spar" else (2,)


def centre_expr(blade: Blade, y, t, axis: int):
    """Symbolic (CasADi) centre-line coordinate along inertial axis 0 (x) or 2 (z) [m]."""
    i = axis // 2  # the (x, z) pair's index
    d = oscillation(blade, y, t, sin=ca.sin)[i]
    if blade.geometry == "spar":
        yc = ca.fmin(ca.fmax(y, SPAR_LENGTH_M[0]), SPAR_LENGTH_M[-1])
        table = (SECTION_X_M, SECTION_Z_M)[i]
        d = d + ca.pw_lin(yc, SPAR_LENGTH_M, table) - table[0]
    return d


def clearance_expr(blade: Blade, x, y, z, t):
    """Symbolic distance from the vehicle's hull to the nearest wall [m] (<= 0: touching).

    A cheap screen inside the compiled plant; :func:`find_collision` decides the exact sample.
    """
    h = half_width_expr(blade, y)
    radius = blade.vehicle_radius_m if blade.geometry == "spar" else 0.0
    gaps = [h - ca.fabs((x, y, z)[axis] - centre_expr(blade, y, t, axis)) - radius for axis in walled_axes(blade)]
    return gaps[0] if len(gaps) == 1 else ca.fmin(*gaps)


def half_width_expr(blade: Blade, y):
    """Symbolic (CasADi) :func:`half_width` [m]."""
    if blade.geometry == "spar":
        yc = ca.fmin(ca.fmax(y, SPAR_LENGTH_M[0]), SPAR_LENGTH_M[-1])
        return ca.pw_lin(yc, SPAR_LENGTH_M, SPAR_HEIGHT_M) / 2
    return blade.wall_offset_m - blade.wall_slope * y


@dataclass(frozen=True)
class Collision:
    """The first contact with a wall: when, where, and which wall."""

    time_s: float
    y_m: float
    wall: str
    index: int


def clearances(blade: Blade, t: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> dict[str, np.ndarray]:
    """Distance from the vehicle's hull to each wall [m] (<= 0: touching), by wall name.

    Parameters
    ----------
    t, x, y, z
        Time [s] and inertial position [m] samples, equal length.

    Returns
    -------
    dict
        ``ceiling`` and ``floor`` (both geometries), ``wall +x`` and ``wall -x`` (spar only).
    """
    cx, cz = centre_line(blade, y, t)
    h = half_width(blade, y)
    radius = blade.vehicle_radius_m if blade.geometry == "spar" else 0.0
    ez = z - cz
    gaps = {"ceiling": h - ez - radius, "floor": h + ez - radius}
    if blade.geometry == "spar":
        ex = x - cx
        gaps.update({"wall +x": h - ex - radius, "wall -x": h + ex - radius})
    return gaps


def find_collision(blade: Blade, t: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> Collision | None:
    """First sample at which the vehicle touches a wall, or None.

    Parameters
    ----------
    t, x, y, z
        Time [s] and inertial position [m] samples, equal length.
    """
    first, which = None, None
    for name, gap in clearances(blade, t, x, y, z).items():
        idx = np.flatnonzero(gap <= 0)
        if idx.size and (first is None or idx[0] < first):
            first, which = int(idx[0]), name
    if first is None:
        return None
    assert which is not None  # set together with first
    return Collision(float(t[first]), float(y[first]), which, first)

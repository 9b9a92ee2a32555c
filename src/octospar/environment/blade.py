"""The blade interior: the moving centre line, walls, obstacles and collisions (§1.2, §2.2, E10, Tables B.1-B.2).

The walls are the flown geometry's (:func:`~octospar.environment.geometries.geometry_of`: the
thesis's tube, the spar, a duct, a pipe or one's own), about a centre line that the blade's
oscillation moves. Where the geometry does not take the vehicle as a point, its radius
``vehicle_radius_m`` counts. The centre-line functions take ``sin``, so they build CasADi expressions
as well as numbers.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from octospar.environment import obstacles
from octospar.environment.geometries import geometry_of
from octospar.environment.hull import Hull, vehicle_radius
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
    """Centre (x, z) of the cross-section at depth y [m] and time t [s], numeric [m]."""
    g = geometry_of(blade)
    dx, dz = oscillation(blade, y, t)
    return g.centre(dx, y, 0), g.centre(dz, y, 2)


def half_width(blade: Blade, y):
    """Distance from the centre line to the nearest wall at depth y [m] (<= 0 where it has closed)."""
    hx, hz = geometry_of(blade).half_sizes(y)
    return hz if hx is None else np.minimum(hx, hz)


def walled_axes(blade: Blade) -> tuple[int, ...]:
    """Inertial axes (0: x, 2: z) with a wall on either side: z in the thesis's tube, x and z elsewhere."""
    return geometry_of(blade).walled_axes


def centre_expr(blade: Blade, y, t, axis: int):
    """Symbolic (CasADi) centre-line coordinate along inertial axis 0 (x) or 2 (z) [m]."""
    d = oscillation(blade, y, t, sin=ca.sin)[axis // 2]
    return geometry_of(blade).centre(d, y, axis, sym=True)


def clearance_expr(blade: Blade, x, y, z, t, q=None, hull: Hull | None = None):
    """Symbolic distance from the vehicle's hull to the nearest wall [m] (<= 0: touching).

    A cheap screen inside the compiled plant; :func:`find_collision` decides the exact sample. ``hull``
    (with the attitude ``q``) replaces the sphere of ``vehicle_radius_m`` (:mod:`~octospar.environment.hull`).
    """
    g = geometry_of(blade)
    spheres = [(x, y, z, vehicle_radius(blade))] if hull is None else hull.points(x, y, z, q)
    out = []
    for px, py, pz, r in spheres:
        ex, ez = px - centre_expr(blade, py, t, 0), pz - centre_expr(blade, py, t, 2)
        out.append(g.clearance_expr(ex, ez, py, r))
        solids = obstacles.clearance_expr(blade.obstacles, ex, py, ez, r)
        if solids is not None:
            out.append(solids)
    return functools.reduce(ca.fmin, out)


@dataclass(frozen=True)
class Collision:
    """The first contact with a wall: when, where, and which wall."""

    time_s: float
    y_m: float
    wall: str
    index: int


def clearances(blade: Blade, t: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray, q: np.ndarray | None = None,
               hull: Hull | None = None) -> dict[str, np.ndarray]:  # fmt: skip
    """Distance from the vehicle's hull to each wall [m] (<= 0: touching), by wall name.

    Parameters
    ----------
    t, x, y, z
        Time [s] and inertial position [m] samples, equal length.
    q
        Attitude quaternions (4, n) [-], with ``hull``.
    hull
        The vehicle's spheres (:func:`~octospar.environment.hull.hull_of`); None: the sphere of
        ``vehicle_radius_m`` about the centre of mass.

    Returns
    -------
    dict
        ``ceiling`` and ``floor``, and ``wall +x`` and ``wall -x`` where the geometry has walls in x
        (a circle's wall is named by the quadrant nearest the vehicle, +inf under the other names),
        and ``obstacle <label>`` for each of the blade's obstacles.
    """
    if hull is not None and q is None:
        raise ValueError("a hull needs the attitude q")
    spheres = [(x, y, z, vehicle_radius(blade))] if hull is None else hull.points(x, y, z, q)
    merged: dict[str, np.ndarray] = {}
    for px, py, pz, r in spheres:
        cx, cz = centre_line(blade, py, t)
        gaps = geometry_of(blade).gaps(px - cx, pz - cz, py, r) | obstacles.gaps(blade.obstacles, px - cx, py,
                                                                                  pz - cz, r)  # fmt: skip
        merged = gaps if not merged else {k: np.minimum(merged[k], v) for k, v in gaps.items()}
    return merged


def find_collision(blade: Blade, t: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray,
                   q: np.ndarray | None = None, hull: Hull | None = None) -> Collision | None:  # fmt: skip
    """First sample at which the vehicle touches a wall, or None.

    Parameters
    ----------
    t, x, y, z
        Time [s] and inertial position [m] samples, equal length.
    q, hull
        The attitude (4, n) and the vehicle's spheres, as :func:`clearances` takes them.
    """
    first, which = None, None
    for name, gap in clearances(blade, t, x, y, z, q, hull).items():
        idx = np.flatnonzero(gap <= 0)
        if idx.size and (first is None or idx[0] < first):
            first, which = int(idx[0]), name
    if first is None:
        return None
    assert which is not None  # set together with first
    return Collision(float(t[first]), float(y[first]), which, first)

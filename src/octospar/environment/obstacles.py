"""Obstacles inside a geometry: the distance from the vehicle's hull to a box or a cylinder.

An :class:`~octospar.params.environment.Obstacle` is placed like the walls: (x, y, z) with y the
depth and x, z from the centre line at that depth, so a point's coordinates are (ex, y, ez), its
offsets from the centre line (:func:`~octospar.environment.blade.centre_line`) and its depth. The
distances are signed (negative inside) and exact for a box and for a flat-ended cylinder; with the
vehicle's radius taken off they are gaps like the walls' (<= 0: touching). The same formulas build
numbers (numpy) and CasADi expressions (``sym=True``), so the compiled plant screens for the
obstacles as it does for the walls.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from octospar.params.environment import Obstacle


def _ops(sym: bool):
    if sym:
        return ca.fmax, ca.fmin, ca.fabs, ca.sqrt
    return np.maximum, np.minimum, np.abs, np.sqrt


def distance(ob: Obstacle, ex, y, ez, sym: bool = False):
    """Signed distance from the point (ex, y, ez) to the obstacle's surface [m] (< 0 inside)."""
    fmax, fmin, fabs, sqrt = _ops(sym)
    p = (ex, y, ez)
    if ob.kind == "box":
        assert ob.min_m is not None and ob.max_m is not None
        q = [fabs(p[i] - (ob.min_m[i] + ob.max_m[i]) / 2) - (ob.max_m[i] - ob.min_m[i]) / 2 for i in range(3)]
        outside = sqrt(sum(fmax(qi, 0.0) ** 2 for qi in q))
        return outside + fmin(fmax(fmax(q[0], q[1]), q[2]), 0.0)
    assert ob.start_m is not None and ob.end_m is not None and ob.radius_m is not None
    a, b = np.array(ob.start_m, float), np.array(ob.end_m, float)
    length = float(np.linalg.norm(b - a))
    u = (b - a) / length
    d = [p[i] - (a[i] + b[i]) / 2 for i in range(3)]
    along = sum(d[i] * u[i] for i in range(3))
    radial = sqrt(fmax(sum(d[i] ** 2 for i in range(3)) - along**2, 0.0))
    q0, q1 = radial - ob.radius_m, fabs(along) - length / 2
    return sqrt(fmax(q0, 0.0) ** 2 + fmax(q1, 0.0) ** 2) + fmin(fmax(q0, q1), 0.0)


def gaps(obstacles: Sequence[Obstacle], ex, y, ez, radius: float) -> dict[str, np.ndarray]:
    """Distance from the hull (a sphere of ``radius`` [m] about (ex, y, ez)) to each obstacle [m], by
    ``obstacle <label>`` (a label used twice gets its index)."""
    out: dict[str, np.ndarray] = {}
    for i, ob in enumerate(obstacles):
        key = f"obstacle {ob.label}"
        out[key if key not in out else f"{key} ({i + 1})"] = distance(ob, ex, y, ez) - radius
    return out


def clearance_expr(obstacles: Sequence[Obstacle], ex, y, ez, radius: float):
    """Symbolic distance from the hull to the nearest obstacle [m], or None without obstacles."""
    dists = [distance(ob, ex, y, ez, sym=True) - radius for ob in obstacles]
    out = None
    for d in dists:
        out = d if out is None else ca.fmin(out, d)
    return out


def bounding_depths(ob: Obstacle) -> tuple[float, float]:
    """The depths [m] the obstacle spans (without the vehicle's radius)."""
    if ob.kind == "box":
        assert ob.min_m is not None and ob.max_m is not None
        return ob.min_m[1], ob.max_m[1]
    assert ob.start_m is not None and ob.end_m is not None and ob.radius_m is not None
    a, b = np.array(ob.start_m, float), np.array(ob.end_m, float)
    u = (b - a) / np.linalg.norm(b - a)
    reach = ob.radius_m * float(np.sqrt(max(1.0 - u[1] ** 2, 0.0)))  # the end discs' extent along y
    return min(a[1], b[1]) - reach, max(a[1], b[1]) + reach

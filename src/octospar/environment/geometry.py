"""Hollow structures the vehicle flies in: cross-sections along the depth y, as numbers and as CasADi.

A geometry gives its walls about its centre line; the blade's motion (:mod:`~octospar.environment.blade`)
moves all of it. Two kinds:

* :class:`Sections`: rectangles (inner height along z, width along x) or circles, given at depths
  and linear between them. Before the first section and after the last, their cross-section is held.
  The centres count relative to the first section's, where the flight starts.
* :class:`Tube`: the thesis's tube (Eq. 3.41-3.42). Its walls are at z = +-(offset - slope y) about
  the centre line, it has none in x, and the vehicle is a point.

``ex`` and ``ez`` are a position less the centre line's [m], and ``radius`` is the vehicle's (0 for a
point). With ``sym=True`` a method builds CasADi expressions. Otherwise it takes numbers or numpy
arrays.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from octospar.params.environment import Motion

#: strips of a circle's outline in the replay
CIRCLE_STRIPS = 24


def _table(y, depths: np.ndarray, values: np.ndarray, sym: bool):
    """Linear between the sections, held beyond the first and the last."""
    if sym:
        y = y if isinstance(y, (ca.SX, ca.MX)) else ca.SX(y)  # pw_lin is not defined for numbers (DM)
        return ca.pw_lin(ca.fmin(ca.fmax(y, depths[0]), depths[-1]), depths, values)
    return np.interp(y, depths, values)


class Geometry:
    """What every geometry gives: its walls about the centre line, and how the vehicle meets them.

    Attributes
    ----------
    name
        Its name (a built-in's, or a geometry file's).
    shape
        ``rectangle`` or ``circle``.
    point_vehicle
        True if the vehicle's radius is not counted (the thesis's tube).
    motion
        The blade motion the geometry sets (a still lab pipe), or None for the scenario's.
    note
        What its depths are measured from (figure captions).
    """

    name: str
    shape: str
    point_vehicle: bool = False
    motion: Motion | None = None
    note: str = "depth y from where the flight starts"

    def half_sizes(self, y, sym: bool = False):
        """(x, z) distances from the centre line to the walls at depth y [m].

        x is None where there are no walls in x. A circle gives its radius twice.
        """
        raise NotImplementedError

    def centre(self, deflection, y, axis: int, sym: bool = False):
        """The centre line along axis 0 (x) or 2 (z): the blade's deflection plus the section's centre [m]."""
        return deflection

    @property
    def walled_axes(self) -> tuple[int, ...]:
        """Inertial axes (0: x, 2: z) that have a wall on either side."""
        return (2,) if self.shape == "rectangle" and self.half_sizes(0.0)[0] is None else (0, 2)

    def gaps(self, ex, ez, y, radius: float) -> dict[str, np.ndarray]:
        """Distance from the hull to each wall by name [m] (<= 0: touching).

        The names are ``ceiling``, ``floor``, ``wall +x`` and ``wall -x``. A circle's wall is named by
        the quadrant nearest the vehicle, and the other names are +inf there.
        """
        hx, hz = self.half_sizes(y)
        if self.shape == "circle":
            gap = hz - np.hypot(ex, ez) - radius
            up, side = np.abs(ez) >= np.abs(ex), np.inf
            return {"ceiling": np.where(up & (ez >= 0), gap, side), "floor": np.where(up & (ez < 0), gap, side),
                    "wall +x": np.where(~up & (ex >= 0), gap, side), "wall -x": np.where(~up & (ex < 0), gap, side)}  # fmt: skip
        out = {"ceiling": hz - ez - radius, "floor": hz + ez - radius}
        if hx is not None:
            out.update({"wall +x": hx - ex - radius, "wall -x": hx + ex - radius})
        return out

    def clearance_expr(self, ex, ez, y, radius: float):
        """Symbolic distance from the hull to the nearest wall [m] (<= 0: touching)."""
        hx, hz = self.half_sizes(y, sym=True)
        if self.shape == "circle":
            return hz - ca.sqrt(ex**2 + ez**2) - radius
        gaps = [h - ca.fabs(e) - radius for h, e in ((hx, ex), (hz, ez)) if h is not None]
        return gaps[0] if len(gaps) == 1 else ca.fmin(*gaps)

    def vertical_gaps(self, ex, ez, y):
        """Symbolic distances (floor, ceiling) from the centre of mass along z [m] (the ``centre`` model)."""
        _, hz = self.half_sizes(y, sym=True)
        if self.shape == "circle":
            hz = ca.sqrt(ca.fmax(hz**2 - ex**2, 0.0))  # the circle's chord through the vehicle
        return hz + ez, hz - ez

    def disc_walls(self, ex, ez, y) -> Callable[[ca.SX], list[tuple[ca.SX | ca.DM, ca.SX]]]:
        """For the ``rotors`` model: a function of a disc's offset from the centre of mass (inertial, 3)
        giving, per wall, its inward unit normal and the disc's distance from it [m].

        A rectangle gives every disc all of its walls. A circle gives the one nearest the disc, along
        the disc's radial direction from the centre line.
        """
        hx, hz = self.half_sizes(y, sym=True)
        if self.shape == "circle":

            def nearest(offset):
                rx, rz = ex + offset[0], ez + offset[2]
                r = ca.sqrt(rx**2 + rz**2 + 1e-12)
                return [(ca.vertcat(-rx / r, 0, -rz / r), hz - r)]

            return nearest
        walls: list[tuple[tuple[float, ...], ca.SX]] = []
        for axis, h, d in ((0, hx, ex), (2, hz, ez)):
            if h is None:
                continue
            e = tuple(float(i == axis) for i in range(3))  # the wall at -h (normal +e) and the one at +h (-e)
            walls += [(e, h + d), (tuple(-c for c in e), h - d)]
        return lambda offset: [(ca.DM(n), dist + ca.dot(ca.DM(n), offset)) for n, dist in walls]

    def outline(self, y) -> list[tuple]:
        """The walls near depth(s) y as strips along y, each (x1, x2, z1, z2): its two edges [m] about
        the centre line (for drawing; the tube shows a 0.4 m margin of floor and ceiling in x)."""
        hx, hz = self.half_sizes(y)
        if self.shape == "circle":
            r = np.maximum(hz, 0.0)
            a = np.linspace(0.0, 2 * np.pi, CIRCLE_STRIPS + 1)
            return [(r * np.cos(a[k]), r * np.cos(a[k + 1]), r * np.sin(a[k]), r * np.sin(a[k + 1]))
                    for k in range(CIRCLE_STRIPS)]  # fmt: skip
        hz = np.maximum(hz, 0.0)
        side = hz + 0.4 if hx is None else np.maximum(hx, 0.0)
        strips = [(-side, side, -hz, -hz), (-side, side, hz, hz)]  # floor, ceiling
        if hx is not None:
            strips += [(-side, -side, -hz, hz), (side, side, -hz, hz)]
        return strips


@dataclass(frozen=True, eq=False)
class Sections(Geometry):
    """Cross-sections at increasing depths, linear between them: rectangles or circles.

    Parameters
    ----------
    name, shape
        The geometry's name, and ``rectangle`` or ``circle``.
    depth_m
        The sections' depths, increasing [m].
    height_m, width_m
        A rectangle's inner height (z) and width (x) at each depth [m].
    diameter_m
        A circle's inner diameter at each depth [m].
    centre_x_m, centre_z_m
        The sections' centres [m]; only their changes from the first section count.
    motion, note
        See :class:`Geometry`.
    """

    name: str
    shape: str
    depth_m: np.ndarray
    height_m: np.ndarray | None = None
    width_m: np.ndarray | None = None
    diameter_m: np.ndarray | None = None
    centre_x_m: np.ndarray | None = None
    centre_z_m: np.ndarray | None = None
    motion: Motion | None = None
    note: str = "depth y from where the flight starts"

    def half_sizes(self, y, sym: bool = False):
        """See :meth:`Geometry.half_sizes`."""
        if self.shape == "circle":
            assert self.diameter_m is not None
            r = _table(y, self.depth_m, self.diameter_m, sym) / 2
            return r, r
        assert self.height_m is not None and self.width_m is not None
        return _table(y, self.depth_m, self.width_m, sym) / 2, _table(y, self.depth_m, self.height_m, sym) / 2

    def centre(self, deflection, y, axis: int, sym: bool = False):
        """See :meth:`Geometry.centre`."""
        table = self.centre_x_m if axis == 0 else self.centre_z_m
        if table is None or not np.any(table - table[0]):
            return deflection
        return deflection + _table(y, self.depth_m, table, sym) - table[0]


@dataclass(frozen=True, eq=False)
class Tube(Geometry):
    """The thesis's tube (Eq. 3.41-3.42): walls at z = +-(offset_m - slope y), none in x, a point vehicle.

    Parameters
    ----------
    offset_m
        Half height at y = 0 [m].
    slope
        How fast the half height closes [m/m].
    """

    offset_m: float
    slope: float
    name: str = "thesis"
    shape: str = "rectangle"
    point_vehicle: bool = True
    note: str = ("the tube of Eq. 3.41-3.42, depth y from where the flight starts, which the tube's formula puts "
                 "at the first spar section, 10.6 m from the root (E27)")  # fmt: skip

    def half_sizes(self, y, sym: bool = False):
        """See :meth:`Geometry.half_sizes`: no walls in x."""
        return None, self.offset_m - self.slope * (y if sym else np.asarray(y))


def sections_of(name: str, shape: str, sections: Sequence, motion: Motion | None = None, note: str | None = None):
    """A :class:`Sections` geometry of :class:`~octospar.params.environment.Section` records."""
    col = lambda f: None if getattr(sections[0], f) is None else np.array([getattr(s, f) for s in sections], float)  # noqa: E731
    extra = {} if note is None else {"note": note}
    depth = np.array([s.depth_m for s in sections], float)
    return Sections(name, shape, depth, col("height_m"), col("width_m"), col("diameter_m"),
                    col("centre_x_m"), col("centre_z_m"), motion, **extra)  # fmt: skip

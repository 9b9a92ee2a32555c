"""How much of the wall the camera saw: patches of the geometry's inner wall, seen or not along a flight.

The wall between two depths is cut into patches of about ``patch_m`` along the depth and around the
section's outline. The outline is the flown geometry's, walked from a stated origin:

* a rectangle: the floor from -x to +x, the +x wall upwards, the ceiling from +x to -x, the -x wall
  downwards (origin: the floor's -x corner);
* the thesis's tube (no walls in x): the floor from -x to +x, then the ceiling from +x to -x, each
  over x within +-(hz + 0.4) m as :meth:`~octospar.environment.Geometry.outline` draws them;
* a circle: counter-clockwise seen from the entrance (+x towards +z), from the point at +x.

A wall keeps its number of patches at every depth; where the section narrows, they narrow with it,
and each patch's area is its true one at its depth. ``around_edges_m`` are the arc lengths where
each wall is widest over the depth range.

A patch is seen at a sample of the flight when its centre is within the camera's range of the
vehicle's centre, within half the field of view of its optical axis (the body's ``direction``
turned by the attitude), and the wall faces the camera. Everything is counted about the moving
centre line (:func:`~octospar.environment.centre_line`): the walls are fixed there, and the
blade's rotation is ignored (the vehicle's offset from the centre line and its attitude are taken as
they are). Occlusion by obstacles is ignored; the section is convex, so the walls do not hide each
other.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from octospar.environment import centre_line, geometry_of
from octospar.inspection.spec import Camera
from octospar.params import Blade

#: the walls' names and codes, in the order the outline walks them
WALLS = ("floor", "wall +x", "ceiling", "wall -x", "wall")
_MARGIN_M = 0.4  # the tube's drawn floor and ceiling reach this far past hz in x
_CHUNK = 2048  # samples per batch against one row of patches


def _walls_of(blade: Blade) -> tuple[str, ...]:
    g = geometry_of(blade)
    if g.shape == "circle":
        return ("wall",)
    return WALLS[:4] if g.half_sizes(0.0)[0] is not None else ("floor", "ceiling")


def _sizes(blade: Blade, y) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) half sizes at y [m], >= 0; the tube's x is its drawn floor's half width."""
    hx, hz = geometry_of(blade).half_sizes(np.asarray(y, dtype=float))
    hz = np.maximum(np.asarray(hz, dtype=float), 0.0)
    return (hz + _MARGIN_M if hx is None else np.maximum(np.asarray(hx, dtype=float), 0.0)), hz


def _length(code: np.ndarray, hx: np.ndarray, hz: np.ndarray) -> np.ndarray:
    """Length of wall ``code`` around the outline [m] (broadcast)."""
    return np.select([code == 4, (code == 0) | (code == 2)], [2 * np.pi * hz, 2 * hx], 2 * hz)


def _surface(blade: Blade, code: np.ndarray, s: np.ndarray, y: np.ndarray, slope_x, slope_z):
    """Points (..., 3) at fraction s along wall ``code`` at depth y, and the inward unit normals (..., 3).

    ``slope_x``, ``slope_z`` are dhx/dy and dhz/dy [-] (a tilted wall's normal leans along y).
    """
    code, s, y = np.broadcast_arrays(code, s, y)
    hx, hz = _sizes(blade, y)
    th = 2 * np.pi * s
    x = np.select([code == 0, code == 1, code == 2, code == 3], [hx * (2 * s - 1), hx, hx * (1 - 2 * s), -hx],
                  hz * np.cos(th))  # fmt: skip
    z = np.select([code == 0, code == 1, code == 2, code == 3], [-hz, hz * (2 * s - 1), hz, hz * (1 - 2 * s)],
                  hz * np.sin(th))  # fmt: skip
    zero, one = np.zeros_like(x), np.ones_like(x)
    slope_x, slope_z = np.broadcast_to(slope_x, x.shape), np.broadcast_to(slope_z, x.shape)
    n = np.stack([np.select([code == 1, code == 3, code == 4], [-one, one, -np.cos(th)], zero),
                  np.where((code == 1) | (code == 3), slope_x, slope_z),
                  np.select([code == 0, code == 2, code == 4], [one, -one, -np.sin(th)], zero)], axis=-1)  # fmt: skip
    return np.stack([x, y, z], axis=-1), n / np.linalg.norm(n, axis=-1, keepdims=True)


@dataclass(frozen=True)
class Coverage:
    """The wall patches the camera saw between two depths.

    Attributes
    ----------
    fraction : float
        Seen wall area over the wall area between the depths [-].
    wall_area_m2, seen_area_m2 : float
        The wall's area and the seen patches' [m^2].
    depth_edges_m : numpy.ndarray
        Patch edges along the depth, (nd + 1,) [m].
    around_edges_m : numpy.ndarray
        Patch edges around the outline, (na + 1,): arc length from the outline's origin where each wall
        is widest (the module's docstring says where the origin is and which way it runs) [m].
    seen : numpy.ndarray
        (nd, na) bool: seen at some sample.
    walls : tuple of str
        The walls in the outline's order (``floor``, ``wall +x``, ``ceiling``, ``wall -x``, or ``wall``
        for a circle).
    wall_columns : numpy.ndarray
        (len(walls) + 1,) int: wall w's patches are columns wall_columns[w] to wall_columns[w + 1] - 1.
    """

    fraction: float
    wall_area_m2: float
    seen_area_m2: float
    depth_edges_m: np.ndarray
    around_edges_m: np.ndarray
    seen: np.ndarray
    walls: tuple[str, ...] = ()
    wall_columns: np.ndarray = field(default_factory=lambda: np.zeros(1, dtype=int))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: lists, ``seen`` as one string of 0/1 per depth row."""
        return {"fraction": float(self.fraction), "wall_area_m2": float(self.wall_area_m2),
                "seen_area_m2": float(self.seen_area_m2), "depth_edges_m": np.round(self.depth_edges_m, 6).tolist(),
                "around_edges_m": np.round(self.around_edges_m, 6).tolist(),
                "seen": ["".join("1" if v else "0" for v in row) for row in np.asarray(self.seen, bool)],
                "walls": list(self.walls), "wall_columns": [int(c) for c in self.wall_columns]}  # fmt: skip

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Coverage:
        """The inverse of :meth:`to_dict` (``seen`` also as lists of 0/1 or booleans)."""
        rows = [[c == "1" for c in row] if isinstance(row, str) else [bool(v) for v in row] for row in d["seen"]]
        edges_y, edges_a = np.asarray(d["depth_edges_m"], float), np.asarray(d["around_edges_m"], float)
        seen = np.array(rows, dtype=bool).reshape(len(edges_y) - 1, len(edges_a) - 1)
        return cls(float(d["fraction"]), float(d["wall_area_m2"]), float(d["seen_area_m2"]), edges_y, edges_a, seen,
                   tuple(d.get("walls", ())), np.asarray(d.get("wall_columns", [0]), dtype=int))  # fmt: skip

    def _columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each column's wall code and its start and end fractions along its wall [-]."""
        na = len(self.around_edges_m) - 1
        cols = np.arange(na)
        w = np.searchsorted(self.wall_columns, cols, side="right") - 1
        lo, hi = self.around_edges_m[self.wall_columns[w]], self.around_edges_m[self.wall_columns[w + 1]]
        span = np.where(hi > lo, hi - lo, 1.0)
        code = np.array([WALLS.index(name) for name in self.walls])[w]
        return code, (self.around_edges_m[cols] - lo) / span, (self.around_edges_m[cols + 1] - lo) / span

    def wall_points(self, blade: Blade, column, u, y, inset_m: float = 0.0) -> np.ndarray:
        """Points (..., 3) on the wall in the centre-line frame (ex, y, ez) [m].

        Parameters
        ----------
        blade
            The blade the coverage was counted in (its geometry).
        column
            Patch column(s) (int, 0..na-1).
        u
            Where across the column: 0 its start edge, 1 its end edge [-].
        y
            Depth(s) [m].
        inset_m
            Moved this far inside, along the wall's normal (across the section) [m].
        """
        code, s0, s1 = self._columns()
        column = np.asarray(column, dtype=int)
        s = s0[column] + np.asarray(u, dtype=float) * (s1 - s0)[column]
        points, normals = _surface(blade, code[column], s, np.asarray(y, dtype=float), 0.0, 0.0)
        return points + inset_m * normals

    def patch_centres(self, blade: Blade) -> np.ndarray:
        """The patches' centres (nd, na, 3) in the centre-line frame (ex, y, ez) [m], for drawing."""
        y = (self.depth_edges_m[:-1] + self.depth_edges_m[1:]) / 2
        cols = np.arange(len(self.around_edges_m) - 1)
        return self.wall_points(blade, cols[None, :], 0.5, y[:, None])


def _layout(blade: Blade, depth_edges: np.ndarray, patch_m: float):
    """Walls, their column starts, the around edges and each column's (code, s0, s1)."""
    walls = _walls_of(blade)
    codes = np.array([WALLS.index(w) for w in walls])
    hx, hz = _sizes(blade, depth_edges)
    widest = [float(np.max(_length(np.array(c), hx, hz))) for c in codes]
    counts = [max(1, int(np.ceil(L / patch_m - 1e-9))) for L in widest]
    starts = np.concatenate([[0], np.cumsum(counts)]).astype(int)
    offsets = np.concatenate([[0.0], np.cumsum(widest)])
    around = np.concatenate([offsets[w] + np.linspace(0.0, widest[w], counts[w] + 1)[:-1] for w in range(len(walls))]
                            + [offsets[-1:]])  # fmt: skip
    code = np.repeat(codes, counts)
    s0 = np.concatenate([np.arange(c) / c for c in counts])
    return walls, starts, around, code, s0, s0 + np.repeat([1.0 / c for c in counts], counts)


def _samples(t, p, q, every_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t, p and q every ``every_s`` (p linear, q normalised linear between neighbours) and at the end."""
    t, p, q = np.asarray(t, float).ravel(), np.asarray(p, float).reshape(-1, 3), np.asarray(q, float).reshape(-1, 4)
    if not len(t) == len(p) == len(q) or len(t) == 0:
        raise ValueError(f"t, p and q must have equal lengths (got {len(t)}, {len(p)}, {len(q)})")
    if len(t) == 1:
        return t, p, q / np.linalg.norm(q, axis=1, keepdims=True)
    ts = np.arange(t[0], t[-1], every_s)
    ts = np.append(ts, t[-1]) if ts[-1] < t[-1] else ts
    ps = np.column_stack([np.interp(ts, t, p[:, i]) for i in range(3)])
    k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, len(t) - 2)
    w = np.clip((ts - t[k]) / np.maximum(t[k + 1] - t[k], 1e-12), 0.0, 1.0)[:, None]
    q1 = q[k + 1] * np.where(np.sum(q[k] * q[k + 1], axis=1, keepdims=True) < 0, -1.0, 1.0)
    qs = (1 - w) * q[k] + w * q1
    return ts, ps, qs / np.linalg.norm(qs, axis=1, keepdims=True)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R(q) v for each quaternion (n, 4), scalar first (the rows of :func:`~octospar.model.quaternion.rotation_np`)."""
    q0, q1, q2, q3 = q.T
    x, y, z = v
    return np.column_stack([
        (q0**2 + q1**2 - q2**2 - q3**2) * x + 2 * (q1 * q2 - q0 * q3) * y + 2 * (q0 * q2 + q1 * q3) * z,
        2 * (q1 * q2 + q0 * q3) * x + (q0**2 - q1**2 + q2**2 - q3**2) * y + 2 * (q2 * q3 - q0 * q1) * z,
        2 * (q1 * q3 - q0 * q2) * x + 2 * (q0 * q1 + q2 * q3) * y + (q0**2 - q1**2 - q2**2 + q3**2) * z,
    ])  # fmt: skip


def coverage(blade: Blade, camera: Camera, t, p, q, depth_range_m: tuple[float, float], *, every_s: float = 0.05,
             patch_m: float = 0.1) -> Coverage:  # fmt: skip
    """The wall area between two depths that the camera saw along a flight.

    Parameters
    ----------
    blade
        The blade flown (its geometry and motion).
    camera
        The camera: ``direction`` (body axes), ``fov_deg`` (full cone angle) and ``range_m``.
    t, p, q
        Time (n,) [s], increasing; world position (n, 3) [m]; attitude quaternion (n, 4), scalar first [-].
    depth_range_m
        The depths (from, to) whose wall counts [m].
    every_s
        The flight is sampled this often (interpolated) [s].
    patch_m
        Patch size along the depth and around the outline [m].

    Returns
    -------
    Coverage
        The patches and which were seen; fraction 0 where the wall has no area.

    Notes
    -----
    The walls are fixed about the moving centre line and the blade's rotation is ignored; obstacles do
    not hide the wall (see the module's docstring).
    """
    lo, hi = (float(v) for v in depth_range_m)
    if not hi > lo or patch_m <= 0 or every_s <= 0:
        raise ValueError(f"need depth_range_m increasing and patch_m, every_s > 0 (got {depth_range_m}, "
                         f"{patch_m}, {every_s})")  # fmt: skip
    depth_edges = np.linspace(lo, hi, max(1, int(np.ceil((hi - lo) / patch_m - 1e-9))) + 1)
    walls, starts, around, code, s0, s1 = _layout(blade, depth_edges, patch_m)
    y_mid, dy = (depth_edges[:-1] + depth_edges[1:]) / 2, np.diff(depth_edges)
    hx, hz = _sizes(blade, depth_edges)
    slope_x, slope_z = (np.diff(hx) / dy)[:, None], (np.diff(hz) / dy)[:, None]
    centres, normals = _surface(blade, code[None, :], ((s0 + s1) / 2)[None, :], y_mid[:, None], slope_x, slope_z)
    tilt = np.sqrt(1 + np.where((code == 1) | (code == 3), slope_x, slope_z) ** 2)
    hx_m, hz_m = _sizes(blade, y_mid)
    area = (s1 - s0)[None, :] * _length(code[None, :], hx_m[:, None], hz_m[:, None]) * (dy[:, None] * tilt)

    ts, ps, qs = _samples(t, p, q, every_s)
    cx, cz = centre_line(blade, ps[:, 1], ts)
    cams = np.column_stack([ps[:, 0] - cx, ps[:, 1], ps[:, 2] - cz])
    direction = np.asarray(camera.direction, dtype=float)
    axes = _rotate(qs, direction / np.linalg.norm(direction))
    order = np.argsort(cams[:, 1], kind="stable")
    cams, axes = cams[order], axes[order]
    r, cos_half = float(camera.range_m), float(np.cos(np.radians(camera.fov_deg) / 2))
    first = np.searchsorted(cams[:, 1], y_mid - r, side="left")
    last = np.searchsorted(cams[:, 1], y_mid + r, side="right")
    seen = np.zeros(area.shape, dtype=bool)
    for i in np.flatnonzero(last > first):
        for a in range(first[i], last[i], _CHUNK):
            b = min(a + _CHUNK, last[i])
            d = centres[i][None, :, :] - cams[a:b, None, :]  # (m, na, 3) camera to patch
            dist = np.sqrt(np.einsum("mak,mak->ma", d, d))
            ok = (dist <= r) & (np.einsum("mak,mk->ma", d, axes[a:b]) >= cos_half * dist)
            ok &= np.einsum("mak,ak->ma", d, normals[i]) < 0
            seen[i] |= ok.any(axis=0)
    wall_area, seen_area = float(area.sum()), float(area[seen].sum())
    return Coverage(seen_area / wall_area if wall_area > 0 else 0.0, wall_area, seen_area, depth_edges, around, seen,
                    walls, starts)  # fmt: skip

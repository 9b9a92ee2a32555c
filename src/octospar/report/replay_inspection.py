"""The replay's inspection layer: an inspection flight's stations, planned path, camera and coverage, and
the blade's obstacles moving with the walls (:mod:`octospar.report.replay` draws them when they are there).

An inspection flight's folder holds ``inspection.json`` (the mission's stations, planned path, camera,
coverage and metrics). The coverage is drawn where the walls are at t = 0 (seen patches green, the
others grey); the obstacles and the camera's optical axis and cone move with the frames.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from octospar.environment import centre_line, geometry_of
from octospar.environment.geometry import CIRCLE_STRIPS
from octospar.environment.obstacles import bounding_depths
from octospar.errors import InputError
from octospar.inspection.coverage import Coverage
from octospar.model.quaternion import rotation_np
from octospar.params.environment import Obstacle
from octospar.report.run_folder import FlightRecord, read_json

#: an inspection flight's own file in its folder
INSPECTION_FILE = "inspection.json"


def _r(a) -> list:
    """Rounded to 0.1 mm (or 1e-4 of a unit): the file stays small, the picture the same."""
    return np.round(np.asarray(a, dtype=float), 4).tolist()


def _xyz(points: np.ndarray) -> dict[str, list]:
    """x, y, z lists of (3, m) points, NaN (a break in a line) as None."""
    return {axis: [None if np.isnan(v) else v for v in _r(points[i])] for i, axis in enumerate("xyz")}


def read_inspection(folder: Path) -> dict[str, Any] | None:
    """The folder's ``inspection.json`` (an inspection flight's), or None where there is none.

    Raises
    ------
    InputError
        The file is not readable JSON or not an object.
    """
    path = Path(folder) / INSPECTION_FILE
    return read_json(path) if path.is_file() else None


def _solid(ob: Obstacle, n: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (3, m) about the centre line (ex, y, ez) [m] and triangles (3, k) of an obstacle's surface.

    A box is 8 corners and 12 triangles; a cylinder rings of ``n`` points at most 1 m apart along its
    axis, and its flat ends.
    """
    if ob.kind == "box":
        lo, hi = np.array(ob.min_m, float), np.array(ob.max_m, float)
        bits = (np.arange(8)[:, None] >> np.arange(3)) & 1  # corner b: x from bit 0, y bit 1, z bit 2
        faces = [(0, 2, 6, 4), (1, 3, 7, 5), (0, 1, 5, 4), (2, 3, 7, 6), (0, 1, 3, 2), (4, 5, 7, 6)]
        tri = [(a, b, c) for a, b, c, d in faces] + [(a, c, d) for a, b, c, d in faces]
        return (lo + bits * (hi - lo)).T, np.array(tri).T
    a, b, r = np.array(ob.start_m, float), np.array(ob.end_m, float), float(ob.radius_m or 0.0)
    u = (b - a) / np.linalg.norm(b - a)
    e1 = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    phi = 2 * np.pi * np.arange(n) / n
    rings = max(1, int(np.ceil(np.linalg.norm(b - a) / 1.0)))
    along = a + np.linspace(0.0, 1.0, rings + 1)[:, None] * (b - a)  # (rings + 1, 3)
    circle = r * (np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2)  # (n, 3)
    verts = np.vstack([(along[:, None, :] + circle[None]).reshape(-1, 3), a, b])
    m, nxt, ring = np.arange(n), (np.arange(n) + 1) % n, np.arange(rings)[:, None] * n
    side = [
        np.c_[(ring + m).ravel(), (ring + nxt).ravel(), (ring + n + m).ravel()],
        np.c_[(ring + nxt).ravel(), (ring + n + nxt).ravel(), (ring + n + m).ravel()],
    ]
    ca, cb = len(verts) - 2, len(verts) - 1
    ends = [np.c_[np.full(n, ca), m, nxt], np.c_[np.full(n, cb), rings * n + nxt, rings * n + m]]
    return verts.T, np.vstack(side + ends).T


def _obstacles_near(rec: FlightRecord, solids: list, y_v: float, t: float, span_m: float) -> dict[str, Any]:
    """A mesh3d trace's x, y, z, i, j, k of the obstacles within ``span_m`` of depth y_v, moved with the blade to t."""
    verts, tris, count = [], [], 0
    for (lo, hi), v, tri in solids:
        if lo <= y_v + span_m and hi >= y_v - span_m:
            verts.append(v)
            tris.append(tri + count)
            count += v.shape[1]
    if not verts:
        return {"x": [], "y": [], "z": [], "i": [], "j": [], "k": []}
    v, tri = np.hstack(verts), np.hstack(tris)
    cx, cz = centre_line(rec.config.blade, v[1], t)
    return {**_xyz(np.vstack([v[0] + cx, v[1], v[2] + cz])), **{a: tri[n].tolist() for n, a in enumerate("ijk")}}


def _camera_view(rec: FlightRecord, k: int, camera: tuple[np.ndarray, float, float], cone_m: float = 0.3) -> np.ndarray:
    """The optical axis to the camera's range and its cone to ``cone_m`` at sample k, a (3, m) polyline [m].

    ``camera`` is (direction in body axes, full cone angle [deg], range [m]).
    """
    (d, fov, reach), R, c = camera, rotation_np(rec.q[k]), rec.p[k]
    a = R @ (d / np.linalg.norm(d))
    e1 = np.cross(a, [0.0, 0.0, 1.0] if abs(a[2]) < 0.9 else [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2, half = np.cross(a, e1), np.radians(fov) / 2
    phi = 2 * np.pi * np.arange(13) / 12
    length = min(cone_m, reach)
    around = np.outer(e1, np.cos(phi)) + np.outer(e2, np.sin(phi))
    rim = c[:, None] + length * (np.cos(half) * a[:, None] + np.sin(half) * around)
    gap = np.full((3, 1), np.nan)
    edges = [np.c_[c, rim[:, i], gap] for i in (0, 3, 6, 9)]
    return np.hstack([np.c_[c, c + reach * a, gap], *edges, rim])


def moving_extras(rec: FlightRecord, mission: dict[str, Any] | None, span_m: float) -> list[tuple[dict, Any]]:
    """The moving traces beyond :data:`MOVING`: the obstacles near the vehicle, and the inspection camera."""
    out: list[tuple[dict, Any]] = []
    blade, p, t = rec.config.blade, rec.p, rec.t
    if blade.obstacles:
        solids = [(bounding_depths(ob), *_solid(ob)) for ob in blade.obstacles]
        labels = ", ".join(dict.fromkeys(ob.label for ob in blade.obstacles))
        style = {"type": "mesh3d", "name": f"obstacles: {labels}", "color": "#8c564b", "opacity": 0.8,
                 "flatshading": True, "showlegend": True, "hoverinfo": "name"}  # fmt: skip
        out.append(
            (style, lambda k: {"type": "mesh3d", **_obstacles_near(rec, solids, float(p[k, 1]), float(t[k]), span_m)})
        )
    camera = (mission or {}).get("camera")
    if camera is not None:
        try:
            cam = (np.asarray(camera["direction"], dtype=float).reshape(3), float(camera["fov_deg"]),
                   float(camera["range_m"]))  # fmt: skip
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(
                f"{Path(rec.folder) / INSPECTION_FILE}: malformed camera ({type(exc).__name__}: {exc})"
            ) from None
        style = {"mode": "lines", "name": f"camera: axis to {cam[2]:g} m, {cam[1]:g} deg cone",
                 "line": {"color": "#9467bd", "width": 3}, "hoverinfo": "name"}  # fmt: skip
        out.append((style, lambda k: {"type": "scatter3d", **_xyz(_camera_view(rec, k, cam))}))
    return out


#: how far a drawn coverage cell runs along the depth at most [m] (the centre line curves), and how far
#: inside the wall it is drawn (not to flicker where it meets the walls' own trace) [m]
_RUN_M, _INSET_M = 1.0, 0.004


def _breaks(changes: np.ndarray, every: int) -> list[int]:
    """Indices 0..n at which cells start (where ``changes`` (n,) is True, and every ``every``), and n."""
    n = len(changes)
    return np.flatnonzero(changes | (np.arange(n) % every == 0)).tolist() + [n]


def _coverage_mesh(rec: FlightRecord, cov: Coverage) -> dict[str, Any]:
    """One mesh3d trace of the coverage's patches where the walls are at t = 0, 4 mm inside them, coloured by
    seen (green) or not (grey).

    Each wall is one grid whose cells merge the patches that rows and columns of equal patches allow (at
    most :data:`_RUN_M` along the depth, not across a section's depth where the walls bend, and a circle's
    arc at most 1/24 of it), so that the file stays small and the cells meet without cracks.
    """
    blade, edges, seen = rec.config.blade, cov.depth_edges_m, np.asarray(cov.seen, bool)
    nd = seen.shape[0]
    hx, hz = geometry_of(blade).half_sizes(edges)
    cx, cz = centre_line(blade, edges, 0.0)
    kink = np.zeros(nd, bool)
    for v in (hz, cx, cz, hz if hx is None else hx):
        slope = np.diff(np.broadcast_to(np.asarray(v, float), edges.shape)) / np.diff(edges)
        kink[1:] |= np.abs(np.diff(slope)) > 1e-3
    per_run = max(1, int(round(_RUN_M / max(float(np.min(np.diff(edges))), 1e-9))))
    verts, tris, value, count = [], [], [], 0
    for w in range(len(cov.walls)):
        a, b = int(cov.wall_columns[w]), int(cov.wall_columns[w + 1])
        sw = seen[:, a:b]
        rows = _breaks(kink | np.r_[False, np.any(sw[1:] != sw[:-1], axis=1)], per_run)
        per_arc = max(1, round((b - a) / CIRCLE_STRIPS)) if cov.walls[w] == "wall" else b - a
        cols = _breaks(np.r_[False, np.any(sw[:, 1:] != sw[:, :-1], axis=0)], per_arc)
        c = np.array(cols)
        column, u = np.minimum(a + c, b - 1), np.where(c < b - a, 0.0, 1.0)
        y = edges[np.array(rows)][:, None]
        verts.append(cov.wall_points(blade, column[None, :], u[None, :], y, _INSET_M).reshape(-1, 3))
        nr, nc = len(rows) - 1, len(cols) - 1
        v00 = count + (np.arange(nr)[:, None] * (nc + 1) + np.arange(nc)[None, :]).ravel()
        tris.append(np.c_[np.r_[v00, v00], np.r_[v00 + 1, v00 + nc + 2], np.r_[v00 + nc + 2, v00 + nc + 1]])
        value.append(np.tile(sw[np.array(rows[:-1])][:, np.array(cols[:-1])].ravel(), 2))
        count += (nr + 1) * (nc + 1)
    v, tri = np.vstack(verts), np.vstack(tris)
    x0, z0 = centre_line(blade, v[:, 1], 0.0)
    return {"type": "mesh3d", **_xyz(np.vstack([v[:, 0] + x0, v[:, 1], v[:, 2] + z0])),
            "i": tri[:, 0].tolist(), "j": tri[:, 1].tolist(), "k": tri[:, 2].tolist(),
            "intensity": np.concatenate(value).astype(int).tolist(), "intensitymode": "cell",
            "colorscale": [[0.0, "#d0d0d0"], [1.0, "#2ca02c"]], "cmin": 0, "cmax": 1, "showscale": False,
            "opacity": 0.6, "flatshading": True, "hoverinfo": "name", "showlegend": True,
            "name": f"coverage at t = 0: {cov.fraction:.0%} seen (green)"}  # fmt: skip


def inspection_traces(rec: FlightRecord, mission: dict[str, Any], max_points: int) -> list[dict]:
    """The mission's static traces: its planned path, its stations and the wall's coverage.

    Raises
    ------
    InputError
        ``inspection.json`` is malformed (names the file).
    """
    out: list[dict] = []
    try:
        planned = mission.get("planned") or {}
        if planned.get("p"):
            pp = np.asarray(planned["p"], dtype=float).reshape(-1, 3)
            pp = pp[:: max(1, len(pp) // max_points)]
            out.append({"type": "scatter3d", "mode": "lines", **_xyz(pp.T), "name": "planned path",
                        "line": {"color": "#17becf", "width": 3, "dash": "dot"}})  # fmt: skip
        stations = mission.get("stations") or []
        if stations:
            pts = np.array([s["point_m"] for s in stations], dtype=float).reshape(-1, 3)
            text = [f"station {s.get('index', n + 1)} ({float(s['depth_m']):g} m)" for n, s in enumerate(stations)]
            out.append({"type": "scatter3d", "mode": "markers+text", **_xyz(pts.T), "text": text, "name": "stations",
                        "textposition": "top center", "textfont": {"size": 10},
                        "marker": {"size": 6, "color": "#ff7f0e", "symbol": "square"}})  # fmt: skip
        if mission.get("coverage"):
            out.append(_coverage_mesh(rec, Coverage.from_dict(mission["coverage"])))
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise InputError(f"{Path(rec.folder) / INSPECTION_FILE}: malformed ({type(exc).__name__}: {exc})") from None
    return out


def mission_line(mission: dict[str, Any] | None) -> str | None:
    """The title's line of an inspection: its name, status and coverage, as far as they are known."""
    if mission is None:
        return None
    m = mission.get("metrics") or {}
    cov = m.get("coverage_fraction", (mission.get("coverage") or {}).get("fraction"))
    parts = [f"status {m['status']}"] if m.get("status") is not None else []
    if isinstance(cov, (int, float)):
        parts.append(f"coverage {float(cov):.0%} of the wall")
    return f"inspection {mission.get('name', '?')}" + (f": {', '.join(parts)}" if parts else "")

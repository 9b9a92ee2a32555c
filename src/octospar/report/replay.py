"""``octospar replay``: a flight inside the blade as one HTML file that opens offline (plotly).

The 3D view follows the vehicle: the blade's walls near it, as the flown geometry outlines them
(the tube's floor and ceiling, a rectangle's four walls, a circle's tube surface), moving with the blade; the vehicle's body with its
rotor arms and thrust arrows (length and colour: the rotor's force and its sign); the reference
and the flown path. Beside it, the position error, the wall clearance and the rotor forces, with
a cursor that follows the time slider, and the flight's events marked in both.

The blade's obstacles (boxes, cylinders) move with the walls near the vehicle. An inspection flight's
folder also holds ``inspection.json`` (the mission's stations, planned path, camera, coverage and
metrics); the replay then shows the stations, the planned path, the camera's optical axis and cone on
the vehicle, the wall's coverage (seen patches green, the others grey, drawn where the walls are at
t = 0), and the mission's status and coverage in its title. Without the file it is a plain flight's.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import plotly.io as pio
from plotly.utils import PlotlyJSONEncoder

from octospar.environment import centre_line, clearances, geometry_of
from octospar.environment.geometry import CIRCLE_STRIPS
from octospar.environment.obstacles import bounding_depths
from octospar.errors import InputError
from octospar.inspection.coverage import Coverage
from octospar.model.quaternion import rotation_np
from octospar.params.environment import Obstacle
from octospar.report.run_folder import FlightRecord, load_flight
from octospar.sensors.noise import dropout_windows

#: stations along y of the walls drawn near the vehicle
_STATIONS = 9
#: an inspection flight's own file in its folder
INSPECTION_FILE = "inspection.json"


def _r(a) -> list:
    """Rounded to 0.1 mm (or 1e-4 of a unit): the file stays small, the picture the same."""
    return np.round(np.asarray(a, dtype=float), 4).tolist()


def _walls(rec: FlightRecord, y_v: float, t: float, span_m: float) -> np.ndarray:
    """Vertices (3, panels * 2 * _STATIONS) of the walls within ``span_m`` of depth y_v at time t [m].

    Each panel is a strip along y of the geometry's outline (:meth:`~octospar.environment.Geometry.outline`).
    """
    blade = rec.config.blade
    ys = np.linspace(y_v - span_m, y_v + span_m, _STATIONS)
    cx, cz = centre_line(blade, ys, t)
    panels = geometry_of(blade).outline(ys)  # (x edge 1, 2, z edge 1, 2) about the centre line
    return np.hstack([np.vstack([np.r_[cx + x1, cx + x2], np.r_[ys, ys], np.r_[cz + z1, cz + z2]])
                      for x1, x2, z1, z2 in panels])  # fmt: skip


def _wall_triangles(n_panels: int) -> dict[str, list[int]]:
    """Triangle indices (mesh3d i, j, k) of :func:`_walls`' strips."""
    n, i, j, k = _STATIONS, [], [], []
    for panel in range(n_panels):
        o = 2 * n * panel
        for c in range(n - 1):  # the quad between stations c and c+1: edge 1 at o + c, edge 2 at o + n + c
            i += [o + c, o + c + 1]
            j += [o + c + 1, o + n + c + 1]
            k += [o + n + c, o + n + c]
    return {"i": i, "j": j, "k": k}


def _xyz(points: np.ndarray) -> dict[str, list]:
    """x, y, z lists of (3, m) points, NaN (a break in a line) as None."""
    return {axis: [None if np.isnan(v) else v for v in _r(points[i])] for i, axis in enumerate("xyz")}


def _body(rec: FlightRecord, k: int, arrow_m_per_N: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arms (centre to hub), hubs and thrust arrows of the vehicle at sample k (world frame) [m].

    Arms and arrows are (3, 3 N) polylines with a NaN break after each segment; hubs are (3, N).
    """
    R = rotation_np(rec.q[k])
    c = rec.p[k][:, None]
    hubs = c + R @ rec.vehicle.positions_m
    tips = hubs + (R @ rec.vehicle.directions) * (rec.forces[k] * arrow_m_per_N)
    gap = np.full_like(hubs, np.nan)
    segments = lambda a, b: np.stack([a, b, gap], axis=2).reshape(3, -1)  # noqa: E731
    return segments(np.broadcast_to(c, hubs.shape), hubs), hubs, segments(hubs, tips)


def _sizes(rec: FlightRecord, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) distances from the centre line to the walls [m]; x as z where there are no x walls."""
    hx, hz = geometry_of(rec.config.blade).half_sizes(y)
    return (hz if hx is None else hx), hz


def _series(rec: FlightRecord) -> dict[str, np.ndarray]:
    gaps = clearances(rec.config.blade, rec.t, rec.p[:, 0], rec.p[:, 1], rec.p[:, 2])
    return {"error": np.linalg.norm(rec.p - rec.ref_p, axis=1), "clearance": np.min(np.vstack(list(gaps.values())), 0)}


#: the traces a frame moves, in this order (their indices in the figure's data)
MOVING = ("walls", "arms", "rotors", "thrust", "reference", "cursor", "cursor2", "cursor3")


def replay_figure(rec: FlightRecord, fps: float = 10.0, span_m: float = 2.0, max_points: int = 3000) -> dict:
    """The replay as a plotly figure dict (frames at ``fps`` of flight time, a slider and play/pause).

    The first traces are the moving ones, in the order of :data:`MOVING`.

    Parameters
    ----------
    rec
        The flight (:func:`~octospar.report.run_folder.load_flight`).
    fps
        Animation frames per second of flight time [Hz]; playback runs at real time.
    span_m
        How far ahead of and behind the vehicle the walls are drawn [m].
    max_points
        Samples kept of the static series (paths, time series).
    """
    t, p = rec.t, rec.p
    times = np.arange(t[0], t[-1] + 1e-9, 1.0 / fps)
    ks = np.minimum(np.searchsorted(t, times), len(t) - 1)
    K_F = rec.vehicle.K_F_N
    arrow = 0.3 / K_F  # a rotor at full force: a 0.3 m arrow
    series = _series(rec)
    half = max(float(np.max(np.maximum(*_sizes(rec, p[:, 1])))), 0.3) + 0.35
    ranges = lambda k: {"x": [p[k, 0] - half, p[k, 0] + half], "y": [p[k, 1] - span_m, p[k, 1] + span_m],
                        "z": [p[k, 2] - half, p[k, 2] + half]}  # fmt: skip

    def moving(k: int) -> list[dict]:
        arms, hubs, arrows = _body(rec, k, arrow)
        return [{"type": "mesh3d", **_xyz(_walls(rec, p[k, 1], t[k], span_m))}, {"type": "scatter3d", **_xyz(arms)},
                {"type": "scatter3d", **_xyz(hubs)},
                {"type": "scatter3d", **_xyz(arrows), "line": {"color": _r(np.repeat(rec.forces[k], 3))}},
                {"type": "scatter3d", **_xyz(rec.ref_p[k][:, None])},
                *({"type": "scatter", "x": [t[k], t[k]]} for _ in range(3))]  # fmt: skip

    lims = [(0.0, float(series["error"].max()) * 1.05 + 1e-3), (min(0.0, float(series["clearance"].min())),
            float(series["clearance"].max()) * 1.05 + 1e-3), (-K_F, K_F)]  # fmt: skip
    n_panels = len(geometry_of(rec.config.blade).outline(0.0))
    cursor = {"mode": "lines", "line": {"color": "black", "width": 1}, "showlegend": False, "hoverinfo": "skip"}
    style: list[dict[str, Any]] = [
        {"name": "walls", "color": "#8a9bb0", "opacity": 0.35, "flatshading": True, "hoverinfo": "skip",
         "showlegend": True, **_wall_triangles(n_panels)},
        {"mode": "lines", "line": {"color": "#222", "width": 6}, "name": "arms"},
        {"mode": "markers", "marker": {"size": 4, "color": "#222"}, "name": "rotors", "showlegend": False},
        {"mode": "lines", "name": "thrust", "line": {"width": 8, "colorscale": "RdBu", "cmin": -K_F, "cmax": K_F,
         "colorbar": {"title": {"text": "rotor force [N]", "side": "right"}, "len": 0.45, "x": 0.56, "xanchor": "left", "thickness": 14}}},
        {"mode": "markers", "marker": {"size": 5, "color": "#2ca02c", "symbol": "diamond"}, "name": "reference"},
        *({**cursor, "xaxis": f"x{i}", "yaxis": f"y{i}", "y": list(lim)} for i, lim in zip(("", "2", "3"), lims)),
    ]  # fmt: skip
    data = [_merge(trace, s) for trace, s in zip(moving(int(ks[0])), style)]
    mission = read_inspection(rec.folder)
    extras = _moving_extras(rec, mission, span_m)  # (style, trace at sample k), after every static trace
    sl = slice(None, None, max(1, len(t) // max_points))
    ts = _r(t[sl])
    data += [
        {"type": "scatter3d", "mode": "lines", **_xyz(p[sl].T), "line": {"color": "#1f77b4", "width": 3},
         "name": "flown path"},
        {"type": "scatter3d", "mode": "lines", **_xyz(rec.ref_p[sl].T), "name": "reference path",
         "line": {"color": "#2ca02c", "width": 2, "dash": "dash"}},
        {"type": "scatter", "x": ts, "y": _r(series["error"][sl]), "name": "|p - p_ref| [m]", "line": {"color": "#1f77b4"}},
        {"type": "scatter", "x": ts, "y": _r(series["clearance"][sl]), "name": "wall clearance [m]",
         "xaxis": "x2", "yaxis": "y2", "line": {"color": "#ff7f0e"}},
        *({"type": "scatter", "x": ts, "y": _r(rec.forces[sl, i]), "name": f"f{i + 1}", "xaxis": "x3", "yaxis": "y3",
           "line": {"width": 1}, "showlegend": False} for i in range(rec.forces.shape[1])),
        *_event_traces(rec, lims),
        *(_inspection_traces(rec, mission, max_points) if mission is not None else []),
    ]  # fmt: skip
    moved = list(range(len(MOVING))) + list(range(len(data), len(data) + len(extras)))
    data += [_merge(fn(int(ks[0])), style) for style, fn in extras]
    frames = [{"name": f"{tk:.2f}", "data": moving(int(k)) + [fn(int(k)) for _, fn in extras], "traces": moved,
               "layout": {"scene": _scene_ranges(ranges(int(k)))}} for tk, k in zip(times, ks)]  # fmt: skip
    layout = _layout(rec, times, ranges(int(ks[0])), lims, _mission_line(mission))
    return {"data": data, "frames": frames, "layout": layout}


def _merge(trace: dict, style: dict) -> dict:
    """A trace with its style; nested dicts (``line``) merged rather than replaced."""
    out = {**trace, **style}
    for key in trace.keys() & style.keys():
        if isinstance(trace[key], dict) and isinstance(style[key], dict):
            out[key] = {**trace[key], **style[key]}
    return out


def _scene_ranges(r: dict[str, list[float]]) -> dict:
    return {f"{axis}axis": {"range": _r(v), "autorange": False} for axis, v in r.items()}


def _event_traces(rec: FlightRecord, lims) -> list[dict]:
    """Markers of the flight's events (3D at the vehicle, and a line in each time series), and drop-outs."""
    marks = [(float(e["time_s"]), str(e.get("type", "event"))) for e in rec.events if "time_s" in e]
    for start, length in dropout_windows(rec.config.sensors, float(rec.t[-1])):
        marks += [(start, "drop-out starts"), (start + length, "drop-out ends")]
    if not marks:
        return []
    k = np.minimum(np.searchsorted(rec.t, [m[0] for m in marks]), len(rec.t) - 1)
    text = [f"{name} at {tm:.2f} s" for tm, name in marks]
    out: list[dict] = [{"type": "scatter3d", "mode": "markers", "x": _r(rec.p[k, 0]), "y": _r(rec.p[k, 1]),
                        "z": _r(rec.p[k, 2]), "text": text, "name": "events",
                        "marker": {"size": 7, "color": "#d62728", "symbol": "x"}}]  # fmt: skip
    for i, (lo, hi) in zip(("", "2", "3"), lims):
        xs: list[float | None] = []
        ys: list[float | None] = []
        for tm, _ in marks:
            xs += [tm, tm, None]
            ys += [lo, hi, None]
        out.append({"type": "scatter", "mode": "lines", "x": xs, "y": ys, "xaxis": f"x{i}", "yaxis": f"y{i}",
                    "line": {"color": "#d62728", "dash": "dot", "width": 1}, "name": "events", "showlegend": False,
                    "hovertext": [s for s in text for _ in range(3)], "hoverinfo": "text"})  # fmt: skip
    return out


def read_inspection(folder: Path) -> dict[str, Any] | None:
    """The folder's ``inspection.json`` (an inspection flight's), or None where there is none.

    Raises
    ------
    InputError
        The file is not readable JSON or not an object.
    """
    path = Path(folder) / INSPECTION_FILE
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: not readable JSON ({exc})") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a JSON object")
    return data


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


def _moving_extras(rec: FlightRecord, mission: dict[str, Any] | None, span_m: float) -> list[tuple[dict, Any]]:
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


def _inspection_traces(rec: FlightRecord, mission: dict[str, Any], max_points: int) -> list[dict]:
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


def _mission_line(mission: dict[str, Any] | None) -> str | None:
    """The title's line of an inspection: its name, status and coverage, as far as they are known."""
    if mission is None:
        return None
    m = mission.get("metrics") or {}
    cov = m.get("coverage_fraction", (mission.get("coverage") or {}).get("fraction"))
    parts = [f"status {m['status']}"] if m.get("status") is not None else []
    if isinstance(cov, (int, float)):
        parts.append(f"coverage {float(cov):.0%} of the wall")
    return f"inspection {mission.get('name', '?')}" + (f": {', '.join(parts)}" if parts else "")


def _layout(rec: FlightRecord, times: np.ndarray, ranges0: dict, lims, mission_line: str | None = None) -> dict:
    s, m = rec.spec, rec.metrics
    end = f"collided at {m['collision_time_s']:.2f} s" if m.get("collided") else f"{rec.t[-1]:.1f} s flown"
    title = (f"{s.get('scenario', '?')} x{s.get('disturbance', '?')} in the {rec.config.blade.geometry} geometry, "
             f"seed {s.get('seed', '?')}: {end}, reached y = {rec.p[:, 1].max():.1f} m")  # fmt: skip
    if mission_line:
        title += f"<br>{mission_line}"
    frame_ms = 1000.0 * float(times[1] - times[0]) if len(times) > 1 else 100.0
    play = {"frame": {"duration": frame_ms, "redraw": True}, "fromcurrent": True, "transition": {"duration": 0}}
    pause = {"frame": {"duration": 0, "redraw": True}, "mode": "immediate", "transition": {"duration": 0}}
    steps = [{"label": name, "method": "animate", "args": [[name], pause]} for name in (f"{tk:.2f}" for tk in times)]
    axis = {"showgrid": True, "zeroline": False}
    return {
        "title": {"text": title, "font": {"size": 14}},
        "height": 760,
        "margin": {"l": 10, "r": 10, "t": 70 if mission_line else 50, "b": 10},
        "scene": {
            "domain": {"x": [0.0, 0.55], "y": [0.08, 1.0]},
            "aspectmode": "manual",
            "aspectratio": {
                "x": 1,
                "y": float(np.ptp(ranges0["y"]) / np.ptp(ranges0["x"])),
                "z": 1,
            },
            "xaxis": {"title": {"text": "x [m]"}},
            "yaxis": {"title": {"text": "y, depth [m]"}},
            "zaxis": {"title": {"text": "z [m]"}},
            "camera": {"eye": {"x": 1.6, "y": -1.9, "z": 0.9}},
            **_scene_ranges(ranges0),
        },  # fmt: skip
        "xaxis": {**axis, "domain": [0.69, 1.0], "anchor": "y", "matches": "x3", "showticklabels": False},
        "yaxis": {**axis, "domain": [0.72, 1.0], "title": {"text": "|p - p_ref| [m]"}, "range": list(lims[0])},
        "xaxis2": {**axis, "domain": [0.69, 1.0], "anchor": "y2", "matches": "x3", "showticklabels": False},
        "yaxis2": {**axis, "domain": [0.4, 0.68], "title": {"text": "clearance [m]"}, "range": list(lims[1])},
        "xaxis3": {**axis, "domain": [0.69, 1.0], "anchor": "y3", "title": {"text": "t [s]"}},
        "yaxis3": {**axis, "domain": [0.08, 0.36], "title": {"text": "rotor forces [N]"}, "range": list(lims[2])},
        "legend": {"x": 0.0, "y": 1.0, "bgcolor": "rgba(255,255,255,0.6)", "font": {"size": 10}},
        "updatemenus": [
            {
                "type": "buttons",
                "direction": "left",
                "x": 0.0,
                "y": 0.0,
                "xanchor": "left",
                "yanchor": "top",
                "buttons": [
                    {"label": "Play", "method": "animate", "args": [None, play]},
                    {"label": "Pause", "method": "animate", "args": [[None], pause]},
                ],
            }
        ],  # fmt: skip
        "sliders": [
            {
                "active": 0,
                "x": 0.12,
                "y": 0.0,
                "len": 0.46,
                "yanchor": "top",
                "pad": {"t": 0},
                "currentvalue": {"prefix": "t = ", "suffix": " s", "font": {"size": 12}},
                "ticklen": 0,
                "minorticklen": 0,
                "tickcolor": "rgba(0,0,0,0)",
                "font": {"color": "rgba(0,0,0,0)"},
                "steps": steps,
            }
        ],  # fmt: skip
    }


def write_replay(folder: Path, out: Path | None = None, *, plotlyjs: str | bool = True, fps: float = 10.0) -> Path:
    """Write the replay of the flight in ``folder``; returns the HTML file's path.

    Parameters
    ----------
    folder
        A flight folder (``octospar fly --out`` or a mission's ``flights/*``).
    out
        The HTML file; default ``folder/replay.html``.
    plotlyjs
        True embeds plotly.js (self-contained); a path string links to a copy beside it instead.
    fps
        Animation frames per second of flight time [Hz].

    Raises
    ------
    InputError
        The folder is not a readable flight folder (missing, truncated or older files).
    """
    rec = load_flight(folder)
    fig = replay_figure(rec, fps=fps)
    frames = fig.pop("frames")
    out = Path(out) if out is not None else Path(folder) / "replay.html"
    out.parent.mkdir(parents=True, exist_ok=True)
    # The frames are most of the file, and adding them is slow: they are added after the first view is
    # drawn, so the page shows the flight at once and the slider and Play work a moment later.
    frames_json = json.dumps(frames, cls=PlotlyJSONEncoder, separators=(",", ":")).replace("</", "<\\/")
    add_frames = ("window.replayDrawn = performance.now();\n"
                  "function addReplayFrames() { setTimeout(function () {\n"
                  "  var frames = JSON.parse(document.getElementById('replay-frames').textContent);\n"
                  "  Plotly.addFrames('{plot_id}', frames).then(function () { window.replayReady = true; });\n"
                  "}, 0); }\n"
                  "if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', addReplayFrames);\n"
                  "else addReplayFrames();")  # fmt: skip
    page = pio.to_html(fig, include_plotlyjs=plotlyjs, full_html=True, validate=False, div_id="replay",
                       config={"responsive": True}, post_script=add_frames)  # fmt: skip
    data = f'<script type="application/json" id="replay-frames">{frames_json}</script>\n</body>'
    out.write_text(page.replace("</body>", data, 1), encoding="utf-8")
    return out

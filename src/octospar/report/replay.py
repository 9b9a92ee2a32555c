"""``octospar replay``: a flight inside the blade as one HTML file that opens offline (plotly).

The 3D view follows the vehicle: the blade's walls near it, as the flown geometry outlines them
(the tube's floor and ceiling, a rectangle's four walls, a circle's tube surface), moving with the blade; the vehicle's body with its
rotor arms and thrust arrows (length and colour: the rotor's force and its sign); the reference
and the flown path. Beside it, the position error, the wall clearance and the rotor forces, with
a cursor that follows the time slider, and the flight's events marked in both.

The blade's obstacles (boxes, cylinders) move with the walls near the vehicle. An inspection flight's
folder also holds ``inspection.json``; the replay then shows the stations, the planned path, the
camera's optical axis and cone on the vehicle, the wall's coverage and the mission's status and
coverage in its title (:mod:`octospar.report.replay_inspection`). Without it, a plain flight's.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import plotly.io as pio
from plotly.utils import PlotlyJSONEncoder

from octospar.environment import centre_line, clearances, geometry_of
from octospar.environment.hull import hull_of
from octospar.model.quaternion import rotation_np
from octospar.report.replay_inspection import _r, _xyz, inspection_traces, mission_line, moving_extras, read_inspection
from octospar.report.run_folder import FlightRecord, load_flight
from octospar.sensors.noise import dropout_windows

#: stations along y of the walls drawn near the vehicle
_STATIONS = 9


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
    gaps = clearances(rec.config.blade, rec.t, rec.p[:, 0], rec.p[:, 1], rec.p[:, 2], rec.q.T, hull_of(rec.config))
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
    extras = moving_extras(rec, mission, span_m)  # (style, trace at sample k), after every static trace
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
        *(inspection_traces(rec, mission, max_points) if mission is not None else []),
    ]  # fmt: skip
    moved = list(range(len(MOVING))) + list(range(len(data), len(data) + len(extras)))
    data += [_merge(fn(int(ks[0])), style) for style, fn in extras]
    frames = [{"name": f"{tk:.2f}", "data": moving(int(k)) + [fn(int(k)) for _, fn in extras], "traces": moved,
               "layout": {"scene": _scene_ranges(ranges(int(k)))}} for tk, k in zip(times, ks)]  # fmt: skip
    layout = _layout(rec, times, ranges(int(ks[0])), lims, mission_line(mission))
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


def _layout(rec: FlightRecord, times: np.ndarray, ranges0: dict, lims, line: str | None = None) -> dict:
    s, m = rec.spec, rec.metrics
    end = f"collided at {m['collision_time_s']:.2f} s" if m.get("collided") else f"{rec.t[-1]:.1f} s flown"
    title = (f"{s.get('scenario', '?')} x{s.get('disturbance', '?')} in the {rec.config.blade.geometry} geometry, "
             f"seed {s.get('seed', '?')}: {end}, reached y = {rec.p[:, 1].max():.1f} m")  # fmt: skip
    if line:
        title += f"<br>{line}"
    frame_ms = 1000.0 * float(times[1] - times[0]) if len(times) > 1 else 100.0
    play = {"frame": {"duration": frame_ms, "redraw": True}, "fromcurrent": True, "transition": {"duration": 0}}
    pause = {"frame": {"duration": 0, "redraw": True}, "mode": "immediate", "transition": {"duration": 0}}
    steps = [{"label": name, "method": "animate", "args": [[name], pause]} for name in (f"{tk:.2f}" for tk in times)]
    axis = {"showgrid": True, "zeroline": False}
    return {
        "title": {"text": title, "font": {"size": 14}},
        "height": 760,
        "margin": {"l": 10, "r": 10, "t": 70 if line else 50, "b": 10},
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

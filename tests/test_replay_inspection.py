"""The replay of an inspection flight: stations, planned path, obstacles, camera and the wall's coverage."""

import dataclasses
import json
import shutil

import numpy as np
import pytest

from octospar.design import vehicle_of
from octospar.environment import centre_line
from octospar.errors import InputError
from octospar.inspection.coverage import coverage
from octospar.inspection.spec import Camera
from octospar.model.quaternion import rotation_np
from octospar.params import preset, to_yaml
from octospar.params.environment import Obstacle
from octospar.report.replay import MOVING, replay_figure, write_replay
from octospar.report.run_folder import load_flight
from octospar.studies.flights import fly, save_flight

#: a plain flight's traces (walls, body, cursors, paths and series), as the replay drew them before inspections
PLAIN = ["walls", "arms", "rotors", "thrust", "reference", None, None, None, "flown path", "reference path",
         "|p - p_ref| [m]", "wall clearance [m]", *(f"f{i}" for i in range(1, 9))]  # fmt: skip
OBSTACLES = (Obstacle(kind="box", name="bracket", min_m=(0.3, 0.8, -0.4), max_m=(0.45, 1.2, -0.2)),
             Obstacle(kind="cylinder", name="cable", start_m=(-0.5, 1.5, 0.3), end_m=(0.5, 1.5, 0.3), radius_m=0.03))  # fmt: skip
CAMERA = Camera(direction=(1, 0, 0), fov_deg=60, range_m=1.5)


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    cfg = preset("octospar")
    folder = tmp_path_factory.mktemp("plain")
    save_flight(fly(cfg, "normal", geometry="duct", duration_s=1.0), folder, cfg, vehicle_of(cfg), duration_s=1.0,
                formats=("npz",))  # fmt: skip
    return folder


@pytest.fixture(scope="module")
def inspected(plain, tmp_path_factory):
    """The plain flight's folder with an obstacle-carrying config and an inspection.json."""
    folder = tmp_path_factory.mktemp("inspected") / "flight"
    shutil.copytree(plain, folder)
    rec = load_flight(plain)
    cfg = dataclasses.replace(rec.config, blade=dataclasses.replace(rec.config.blade, obstacles=OBSTACLES))
    (folder / "config.yaml").write_text(to_yaml(cfg), encoding="utf-8")
    cov = coverage(cfg.blade, CAMERA, rec.t, rec.p, rec.q, (0.0, 3.0))
    mission = {
        "name": "duct-two-stations",
        "stations": [{"index": 1, "depth_m": 0.5, "point_m": [0.0, 0.5, 0.0], "look": None},
                     {"index": 2, "depth_m": 2.0, "point_m": [0.0, 2.0, 0.0], "look": [1.0, 0.0, 0.0]}],
        "legs": [{"kind": "hover", "name": "start", "t0_s": 0.0, "t1_s": 1.0}],
        "coverage": cov.to_dict(),
        "camera": CAMERA.model_dump(),
        "planned": {"t": [0.0, 0.5, 1.0], "p": [[0.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 2.0, 0.0]]},
        "metrics": {"status": "complete", "coverage_fraction": cov.fraction},
    }  # fmt: skip
    (folder / "inspection.json").write_text(json.dumps(mission), encoding="utf-8")
    return folder


def _named(fig, prefix):
    hits = [d for d in fig["data"] if str(d.get("name", "")).startswith(prefix)]
    assert len(hits) == 1, [d.get("name") for d in fig["data"]]
    return hits[0]


def test_a_plain_flight_replays_as_before(plain):
    fig = replay_figure(load_flight(plain), fps=5)
    assert [d.get("name") for d in fig["data"]] == PLAIN
    assert all(f["traces"] == list(range(len(MOVING))) for f in fig["frames"])
    assert "<br>" not in fig["layout"]["title"]["text"]


def test_the_replay_shows_the_stations_planned_path_obstacles_camera_and_coverage(inspected):
    rec = load_flight(inspected)
    assert rec.config.blade.obstacles == OBSTACLES  # the flight's config carries them
    fig = replay_figure(rec, fps=5)
    names = [d.get("name") for d in fig["data"]]
    assert names[: len(PLAIN)] == PLAIN  # the plain traces keep their places
    stations = _named(fig, "stations")
    assert stations["text"] == ["station 1 (0.5 m)", "station 2 (2 m)"] and stations["y"] == [0.5, 2.0]
    assert _named(fig, "planned path")["y"] == [0.0, 0.5, 2.0]
    # the obstacles and the camera move: in every frame, after the plain moving traces
    obstacles, camera = _named(fig, "obstacles: bracket, cable"), _named(fig, "camera")
    moved = list(range(len(MOVING))) + [names.index(obstacles["name"]), names.index(camera["name"])]
    assert all(f["traces"] == moved and len(f["data"]) == len(moved) for f in fig["frames"])
    last = fig["frames"][-1]["data"][len(MOVING)]
    n_cyl = 2 * 16 + 2  # one ring at each end (the cable is 1 m long) and the two end centres
    assert len(last["x"]) == 8 + n_cyl and len(last["i"]) == 12 + 4 * 16
    cx, cz = centre_line(rec.config.blade, np.array(last["y"]), rec.t[-1])
    box = np.c_[last["x"], last["y"], last["z"]][:8] - np.c_[cx, np.zeros_like(cx), cz][:8]
    np.testing.assert_allclose(box.min(0), OBSTACLES[0].min_m, atol=2e-4)
    np.testing.assert_allclose(box.max(0), OBSTACLES[0].max_m, atol=2e-4)
    # the coverage: its green triangles' area is the seen area, all triangles' the wall's
    mesh = _named(fig, "coverage at t = 0")
    mission = json.loads((inspected / "inspection.json").read_text())
    v = np.c_[mesh["x"], mesh["y"], mesh["z"]]
    tri = np.c_[mesh["i"], mesh["j"], mesh["k"]]
    area = 0.5 * np.linalg.norm(np.cross(v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]]), axis=1)
    seen = np.array(mesh["intensity"]) == 1
    assert 0 < mission["coverage"]["seen_area_m2"] < mission["coverage"]["wall_area_m2"]
    assert area[seen].sum() == pytest.approx(mission["coverage"]["seen_area_m2"], rel=1e-3)
    assert area.sum() == pytest.approx(mission["coverage"]["wall_area_m2"], rel=1e-3)
    assert len(tri) < 0.2 * 2 * np.size(np.array([list(r) for r in mission["coverage"]["seen"]]))  # runs merged
    fraction = mission["metrics"]["coverage_fraction"]
    assert f"inspection duct-two-stations: status complete, coverage {fraction:.0%}" in fig["layout"]["title"]["text"]


def test_the_camera_points_along_its_axis_on_the_vehicle(inspected):
    rec = load_flight(inspected)
    fig = replay_figure(rec, fps=5)
    frame = fig["frames"][3]
    k = int(np.searchsorted(rec.t, float(frame["name"])))
    cam = frame["data"][-1]
    start, tip = np.array([cam[a][0] for a in "xyz"]), np.array([cam[a][1] for a in "xyz"])
    np.testing.assert_allclose(start, rec.p[k], atol=2e-4)
    np.testing.assert_allclose(
        tip - start, CAMERA.range_m * rotation_np(rec.q[k]) @ np.array(CAMERA.direction), atol=3e-4
    )


def test_the_html_holds_them_and_a_bad_inspection_file_is_one_line(inspected, tmp_path):
    html = write_replay(inspected, tmp_path / "r.html", plotlyjs="plotly.min.js").read_text()
    assert "station 1 (0.5 m)" in html and "obstacles: bracket, cable" in html and "coverage at t = 0" in html
    bad = tmp_path / "bad"
    shutil.copytree(inspected, bad)
    cases = (("{not json", "not readable JSON"), ('{"stations": [{"index": 1}]}', "malformed"),
             ('{"camera": {"direction": [1, 0]}}', "malformed camera"))  # fmt: skip
    for text, needle in cases:
        (bad / "inspection.json").write_text(text)
        with pytest.raises(InputError, match=f"inspection.json: {needle}"):
            replay_figure(load_flight(bad))


def test_the_inspection_replay_in_chromium_has_no_errors(inspected, tmp_path, browser):
    path = write_replay(inspected, tmp_path / "replay.html")
    page = browser.new_page(viewport={"width": 1400, "height": 800})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(path.as_uri())
    page.wait_for_function("window.replayReady === true", timeout=30_000)
    rail = page.query_selector(".slider-rail-rect").bounding_box()
    page.mouse.click(rail["x"] + 0.9 * rail["width"], rail["y"] + rail["height"] / 2)
    page.wait_for_function("document.getElementById('replay')._fullLayout.sliders[0].active > 0", timeout=10_000)
    names = page.evaluate("document.getElementById('replay').data.map(d => d.name)")
    assert "stations" in names and any(str(n).startswith("coverage") for n in names)
    assert not errors, errors
    page.close()


@pytest.mark.parametrize("geometry", ["pipe", "thesis", "spar"])
def test_the_coverage_mesh_covers_each_geometry_s_wall(plain, geometry):
    """The drawn cells' area is the wall's and the seen cells' the seen area (a circle as chords)."""
    from octospar.environment import use_geometry
    from octospar.report.replay_inspection import _coverage_mesh

    rec = load_flight(plain)
    rec = dataclasses.replace(
        rec, config=dataclasses.replace(rec.config, blade=use_geometry(rec.config.blade, geometry))
    )
    t = np.linspace(0.0, 4.0, 81)
    y = 10.0 + t
    cx, cz = centre_line(rec.config.blade, y, t)
    p, q = np.column_stack([cx, y, cz]), np.tile([np.cos(0.3), 0.0, 0.0, np.sin(0.3)], (len(t), 1))
    cov = coverage(rec.config.blade, Camera(direction=(1, 1, 0), fov_deg=80, range_m=1.0), t, p, q, (9.0, 16.0))
    mesh = _coverage_mesh(rec, cov)
    v, tri = np.c_[mesh["x"], mesh["y"], mesh["z"]], np.c_[mesh["i"], mesh["j"], mesh["k"]]
    area = 0.5 * np.linalg.norm(np.cross(v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]]), axis=1)
    seen = np.array(mesh["intensity"]) == 1
    assert 0 < cov.fraction < 1
    assert area.sum() == pytest.approx(cov.wall_area_m2, rel=0.02)
    assert area[seen].sum() == pytest.approx(cov.seen_area_m2, rel=0.02)

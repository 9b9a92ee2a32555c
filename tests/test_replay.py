"""The 3D replay and report.html: what they draw, their errors, and how they look in a browser."""

import dataclasses
import io
import re
import time
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from octospar.environment import half_width
from octospar.errors import InputError
from octospar.model.quaternion import rotation_np
from octospar.params import preset
from octospar.report.html import markdown_to_html, write_report
from octospar.report.replay import replay_figure, write_replay
from octospar.report.run_folder import load_flight
from octospar.studies.flights import fly, save_flight


@pytest.fixture(scope="module")
def spar_folder(tmp_path_factory):
    cfg = preset("thesis")
    flight = fly(cfg, "worst-case", disturbance=30, geometry="spar", duration_s=3.0, seed=4)
    folder = tmp_path_factory.mktemp("spar_flight")
    from octospar.design import vehicle_of

    save_flight(flight, folder, cfg, vehicle_of(cfg), duration_s=3.0, formats=("npz",))
    return folder


def test_replay_draws_the_spar_walls_and_the_vehicle_as_flown(spar_folder):
    rec = load_flight(spar_folder)
    assert rec.config.blade.geometry == "spar" and rec.config.blade.deflection_x_m == 6.0  # the scenario's blade
    fig = replay_figure(rec, fps=10)
    assert len(fig["frames"]) == 31  # 0 .. 3 s at 10 Hz
    frame = fig["frames"][20]
    k = int(np.searchsorted(rec.t, 2.0))
    walls, arms, hubs, arrows = frame["data"][:4]
    z, n = np.array(walls["z"]), 9  # strips of 2 x 9 vertices: floor, ceiling, and the spar's side walls
    assert len(z) == 4 * 2 * n and len(fig["data"][0]["i"]) == 4 * 2 * (n - 1)
    ys = np.array(walls["y"][:n])
    np.testing.assert_allclose(z[2 * n : 3 * n] - z[:n], 2 * half_width(rec.config.blade, ys), atol=2e-4)
    R, c = rotation_np(rec.q[k]), rec.p[k]
    np.testing.assert_allclose(np.c_[hubs["x"], hubs["y"], hubs["z"]].T, c[:, None] + R @ rec.vehicle.positions_m,
                               atol=1e-4)  # fmt: skip
    seg = np.array([[v for v in arrows[a] if v is not None] for a in "xyz"]).reshape(3, -1, 2)
    lengths = np.linalg.norm(seg[:, :, 1] - seg[:, :, 0], axis=0)
    np.testing.assert_allclose(lengths, np.abs(rec.forces[k]) * 0.3 / rec.vehicle.K_F_N, atol=3e-4)
    np.testing.assert_allclose(arrows["line"]["color"][::3], rec.forces[k], atol=1e-4)  # colour: signed force


def test_tube_replay_has_floor_and_ceiling_only(tmp_path):
    cfg = preset("thesis")
    flight = fly(cfg, "normal", disturbance=10, duration_s=1.0)
    from octospar.design import vehicle_of

    save_flight(flight, tmp_path, cfg, vehicle_of(cfg), duration_s=1.0, formats=("npz",))
    fig = replay_figure(load_flight(tmp_path), fps=5)
    assert len(fig["frames"][0]["data"][0]["z"]) == 2 * 2 * 9  # floor and ceiling strips only


def test_replay_file_is_self_contained(spar_folder, tmp_path):
    path = write_replay(spar_folder, tmp_path / "r.html")
    text = path.read_text()
    # plotly.js is inside the file (it starts with its licence banner), not linked from a CDN or a path
    assert '<script charset="utf-8" src=' not in text and "* plotly.js v" in text
    assert "Plotly.newPlot" in text and path.stat().st_size < 15e6


def _copy(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for p in src.iterdir():
        (dst / p.name).write_bytes(p.read_bytes())
    return dst


def test_bad_flight_folders_are_one_line_errors(spar_folder, tmp_path, cli):
    broken = _copy(spar_folder, tmp_path / "truncated")
    data = (broken / "timeseries.npz").read_bytes()
    (broken / "timeseries.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="timeseries.npz: truncated"):
        load_flight(broken)
    old = _copy(spar_folder, tmp_path / "old")
    with np.load(old / "timeseries.npz") as d:
        np.savez(old / "timeseries.npz", **{k: d[k] for k in d.files if k != "ref_p"})
    with pytest.raises(InputError, match="older octospar"):
        load_flight(old)
    missing = _copy(spar_folder, tmp_path / "missing")
    (missing / "vehicle.json").unlink()
    for folder, needle in ((broken, "truncated"), (old, "older octospar"), (missing, "vehicle.json missing"),
                           (tmp_path / "nowhere", "no such folder")):  # fmt: skip
        code, out, err = cli("replay", str(folder))
        assert code == 2 and needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_replay_cli_json_names_the_file(spar_folder, tmp_path, cli_json):
    out = cli_json("replay", str(spar_folder), "--out", str(tmp_path / "x.html"), "--fps", "5")
    assert out["html"] == str(tmp_path / "x.html") and Path(out["html"]).stat().st_size == out["bytes"]


def test_markdown_to_html_tables_lists_and_escaping():
    page = markdown_to_html("# T\n\n| a | b |\n|---|---|\n| 1 | `<x>` |\n\n- **bold** item\n- [link](f.png)\n")
    assert "<h1>T</h1>" in page and page.count("<td>") == 2 and "<code>&lt;x&gt;</code>" in page
    assert "<strong>bold</strong>" in page and '<a href="f.png">link</a>' in page and page.count("<li>") == 2


def test_replay_in_chromium_moves_with_the_slider(spar_folder, tmp_path, browser):
    path = write_replay(spar_folder, tmp_path / "replay.html")
    page = browser.new_page(viewport={"width": 1400, "height": 800})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("request", lambda r: errors.append(f"network: {r.url}") if not r.url.startswith("file:") else None)
    t0 = time.perf_counter()
    page.goto(path.as_uri())
    page.wait_for_function("document.getElementById('replay')?._fullLayout?.scene !== undefined")
    load_s = time.perf_counter() - t0
    names = page.evaluate("document.getElementById('replay').data.map(d => d.name)")
    assert names[:4] == ["walls", "arms", "rotors", "thrust"]
    page.wait_for_function("window.replayReady === true", timeout=30_000)  # the frames are in
    page.evaluate("window.hubs0 = JSON.stringify(document.getElementById('replay').data[2].x)")  # rotor hubs
    rail = page.query_selector(".slider-rail-rect").bounding_box()
    page.mouse.click(rail["x"] + 0.8 * rail["width"], rail["y"] + rail["height"] / 2)
    page.wait_for_function(
        "JSON.stringify(document.getElementById('replay').data[2].x) !== window.hubs0", timeout=10_000
    )
    assert page.evaluate("document.getElementById('replay')._fullLayout.sliders[0].active") > 0
    shot = page.screenshot(path=str(tmp_path / "replay.png"))
    assert not errors, errors

    def footprint(traces: list[int]) -> int:
        """Pixels of the 3D view (right of its legend, left of the colour bar) that change when these are hidden."""
        image = lambda png: matplotlib.image.imread(io.BytesIO(png))[:, 250:760, :3]  # noqa: E731
        page.evaluate(f"Plotly.restyle('replay', {{visible: false}}, {traces})")
        hidden = page.screenshot()
        page.evaluate(f"Plotly.restyle('replay', {{visible: true}}, {traces})")
        return int((np.abs(image(shot) - image(hidden)).max(axis=2) > 0.1).sum())

    assert footprint([0]) > 20_000, "the walls are not visible"
    assert footprint([1, 2, 3]) > 200, "the vehicle is not visible"
    assert load_s < 60  # a sanity bound only; the load time is measured in the note, not asserted here
    page.close()


def test_report_in_chromium_has_no_errors(spar_folder, tmp_path, browser):
    run = _copy(spar_folder, tmp_path / "run")
    write_replay(run)
    (run / "figures").mkdir()
    import matplotlib.pyplot as plt

    fig = plt.figure()
    plt.plot([0, 1])
    fig.savefig(run / "figures" / "a.png")
    plt.close(fig)
    report = write_report(run, "t", "# Run\n\n![a](figures/a.png)\n", flight_dirs=[run])
    page = browser.new_page()
    failed: list[str] = []
    page.on("console", lambda m: failed.append(m.text) if m.type == "error" else None)
    page.on("requestfailed", lambda r: failed.append(r.url))
    page.goto(report.as_uri())
    page.wait_for_function("[...document.images].every(i => i.complete && i.naturalWidth > 0)", timeout=10_000)
    assert page.evaluate("document.images.length") == 1 and not failed, failed
    hrefs = page.evaluate("[...document.links].map(a => a.getAttribute('href'))")
    assert "./replay.html" in hrefs or any(re.search(r"replay\.html$", h) for h in hrefs)
    page.close()


def test_replay_marks_faults_and_every_dropout(tmp_path):
    cfg = preset("thesis")
    cfg = dataclasses.replace(cfg, sensors=dataclasses.replace(cfg.sensors, dropout_period_s=1.0, dropout_length_s=0.2),
                              faults=dataclasses.replace(cfg.faults, rotor=2, time_s=2.3))  # fmt: skip
    from octospar.design import vehicle_of

    save_flight(fly(cfg, "stabilization", duration_s=2.5), tmp_path, cfg, vehicle_of(cfg), duration_s=2.5)
    marks = next(d for d in replay_figure(load_flight(tmp_path))["data"] if d.get("name") == "events")
    assert {"rotor_fault at 2.30 s", "drop-out starts at 1.00 s", "drop-out ends at 1.20 s", "drop-out starts at 2.00 s",
            "drop-out ends at 2.20 s"} <= set(marks["text"])  # fmt: skip

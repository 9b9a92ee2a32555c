"""The layers of the package, the vehicle artifact, runtime-parameter OCPs, reproducible flights."""

import ast
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from octospar.design import vehicle_of
from octospar.model.codegen import cache_dir
from octospar.model.vehicle import VehicleModel
from octospar.params import preset
from octospar.studies.flights import fly

SRC = Path(__file__).parents[1] / "src" / "octospar"

#: each package may import only packages of a lower rank (errors is the floor)
LAYERS = {
    "errors": 0, "params": 1, "model": 2, "environment": 3, "sensors": 3, "rotors": 3, "design": 4,
    "sim": 5, "estimation": 5, "control": 5, "analysis": 5, "loop": 6, "export": 6, "studies": 7, "inspection": 8,
    "codesign": 9, "report": 10, "api": 11, "cli": 12,
}  # fmt: skip


def package_imports() -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {}
    for f in SRC.rglob("*.py"):
        parts = f.relative_to(SRC).parts
        pkg = parts[0].removesuffix(".py")
        for node in ast.walk(ast.parse(f.read_text())):
            names = [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for name in names:
                bits = name.split(".")
                if bits[0] == "octospar" and len(bits) > 1 and bits[1] != pkg:
                    edges.setdefault(pkg, set()).add(bits[1])
    return edges


def test_packages_import_only_lower_layers():
    edges = package_imports()
    bad = [(a, b) for a, bs in edges.items() if a in LAYERS for b in bs if LAYERS.get(b, 99) >= LAYERS[a]]
    assert not bad, f"imports against the layer order: {bad}"
    assert set(edges) - {"__main__"} <= set(LAYERS), "a new package needs a layer"


def test_vehicle_file_round_trip_and_flight(tmp_path):
    v = vehicle_of(preset("thesis"))
    path = v.save(tmp_path / "vehicle.json")
    back = VehicleModel.load(path)
    np.testing.assert_array_equal(back.cam, v.cam)
    a = fly(preset("thesis"), "worst-case", duration_s=1.5, vehicle=back).metrics
    b = fly(preset("thesis"), "worst-case", duration_s=1.5).metrics
    assert a["sse"] == b["sse"] and a["distance_m"] == b["distance_m"]


def test_a_hand_made_vehicle_flies_differently(tmp_path):
    v = vehicle_of(preset("thesis"))
    tilted = VehicleModel.from_geometry(v.directions, 1.2 * v.positions_m, v.K_F_N, v.kappa_m, name="longer arms")
    a = fly(preset("thesis"), "stabilization", duration_s=1.5, vehicle=tilted).metrics
    b = fly(preset("thesis"), "stabilization", duration_s=1.5).metrics
    assert a["sse"] != b["sse"]


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "cannot read vehicle file"),
        ("{not json", "line 1: not valid JSON"),
        ('{"format": "octospar-vehicle/1", "directions": [[1]]}', "positions_m: missing"),
        ('{"format": "something else"}', "format: expected 'octospar-vehicle/1'"),
    ],
)
def test_bad_vehicle_file_is_one_line(tmp_path, cli, content, message):
    path = tmp_path / "v.json"
    if content is not None:
        path.write_text(content)
    code, out, err = cli("fly", "stabilization", "--duration", "0.1", "--vehicle", str(path))
    assert code == 2 and err.count("\n") == 1 and message in err, err


def test_vehicle_with_wrong_shapes_is_rejected(tmp_path):
    d = vehicle_of(preset("thesis")).to_dict()
    d["cam"] = d["cam"][:5]
    (tmp_path / "v.json").write_text(json.dumps(d))
    with pytest.raises(ValueError, match="cam: must be a 6 x N matrix"):
        VehicleModel.load(tmp_path / "v.json")


def test_design_out_then_fly_vehicle(tmp_path, cli_json):
    cli_json("design", "--out", str(tmp_path / "v.json"))
    m = cli_json("fly", "stabilization", "--duration", "0.5", "--vehicle", str(tmp_path / "v.json"))
    assert m["sim_time_s"] == pytest.approx(0.5)


def test_a_run_folder_re_flies_to_the_same_metrics(tmp_path, cli_json):
    run = tmp_path / "run"
    first = cli_json("fly", "worst-case", "--duration", "1.5", "--seed", "4", "--config", "configs/matched.yaml",
                     "--out", str(run))  # fmt: skip
    for name in ("config.yaml", "vehicle.json", "flight.json", "metrics.json"):
        assert (run / name).is_file()
    again = cli_json("refly", str(run))
    assert all(again["same_as_saved"].values()) and len(again["same_as_saved"]) >= 5
    assert again["metrics"]["sse"] == first["sse"]


def test_new_weights_compile_nothing():
    cfg = preset("matched")
    fly(cfg, "stabilization", duration_s=0.1)
    before = sorted(p.name for p in cache_dir("mpc").glob("*.so"))
    att = dataclasses.replace(cfg.attitude_mpc, Q_q=10**4.1234, R=10**2.9)
    pos = dataclasses.replace(cfg.position_mpc, R=(10**4.1, 10**4.2, 10**4.3))
    m = fly(dataclasses.replace(cfg, attitude_mpc=att, position_mpc=pos), "stabilization", duration_s=0.5).metrics
    assert sorted(p.name for p in cache_dir("mpc").glob("*.so")) == before
    assert m["sse"] != fly(cfg, "stabilization", duration_s=0.5).metrics["sse"]  # the weights did act


def test_kf_too_small_is_a_one_line_error(tmp_path, cli):
    bad = tmp_path / "kf.yaml"
    bad.write_text("rotor:\n  K_F_N: 1.0\n")
    code, out, err = cli("fly", "stabilization", "--duration", "0.1", "--config", str(bad))
    assert code == 2 and err.count("\n") == 1 and "rotor.K_F_N" in err, err


def test_computation_delay_is_modelled_and_deterministic():
    cfg = preset("matched")
    slow = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, computation_delay_s=0.012))
    a = fly(slow, "worst-case", duration_s=2.0, seed=5).metrics
    b = fly(slow, "worst-case", duration_s=2.0, seed=5).metrics
    c = fly(cfg, "worst-case", duration_s=2.0, seed=5).metrics
    assert a["sse"] == b["sse"] and a["peak_pos_error_m"] == b["peak_pos_error_m"]
    assert a["sse"] != c["sse"]


def test_truth_differs_from_the_model_only_in_the_plant():
    cfg = preset("matched")
    heavy = dataclasses.replace(cfg, truth=dataclasses.replace(cfg.truth, mass_kg=1.1 * cfg.vehicle.mass_kg))
    a = fly(heavy, "stabilization", disturbance=0.0, duration_s=3.0)
    b = fly(cfg, "stabilization", disturbance=0.0, duration_s=3.0)
    # the controllers believe 0.8422 kg; only the plant carries the extra 10 %
    assert np.max(np.abs(a.result.x[:, 5] - b.result.x[:, 5])) > 3e-3
    assert (
        a.loop.controller.pos.horizon.stats.summary()["calls"] == b.loop.controller.pos.horizon.stats.summary()["calls"]
    )
    weak = dataclasses.replace(cfg, truth=dataclasses.replace(cfg.truth, rotor_gain=(0.8,) + (1.0,) * 7))
    assert fly(weak, "stabilization", disturbance=0.0, duration_s=1.0).metrics["peak_q_error"] > 1e-3


def test_truth_rotor_gain_must_match_the_rotors(tmp_path, cli):
    bad = tmp_path / "g.yaml"
    bad.write_text("truth:\n  rotor_gain: [1, 1, 1]\n")
    code, _, err = cli("fly", "stabilization", "--config", str(bad))
    assert code == 2 and "truth.rotor_gain has 3 entries but the vehicle has 8 rotors" in err


def test_thesis_quantity_beside_ours():
    m = fly(preset("matched"), "stabilization", disturbance=10.0, duration_s=5.0, seed=2).metrics
    assert m["end_reason"] == "completed"
    # §7.4.1 quotes the per-axis peak of the estimated position; ours is the norm of the true error
    assert m["peak_est_axis_error_m"] > 0 and m["peak_est_axis_error_m"] != m["peak_pos_error_m"]


def test_a_slow_machine_flies_the_same_flight(monkeypatch):
    """Solve times are measured, never acted on: a clock that says every solve took a second
    (far beyond every sample time) changes nothing but the reported times."""
    import octospar.control.solver as solver

    ref = fly(preset("matched"), "worst-case", duration_s=1.5, seed=3).metrics
    ticks = iter(range(10**9))
    monkeypatch.setattr(solver.time, "perf_counter", lambda: float(next(ticks)))
    slow = fly(preset("matched"), "worst-case", duration_s=1.5, seed=3).metrics
    assert slow["mpc_att"]["p50_ms"] >= 1000.0  # the fake clock was in force
    for key in ("sse", "peak_pos_error_m", "distance_m", "peak_q_error"):
        assert slow[key] == ref[key]

"""Inspection missions: the spec's errors, the planned reference, obstacles, a flown mission, the safe depth."""

import json

import numpy as np
import pytest

from octospar.environment import clearances, find_collision, use_geometry
from octospar.environment import obstacles as obs
from octospar.errors import InputError
from octospar.inspection import parse_mission
from octospar.inspection.fly import fly_inspection, mission_config, refly_inspection, rotor_power_W
from octospar.inspection.plan import clearance, plan
from octospar.inspection.safe_depth import _judge, find_safe_depth, runs_needed
from octospar.params.environment import Obstacle
from octospar.studies.campaign.stats import wilson

CABLE = {"kind": "cylinder", "name": "cable", "start_m": [-0.445, 25, -0.2], "end_m": [0, 25, -0.2], "radius_m": 0.05}


def mission(**kw):
    base = {"geometry": "duct", "scenario": "stabilization", "disturbance": 10, "stations": [{"depth_m": 3, "hold_s": 1}],
            "limits": {"speed_m_s": 1.5, "acceleration_m_s2": 1.5}, "hover_s": 1.0}  # fmt: skip
    return parse_mission({**base, **kw})


def test_the_reference_keeps_the_limits_stops_at_the_stations_and_comes_home():
    s = mission(geometry="spar", scenario="normal", stations=[{"depth_m": 10, "hold_s": 2}, {"depth_m": 30, "hold_s": 1}],
                limits={"speed_m_s": 1.2, "acceleration_m_s2": 0.4})  # fmt: skip
    traj = plan(mission_config(s).blade, s)
    t = np.arange(0.0, traj.duration_s, 0.005)
    s_t = traj.depth(t)
    v, a = np.gradient(s_t, t), np.gradient(np.gradient(s_t, t), t)
    assert np.abs(v).max() <= 1.2 * 1.001 and np.abs(a).max() <= 0.4 * 1.01
    assert np.abs(v).max() >= 1.2 * 0.99  # the long moves reach the speed limit
    holds = [leg for leg in traj.legs if leg.kind == "hold"]
    assert [leg.s0_m for leg in holds] == [10, 30]
    for leg in holds:
        inside = (t > leg.t0_s) & (t < leg.t1_s)
        assert np.allclose(s_t[inside], leg.s0_m) and np.allclose(traj.position(t[inside])[:, 1], leg.s0_m)
    assert traj.legs[-1].kind == "hover" and traj.depth(traj.duration_s) == 0.0
    assert np.all(np.diff(s_t[t < holds[-1].t1_s]) >= -1e-12)  # in without going back


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"stations": [{"depth_m": 25}]}, "stations.0.depth_m: 25 m is beyond the geometry's end (20 m)"),
        ({"geometry": "spar", "stations": [{"depth_m": 10}, {"depth_m": 44}]}, "stations.1.depth_m: the vehicle does not fit"),
        ({"geometry": "spar", "stations": [{"depth_m": 30}], "obstacles": [{**CABLE, "end_m": [0, 25, 0], "start_m": [-0.445, 25, 0]}]},
         "obstacles: no path exists past cable"),
        ({"stations": [{"depth_m": 3, "look": [0, 0, 0]}]}, "look: must not be the zero vector"),
        ({"stations": [{"depth_m": 3, "hold": 2}]}, "stations.0.hold"),
        ({"obstacles": [{"kind": "box", "min_m": [0, 1, 0], "max_m": [1, 1, 1]}]}, "max_m: must exceed min_m"),
    ],
)  # fmt: skip
def test_a_bad_mission_is_one_line_and_exit_2(cli, tmp_path, change, words):
    import yaml

    base = {"geometry": "duct", "scenario": "stabilization", "stations": [{"depth_m": 3}]}
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump({**base, **change}))
    code, out, err = cli("inspect", str(path), "--out", str(tmp_path / "out"), "--no-replay")
    assert code == 2, err
    assert words in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_obstacle_distances_are_exact_and_the_plant_screens_for_them():
    import casadi as ca

    box = Obstacle(kind="box", min_m=(0, 0, 0), max_m=(1, 2, 1))
    cyl = Obstacle(kind="cylinder", start_m=(-1, 5, 0), end_m=(1, 5, 0), radius_m=0.1)
    assert obs.distance(box, 0.5, 1.0, 0.5) == pytest.approx(-0.5)
    assert obs.distance(box, 2.0, 3.0, 0.5) == pytest.approx(np.sqrt(2))
    assert obs.distance(cyl, 0.0, 5.0, 0.5) == pytest.approx(0.4)  # beside the axis
    assert obs.distance(cyl, 1.3, 5.0, 0.0) == pytest.approx(0.3)  # beyond its flat end
    assert obs.distance(cyl, 1.3, 5.0, 0.5) == pytest.approx(np.hypot(0.3, 0.4))  # past the end's rim
    x = ca.SX.sym("x", 3)
    f = ca.Function("d", [x], [obs.distance(cyl, x[0], x[1], x[2], sym=True)])
    pts = np.random.default_rng(1).uniform(-2, 6, size=(50, 3))
    assert np.allclose([float(f(p)) for p in pts], obs.distance(cyl, *pts.T))
    assert obs.bounding_depths(cyl) == pytest.approx((4.9, 5.1))


def test_touching_an_obstacle_ends_the_flight_named(thesis):
    import dataclasses

    from octospar.params import preset
    from octospar.studies.flights import fly

    cfg = preset("octospar")
    blade = use_geometry(cfg.blade, "duct")
    sensor = Obstacle(kind="box", name="sensor", min_m=(-0.1, 0.2, -0.1), max_m=(0.1, 0.4, 0.1))
    cfg = dataclasses.replace(cfg, blade=dataclasses.replace(blade, obstacles=(sensor,)))
    gaps = clearances(cfg.blade, np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))
    assert gaps["obstacle sensor"][0] == pytest.approx(0.2 - 0.25)
    hit = find_collision(cfg.blade, np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))
    assert hit is not None and hit.wall == "obstacle sensor"
    f = fly(cfg, "stabilization", duration_s=0.5)
    assert f.metrics["end_reason"] == "collision" and f.metrics["collision_time_s"] < 0.05
    assert any(e.get("wall") == "obstacle sensor" for e in f.metrics["events"])


def test_a_mission_flies_around_an_obstacle_and_comes_home(tmp_path):
    box = {"kind": "box", "name": "sensor", "min_m": [-0.2, 2.8, -0.4], "max_m": [0.2, 3.2, -0.2]}
    s = mission(stations=[{"depth_m": 5, "hold_s": 1}], obstacles=[box])
    f = fly_inspection(s, with_coverage=False)
    m = f.metrics
    assert m["status"] == "completed" and m["completed"], m
    assert m["min_clearance_m"] >= s.clearance_m
    assert s.clearance_m <= m["min_obstacle_clearance_m"] < 0.2  # it passed close above the box
    p = f.result.x[:, 3:6]
    near = np.abs(p[:, 1] - 3.0) < 0.2
    assert p[near, 2].min() > 0.07 - 0.03  # above the box: its top, the radius and the margin, less tracking
    assert clearance(f.config.blade, 0.0, 3.0, 0.0) < 0  # the centre line itself would have hit it
    assert sum(leg["energy_J"] for leg in f.legs) == pytest.approx(m["energy_J"])
    hover = rotor_power_W(f.result.rotor_forces[0]).sum()
    assert 0.7 * hover * m["time_s"] < m["energy_J"] < 1.5 * hover * m["time_s"]
    assert [leg["kind"] for leg in f.legs] == ["hover", "move", "hold", "move", "hover"]
    f.save(tmp_path / "run")
    assert json.loads((tmp_path / "run" / "flight.json").read_text())["inspection"] is True
    doc = json.loads((tmp_path / "run" / "inspection.json").read_text())
    assert doc["stations"][0]["depth_m"] == 5 and doc["metrics"]["status"] == "completed"
    again = refly_inspection(tmp_path / "run")  # the folder alone flies it again, the same numbers
    for key in ("status", "min_clearance_m", "peak_pos_error_m", "energy_J", "deepest_m"):
        assert again.metrics[key] == m[key], key


def test_inspect_runs_a_campaign_of_the_mission(cli_json, tmp_path):
    import yaml

    path = tmp_path / "m.yaml"
    spec = {"geometry": "duct", "scenario": "stabilization", "stations": [{"depth_m": 2, "hold_s": 0.5}], "hover_s": 0.5,
            "seed": 20000, "mismatch": {"truth.mass_scale": {"uniform": [0.95, 1.05]}}}  # fmt: skip
    path.write_text(yaml.safe_dump(spec))
    out = cli_json("inspect", str(path), "--runs", "2", "--workers", "0", "--out", str(tmp_path / "c"))
    assert out["finished"] == 2 and out["completed"] == 2 and out["ci95"][0] > 0
    assert out["min_clearance_completed_m"] >= 0.02
    again = cli_json("inspect", str(path), "--runs", "2", "--workers", "0", "--out", str(tmp_path / "c"))
    assert again["runs_per_minute"] is None  # resumed: nothing left to fly


def test_the_safe_depth_needs_enough_runs_and_resumes(tmp_path):
    n = runs_needed(0.95)
    assert n == 73 and wilson(n, n)[0] >= 0.95 > wilson(n - 1, n - 1)[0]
    rows = [{"success": 1, "error": None, "metrics": {}}] * 10 + [
        {"success": 0, "error": None, "metrics": {"end_reason": "collided"}}
    ]
    result, decided = _judge(30.0, rows, 73, 0.95)
    assert decided and not result.safe and result.failures == {"collided": 1}
    s = mission(stations=[{"depth_m": 2, "hold_s": 0.5}, {"depth_m": 4, "hold_s": 0.5}], hover_s=0.5)
    with pytest.raises(InputError, match="runs: 2 runs per depth cannot show p = 0.5 .it takes at least 4."):
        find_safe_depth(s, tmp_path / "sd", probability=0.5, runs=2, workers=0)
    a = find_safe_depth(s, tmp_path / "sd", probability=0.3, runs=2, workers=0)
    assert a.safe_depth_m == 4 and a.flights == 4 and [d.runs for d in a.depths] == [2, 2]
    b = find_safe_depth(s, tmp_path / "sd", probability=0.3, runs=2, workers=0)
    assert b.flights == 0 and b.safe_depth_m == 4
    assert (tmp_path / "sd" / "safe-depth.png").stat().st_size > 1000


def test_a_mission_flies_the_vehicle_file_it_names(tmp_path, monkeypatch):
    from octospar.codesign import Point, candidate
    from octospar.inspection.fly import mission_vehicle
    from octospar.inspection.spec import load_mission
    from octospar.params import preset

    other = candidate(Point(0.48, 0.4, 0.5, 0.2), preset()).vehicle  # not the designed vehicle
    (tmp_path / "v").mkdir()
    other.save(tmp_path / "v" / "vehicle.json")
    (tmp_path / "v" / "m.yaml").write_text("stations: [{depth_m: 5}]\nvehicle: vehicle.json\n")
    monkeypatch.chdir(tmp_path)  # the spec given relative to here, flown with its folder as base_dir
    spec = load_mission("v/m.yaml")
    assert spec.vehicle == str((tmp_path / "v" / "vehicle.json").resolve())  # beside the spec, wherever it is flown
    flown = mission_vehicle(spec, mission_config(spec), base_dir=tmp_path / "v")
    np.testing.assert_array_equal(flown.cam, other.cam)
    designed = mission_vehicle(parse_mission({"stations": [{"depth_m": 5}]}), mission_config(spec))
    assert not np.allclose(designed.cam, other.cam)
    with pytest.raises(InputError, match="missing.json"):
        mission_vehicle(parse_mission({"stations": [{"depth_m": 5}], "vehicle": str(tmp_path / "missing.json")}),
                        mission_config(spec))  # fmt: skip


def test_the_rotor_check_may_tilt_toward_the_force():
    import math

    from octospar.inspection.attainable import _tilted

    f = np.array([[math.sin(math.radians(30)), 0.0, math.cos(math.radians(30))], [0.0, 0.0, 2.0]])
    turned = _tilted(f * 5.0, np.radians([30.0, 30.0]))
    np.testing.assert_allclose(turned[0], [0.0, 0.0, 5.0], atol=1e-12)  # turned by its whole angle: along z
    np.testing.assert_allclose(turned[1], [0.0, 0.0, 10.0], atol=1e-12)  # already along z: no axis, unchanged
    half = _tilted(f[:1], np.radians([10.0]))[0]
    assert math.degrees(math.acos(half[2] / np.linalg.norm(half))) == pytest.approx(20.0)


@pytest.mark.parametrize("tilt_deg", [0.0, 40.0])
def test_the_rotor_check_finds_the_smallest_margin_that_every_lp_finds(tilt_deg, monkeypatch):
    import octospar.inspection.attainable as att
    from octospar.codesign import Point, candidate
    from octospar.environment.hull import hull_of
    from octospar.inspection.plan import plan
    from octospar.params import preset

    spec = parse_mission({"stations": [{"depth_m": 25, "hold_s": 1}], "geometry": "spar", "scenario": "worst-case",
                          "limits": {"tilt_deg": tilt_deg}})  # fmt: skip
    cand = candidate(Point(0.42, 0.249, 0.542, 0.094), preset())  # anisotropic: the least-norm bound is loose
    cfg = mission_config(spec, base=cand.config)
    seen, smallest = {}, att._smallest
    monkeypatch.setattr(att, "_smallest", lambda *a: seen.update(args=a) or smallest(*a))
    fast = att.check(cfg, cand.vehicle, plan(cfg.blade, spec, hull_of(cfg)), tilt_deg)
    vehicle, lb, ub, forces, t = seen["args"]
    every = np.array([[att.margin(vehicle, lb, ub, np.r_[F, 0.0, 0.0, 0.0]) for F in at] for at in forces])
    best = every.max(axis=0)  # one LP per attitude and time, the best attitude at each time
    assert forces.shape[0] == (5 if tilt_deg else 1) and len(t) > 100
    assert fast.margin_N == best.min() and best[list(t).index(fast.time_s)] == best.min()

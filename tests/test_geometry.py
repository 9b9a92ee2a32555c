"""Geometries of one's own (issue 24): a circular pipe and a rectangular duct from geometry files fly,
meet their walls, replay and fly again from their folders; bad files are one-line errors."""

import dataclasses
import re
import shutil
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import octospar
from octospar.environment import clearances, find_collision, geometry_of, thrust_factor, use_geometry
from octospar.environment.geometry_file import load_geometry_file
from octospar.environment.ground_effect import rotor_wall_wrench
from octospar.errors import InputError
from octospar.params import Blade, GroundEffect, from_dict, to_yaml
from octospar.params.environment import GEOMETRIES
from octospar.report.replay import replay_figure, write_replay
from octospar.report.run_folder import load_flight
from octospar.studies.flights import refly

ROOT = Path(__file__).parents[1]
PIPE = ROOT / "configs" / "geometries" / "pipe-0.8m.yaml"
DUCT = ROOT / "configs" / "geometries" / "duct.yaml"
STILL = {"deflection_x_m": 0.0, "deflection_z_m": 0.0}


def _blade(geometry, **kw) -> Blade:
    return dataclasses.replace(use_geometry(Blade(), str(geometry)), **{**STILL, **kw})


def test_circle_clearance_is_radius_less_offset_less_vehicle_radius():
    b = _blade(PIPE)  # R = 0.4 m, the vehicle's radius 0.25 m
    ex = np.array([0.0, 0.12, -0.03, 0.0])
    ez = np.array([0.0, 0.05, -0.16, 0.1])
    t = y = np.zeros(4)
    gaps = clearances(b, t, ex, y, ez)
    # by hand: 0.4 - sqrt(ex^2 + ez^2) - 0.25
    expected = [0.15, 0.4 - 0.13 - 0.25, 0.4 - np.sqrt(0.0265) - 0.25, 0.05]
    np.testing.assert_allclose(np.min(np.vstack(list(gaps.values())), axis=0), expected, atol=1e-12)
    assert gaps["wall +x"][1] == pytest.approx(0.02) and np.isinf(gaps["ceiling"][1])  # named by the quadrant
    hit = find_collision(b, t, ex, y, ez)
    assert (hit.index, hit.wall) == (2, "floor")
    # the compiled plant's screen is the same distance
    x, z = ca.SX.sym("x"), ca.SX.sym("z")
    from octospar.environment.blade import clearance_expr

    f = ca.Function("c", [x, z], [clearance_expr(b, x, 0.0, z, 0.0)])
    np.testing.assert_allclose([float(f(a, c)) for a, c in zip(ex, ez)], expected, atol=1e-12)


def test_duct_walls_and_centre_steps_from_its_csv():
    b = _blade(DUCT)  # 1.0 m wide, 0.8 m high until 8 m; 0.7 x 0.6 m from 14 m, 5 cm higher
    g = clearances(b, np.zeros(2), np.array([0.2, 0.0]), np.array([0.0, 20.0]), np.array([0.1, 0.05]))
    assert [g[k][0] for k in ("wall +x", "wall -x", "ceiling", "floor")] == pytest.approx([0.05, 0.45, 0.05, 0.25])
    assert [g[k][1] for k in ("wall +x", "ceiling", "floor")] == pytest.approx([0.1, 0.05, 0.05])  # centred at z 0.05
    assert geometry_of(b).walled_axes == (0, 2) and geometry_of(_blade("thesis")).walled_axes == (2,)


def test_rotor_discs_meet_the_circle_along_their_radius():
    ge, g = GroundEffect(), geometry_of(_blade(PIPE))
    k = float(thrust_factor(0.1, 1.0, ge)) - 1  # Eq. 3.46 at 0.1 m
    # the vehicle 0.25 m below the centre line, one upward rotor 0.05 m below it: 0.1 m above the floor
    walls = g.disc_walls(ca.DM(0.0), ca.DM(-0.25), ca.DM(0.0))
    force, _ = rotor_wall_wrench(ca.DM.eye(3), ca.DM([5.0]), np.array([[0.0], [0.0], [-0.05]]),
                                 np.array([[0.0], [0.0], [1.0]]), walls, ge)  # fmt: skip
    np.testing.assert_allclose(np.array(ca.evalf(force)).ravel(), [0, 0, 5.0 * k], atol=1e-12)
    # a disc 0.3 m out at 45 degrees below -x: the wall is 0.1 m away along the radius, normal (1, 0, 1)/sqrt 2
    c = 0.3 / np.sqrt(2)
    walls = g.disc_walls(ca.DM(-c), ca.DM(-c), ca.DM(0.0))
    force, _ = rotor_wall_wrench(
        ca.DM.eye(3), ca.DM([5.0]), np.zeros((3, 1)), np.array([[0.0], [0.0], [1.0]]), walls, ge
    )
    n = np.array([1.0, 0.0, 1.0]) / np.sqrt(2)
    np.testing.assert_allclose(np.array(ca.evalf(force)).ravel(), k * 5.0 * n[2] * n, atol=1e-9)
    # the centre model: the vertical chord through the vehicle, 0.3 m off the axis: sqrt(0.4^2 - 0.3^2)
    floor, ceiling = g.vertical_gaps(ca.DM(0.3), ca.DM(0.0), ca.DM(0.0))
    assert float(floor) == pytest.approx(np.sqrt(0.07)) and float(ceiling) == pytest.approx(np.sqrt(0.07))


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    """The default preset (the pose NMPC) in the pipe and the duct from files: stabilisation and normal, 4 s."""
    out = {}
    for name, path in (("pipe", PIPE), ("duct", DUCT)):
        for scenario in ("stabilization", "normal"):
            out[name, scenario] = octospar.fly(None, scenario, geometry=str(path), duration_s=4.0, seed=2)
    return out


@pytest.mark.parametrize("name", ["pipe", "duct"])
def test_pipe_and_duct_fly_stabilization_and_normal(flights, name):
    for scenario, reach in (("stabilization", 0.0), ("normal", 1.5 * 3.0)):
        f = flights[name, scenario]
        m = f.metrics
        assert m["geometry"] == f"lab-{name}" and m["end_reason"] == "completed" and not m["collided"]
        assert m["distance_m"] == pytest.approx(reach, abs=0.06) and m["peak_pos_error_m"] < 0.06
        p = f.result.x[:, 3:6]
        gap = np.min(np.vstack(list(clearances(f.reference.blade, f.result.t, *p.T).values())), axis=0)
        assert 0.05 < gap.min() < 0.3  # the walls are there, and the vehicle stays off them


def test_collision_with_a_narrowing_pipe(tmp_path):
    narrow = tmp_path / "narrow.yaml"  # 0.8 m at the entrance, 0.3 m at 6 m: the 0.5 m vehicle stops near 3.6 m
    narrow.write_text("shape: circle\nsections: [{depth_m: 0, diameter_m: 0.8}, {depth_m: 6, diameter_m: 0.3}]\n"
                      "motion: {deflection_x_m: 0, deflection_z_m: 0}\n")  # fmt: skip
    cascade = octospar.load_config({"loop": {"controller": "cascade"}})
    f = octospar.fly(cascade, "normal", geometry=str(narrow), duration_s=5.0, seed=1)
    m = f.metrics
    assert m["geometry"] == "narrow" and m["collided"] and m["end_reason"] == "collision"
    hit = m["events"][-1]
    assert hit["type"] == "collision" and 2.5 < hit["y_m"] <= 3.6  # R(y) = 0.4 - y / 24 reaches 0.25 at 3.6 m
    # the hull is at the wall there: by hand, 0.4 - y / 24 - |offset from the axis| - 0.25
    k = int(np.searchsorted(f.result.t, hit["time_s"]))
    x, y, z = f.result.x[k, 3:6]
    assert 0.4 - y / 24 - np.hypot(x, z) - 0.25 == pytest.approx(0.0, abs=2e-3)


def test_pipe_flight_replays_and_flies_again_without_its_file(tmp_path):
    own = tmp_path / "pipe.yaml"
    shutil.copy(PIPE, own)
    flight = octospar.fly(None, "normal", geometry=str(own), duration_s=2.0, seed=2)
    folder = flight.save(tmp_path / "run")
    own.unlink()  # the folder carries the geometry
    assert "diameter_m: 0.8" in (folder / "config.yaml").read_text()
    again = refly(folder)
    for key in ("distance_m", "peak_q_error", "peak_pos_error_m", "rms_pos_error_m", "sse", "collision_time_s"):
        assert again.metrics[key] == flight.metrics[key], key
    fig = replay_figure(load_flight(folder), fps=5)
    walls = fig["frames"][5]["data"][0]
    assert len(walls["x"]) == 24 * 2 * 9  # 24 strips round the tube, 9 stations each
    rec = load_flight(folder)
    k = int(np.searchsorted(rec.t, 1.0))
    cx, cz = 0.0, 0.0  # a still pipe on the axis
    r = np.hypot(np.array(walls["x"]) - cx, np.array(walls["z"]) - cz)
    np.testing.assert_allclose(r, 0.4, atol=2e-4)
    assert abs(rec.p[k, 0]) < 0.1
    html = write_replay(folder, tmp_path / "replay.html", plotlyjs="plotly.min.js")
    assert "lab-pipe geometry" in html.read_text()


def test_the_config_carries_a_geometry_of_its_own():
    own = use_geometry(Blade(), str(PIPE))
    cfg = dataclasses.replace(octospar.preset("octospar"), blade=own)
    assert load_config_text(to_yaml(cfg)).blade == own
    assert "sections" not in to_yaml(octospar.preset("octospar"))  # a built-in's config is written as before
    assert use_geometry(own, "lab-pipe") is own and use_geometry(own, "spar").sections is None
    with pytest.raises(InputError, match=r"blade: geometry: must be one of thesis, spar, duct, pipe"):
        from_dict({"blade": {"geometry": "lab-pipe"}})
    with pytest.raises(InputError, match=r"blade: sections.0.height_m: a circle's section takes diameter_m only"):
        from_dict({"blade": {"geometry": "x", "shape": "circle", "sections": [
            {"depth_m": 0, "diameter_m": 1, "height_m": 1}, {"depth_m": 1, "diameter_m": 1}]}})  # fmt: skip
    with pytest.raises(InputError, match=r"^geometry: must be one of thesis, spar, duct, pipe or a geometry file"):
        use_geometry(Blade(), "box")
    with pytest.raises(InputError, match=r"^geometry: no such geometry file 'nowhere/pipe.yaml'$"):
        use_geometry(Blade(), "nowhere/pipe.yaml")


def load_config_text(text: str):
    import yaml

    return from_dict(yaml.safe_load(text))


BAD = {
    "unknown key": ("shape: circle\ncolour: red\nsections: []\n", "colour: unknown key"),
    "out of range": ("shape: circle\nsections: [{depth_m: 0, diameter_m: 0.8}, {depth_m: 5, diameter_m: -1}]\n",
                     "sections.1.diameter_m: Input should be greater than or equal to 0"),
    "both shapes": ("shape: circle\nsections: [{depth_m: 0, diameter_m: 0.8, width_m: 1}, {depth_m: 5, diameter_m: 1}]\n",
                    "sections.0.width_m: a circle's section takes diameter_m only"),
    "neither": ("shape: rectangle\nsections: [{depth_m: 0, height_m: 0.8}, {depth_m: 5, height_m: 1, width_m: 1}]\n",
                "sections.0.width_m: a rectangle's section needs it"),
    "depths": ("shape: circle\nsections: [{depth_m: 5, diameter_m: 0.8}, {depth_m: 5, diameter_m: 1}]\n",
               "sections.1.depth_m: depths must increase (got 5 after 5)"),
    "yaml": ("shape: circle\nsections: [{depth_m: 0\n", "line 3"),
    "not a shape": ("shape: hexagon\nsections_csv: s.csv\n", "shape: Input should be 'rectangle' or 'circle'"),
    "built-in name": ("name: pipe\nshape: circle\nsections_csv: s.csv\n", "name: 'pipe' is a built-in geometry's"),
    "csv value": ("shape: rectangle\nsections_csv: s.csv\n", "s.csv: line 3: width_m: not a number ('wide')"),
    "csv column": ("shape: rectangle\nsections_csv: c.csv\n", "c.csv: line 1: unknown column 'colour'"),
    "csv depths": ("shape: rectangle\nsections_csv: d.csv\n", "d.csv: line 3: depth_m: depths must increase"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(BAD))
def test_bad_geometry_files_name_the_field_or_line(tmp_path, case):
    text, needle = BAD[case]
    (tmp_path / "s.csv").write_text("depth_m,width_m,height_m\n0,1,0.8\n5,wide,0.8\n")
    (tmp_path / "c.csv").write_text("depth_m,colour\n0,1\n")
    (tmp_path / "d.csv").write_text("depth_m,width_m,height_m\n3,1,0.8\n2,1,0.8\n")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(InputError) as err:
        load_geometry_file(bad)
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_bad_geometry_file_on_the_command_line(tmp_path, cli):
    bad = tmp_path / "bad.yaml"
    bad.write_text(BAD["both shapes"][0])
    code, out, err = cli("fly", "stabilization", "--geometry", str(bad))
    assert code == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert f"{bad}: sections.0.width_m: a circle's section takes diameter_m only" in err
    code, _, err = cli("fly", "stabilization", "--geometry", "box")
    assert code == 2 and "--geometry: must be one of thesis, spar, duct, pipe or a geometry file" in err


def test_campaign_and_tuning_specs_take_a_geometry_file_beside_them(tmp_path):
    from octospar.studies.campaign.runs import expand
    from octospar.studies.campaign.spec import parse_spec
    from octospar.studies.tuning.spec import load_tuning_spec

    shutil.copy(PIPE, tmp_path / "pipe.yaml")
    spec = parse_spec({"name": "p", "flight": {"geometry": "pipe.yaml", "duration_s": 1}, "axes": {"seed": [0]}})
    (run,) = expand(spec, tmp_path)
    assert run.flight["geometry"] == "lab-pipe" and run.config["blade"]["sections"][1]["depth_m"] == 20.0
    (tmp_path / "t.yaml").write_text("objective: {geometry: pipe.yaml}\n")
    assert load_tuning_spec(tmp_path / "t.yaml").objective.geometry == str(tmp_path / "pipe.yaml")
    with pytest.raises(InputError, match="flight.geometry: must be one of thesis, spar, duct, pipe or a geometry"):
        parse_spec({"name": "p", "flight": {"geometry": "box"}})


def test_built_ins_are_the_registry_and_no_code_tests_a_geometry_name():
    assert GEOMETRIES == ("thesis", "spar", "duct", "pipe")
    pipe, duct = geometry_of(Blade(geometry="pipe")), geometry_of(Blade(geometry="duct"))
    assert pipe.shape == "circle" and duct.walled_axes == (0, 2) and pipe.motion == duct.motion
    src = ROOT / "src" / "octospar"
    pattern = re.compile(r"""geometry\s*(==|!=|in|not in)\s*[("']+(thesis|spar|duct|pipe)""")
    hits = [f"{p.relative_to(src)}:{n}" for p in src.rglob("*.py") for n, line in enumerate(p.read_text().splitlines(), 1)
            if pattern.search(line)]  # fmt: skip
    assert hits == []


def test_tube_is_the_thesis_geometry_by_its_prose_name():
    assert use_geometry(Blade(geometry="spar"), "tube").geometry == "thesis"
    with pytest.raises(InputError, match="must be one of thesis, spar, duct, pipe or a geometry file"):
        use_geometry(Blade(), "tubes")

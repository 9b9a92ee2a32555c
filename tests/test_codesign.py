"""octospar codesign (issue 27): the space's thesis point, the sizing rules, the screens, the spec, a tiny study."""

import dataclasses
import json

import numpy as np
import pytest

from octospar.codesign import Point, candidate, parse_codesign, thesis_point
from octospar.codesign.objectives import hover_power_W
from octospar.codesign.screens import common_chord, screen, screen_point
from octospar.codesign.space import catalogue
from octospar.design import vehicle_of
from octospar.errors import InputError
from octospar.params import from_dict, preset

TINY = """name: tiny
space: {D_max_m: [0.45, 0.5]}
reach: {seeds: [1], duration_s: 1.0}
survival: {seeds: [1], duration_s: 1.0, fault_time_s: 0.5}
trials: 2
"""


def test_the_thesis_point_is_the_default_vehicle():
    base = preset()
    c = candidate(thesis_point(base), base)
    v = vehicle_of(base)
    np.testing.assert_allclose(c.vehicle.directions, v.directions, atol=1e-9, rtol=0)
    np.testing.assert_allclose(c.vehicle.positions_m, v.positions_m, atol=1e-9, rtol=0)
    np.testing.assert_allclose(c.vehicle.cam, v.cam, atol=1e-9, rtol=0)
    assert abs(c.config.vehicle.mass_kg - 0.8422) < 1e-9 and abs(c.config.vehicle.rod_length_m - 0.113) < 1e-9
    np.testing.assert_allclose(c.config.vehicle.inertia_kg_m2, (0.0028,) * 3, atol=1e-12)
    assert c.config == base  # nothing else changed either, the MPC weights included


def test_a_smaller_vehicle_is_lighter_with_a_shorter_rod_and_a_smaller_radius():
    base = preset()
    big = candidate(thesis_point(base), base)
    small = candidate(dataclasses.replace(thesis_point(base), D_max_m=0.40), base)
    assert small.config.vehicle.mass_kg < big.config.vehicle.mass_kg
    assert small.config.vehicle.rod_length_m == pytest.approx(0.113 - 0.05)  # Eq. 2.27's slope, anchored (E6)
    assert small.config.blade.vehicle_radius_m == pytest.approx(0.20) and small.config.sizing.D_max_m == 0.40
    assert small.config.vehicle.mass_kg == pytest.approx(0.8422 + 0.152 * (0.063 / 0.113 - 1))  # the frame line
    assert all(a < b for a, b in zip(small.config.vehicle.inertia_kg_m2, big.config.vehicle.inertia_kg_m2))
    assert np.linalg.norm(small.vehicle.positions_m, axis=0) == pytest.approx(np.full(8, 0.063))


def test_another_rotor_scales_the_input_weights_and_brings_its_own_power():
    base = preset()
    c = candidate(dataclasses.replace(thesis_point(base), rotor="Gemfan 5050BN"), base)
    fit = catalogue()["Gemfan 5050BN"][1]
    k = (base.rotor.K_F_N / fit.K_F_N) ** 2
    assert c.vehicle.K_F_N == fit.K_F_N and c.vehicle.kappa_m == pytest.approx(fit.kappa_m)
    for name in ("R", "R_d", "R_after_fault", "R_d_after_fault"):
        assert getattr(c.config.pose_mpc, name) == pytest.approx(getattr(base.pose_mpc, name) * k)
    assert c.config.pose_mpc.Q_v == base.pose_mpc.Q_v  # the state weights are kept
    assert hover_power_W(c) != hover_power_W(candidate(thesis_point(base), base))


def test_the_general_power_is_the_hq5045_one_for_its_log():
    from octospar.inspection.fly import rotor_power_W as hq

    f = np.array([0.5, 3.0, -4.1, 9.9])
    np.testing.assert_allclose(catalogue()["HQ Prop 5045"][0].power_W(f), hq(f))


def test_common_chord_is_exact():
    r = 1.0
    c1, n1 = np.zeros(3), np.array([0.0, 0.0, 1.0])  # a disc in z = 0 and one in x = 0.6, centred 0.6 off
    assert common_chord(c1, n1, np.array([0.6, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), r) == pytest.approx(1.6)
    assert common_chord(c1, n1, np.array([0.6, 0.0, 0.0]) + [0, 0, 1.5], np.array([1.0, 0.0, 0.0]), r) == 0.0


def test_the_screens_reject_crossing_casings_no_hover_and_a_low_rank_with_the_reason():
    base = preset()
    small = dataclasses.replace(thesis_point(base), D_max_m=0.38)  # rotors placed by the sizing (Fig. 2.11)
    s = screen(candidate(small, base), 7.5)
    assert not s.passed and "casings of rotors 1 and 3 cross" in s.reason
    assert s.values["casing_gap_m"] == pytest.approx(-0.048, abs=5e-4)
    assert s.values["sum_abs_V"] == pytest.approx(18.0177528944, abs=1e-9)  # Eq. 2.19 of the thesis design
    heavy = dataclasses.replace(base, vehicle=dataclasses.replace(base.vehicle, mass_kg=12.0))
    _, s = screen_point(thesis_point(heavy), heavy, 7.5, casing_clearance_m=-0.1)
    assert s.reason.startswith("no hover") and "rotor.K_F_N" in s.reason
    cand, s = screen_point(Point(0.5, 0.0, 0.0, 0.0), base, 7.5)
    assert cand is None and "rank 3 < 6" in s.reason
    _, s = screen_point(Point(0.5, 0.3, 0.1, 0.2), base, 7.5)
    assert s.reason.startswith("cond(V)")
    # placed as the sizing places them the thesis's casings clear (at the flown L_rod = 0.113 m they would cross, E6)
    _, s = screen_point(thesis_point(base), base, 7.5)
    assert s.passed and s.values["casing_gap_m"] == pytest.approx(0.0615, abs=5e-4)
    assert s.values["spar_depth_limit_m"] == pytest.approx(41.35, abs=0.05)
    # the hull of its casings spans 0.35 m level, not the sphere's 0.5 m: the spar narrows to it 6 m deeper
    hulled = dataclasses.replace(base, blade=dataclasses.replace(base.blade, hull="casings"))
    _, s = screen_point(thesis_point(hulled), hulled, 7.5)
    assert s.passed and s.values["spar_depth_limit_m"] == pytest.approx(47.475, abs=0.05)


def test_a_bad_spec_is_one_line_naming_the_field(tmp_path, cli):
    for text, field in (("reach: {seeds: [1, 10001]}\n", "reach.seeds"), ("space: {D_max_m: [0.5, 0.3]}\n", "space.D_max_m"),
                        ("survival: {duration_s: 2, fault_time_s: 3}\n", "survival"), ("smaple: tpe\n", "smaple")):  # fmt: skip
        spec = tmp_path / "bad.yaml"
        spec.write_text(text)
        code, out, err = cli("codesign", str(spec), "--out", str(tmp_path / "o"))
        assert code == 2 and out == "" and err.count("\n") == 1 and field in err, (text, err)
    with pytest.raises(InputError, match="reserved for evaluation"):
        parse_codesign({"survival": {"seeds": [10000]}})


def test_a_tiny_study_runs_and_resumes_without_flying_again(tmp_path, cli):
    import octospar.api

    spec = tmp_path / "tiny.yaml"
    spec.write_text(TINY)
    out = tmp_path / "study"
    code, text, err = cli("codesign", str(spec), "--out", str(out), "--workers", "0", "--json")
    assert code == 0, err
    info = json.loads(text)
    assert info["trials"] == 2 and info["flown"] + info["screened"] == 2 and info["flights"] >= 9
    base = info["base"]
    assert base["trial"] == 0 and base["folder"] == "trials/0000" and base["screen_failed"] is None
    trial0 = out / "trials" / "0000"
    assert {p.name for p in trial0.iterdir()} == {"vehicle.json", "config.yaml", "metrics.json"}
    stamp = (trial0 / "metrics.json").stat().st_mtime_ns
    assert (out / "pareto.md").is_file() and (out / "pareto.png").is_file()
    assert "| 0*† |" in (out / "pareto.md").read_text()  # the base, alone flown, is on the front
    again = octospar.api.codesign(spec, out, workers=0)  # resumes: the budget is spent, nothing flies
    assert again["flights"] == 0 and again["trials"] == 2 and (trial0 / "metrics.json").stat().st_mtime_ns == stamp
    assert again["base"] == base


def test_a_killed_trial_is_failed_and_its_point_asked_again(tmp_path):
    import optuna

    from octospar.codesign.run import codesign
    from octospar.codesign.sampling import distributions
    from octospar.codesign.spec import load_codesign
    from octospar.codesign.study import open_study

    spec = tmp_path / "tiny.yaml"
    spec.write_text(TINY.replace("trials: 2", "trials: 1"))
    out = tmp_path / "study"
    assert codesign(spec, out)["flown"] == 1  # the base's design
    s = load_codesign(spec)
    study = open_study(s, out)
    point = {"D_max_m": 0.5, "c_top": 0.3, "c_bottom": 0.1, "b_frac": 0.2, "rotor": "HQ Prop 5045"}  # cond(V) 238
    study.enqueue_trial(point)
    study.ask(distributions(s, preset()))  # RUNNING, as a study killed with kill -9 leaves it
    info = codesign(spec, out, trials=2)
    trials = optuna.load_study(study_name="tiny", storage=f"sqlite:///{out / 'study.sqlite3'}").trials
    assert trials[1].state == optuna.trial.TrialState.FAIL and trials[1].user_attrs["interrupted"]
    assert trials[2].params == point and trials[2].state == optuna.trial.TrialState.FAIL
    assert trials[2].user_attrs["screened"].startswith("cond(V)") and info["flights"] == 0


def test_the_shipped_spec_is_valid_and_holds_the_base_design():
    from pathlib import Path

    from octospar.codesign.sampling import distributions
    from octospar.codesign.spec import load_codesign
    from octospar.codesign.study import base_config

    path = Path(__file__).resolve().parents[1] / "configs" / "codesign" / "spar.yaml"
    s = load_codesign(path)
    base = base_config(s, path.parent)
    point = thesis_point(base).to_dict()
    for name, dist in distributions(s, base).items():
        assert dist._contains(dist.to_internal_repr(point[name])), name


def test_the_held_out_evaluation_flies_the_front_on_reserved_seeds_once(tmp_path, cli):
    import octospar.api

    spec = tmp_path / "tiny.yaml"
    spec.write_text(TINY + "evaluation: {hulls: [sphere, casings]}\n")
    out = tmp_path / "study"
    info = octospar.api.codesign(spec, out, workers=0, evaluate=[10000, 10001])
    ev = info["evaluation"]
    records = json.loads((out / "evaluation.json").read_text())
    trials = {r["trial"] for r in records}
    assert 0 in trials and {r["hull"] for r in records} == {"sphere", "casings"}
    base = next(r for r in records if r["trial"] == 0 and r["hull"] == "sphere")
    assert base["seeds"] == [10000, 10001] and len(base["reach_m"]) == 2 and base["power_ratio"] == pytest.approx(1.0)
    assert not base["meets"] and ev["meets"]["sphere"] == []  # 1 s of flight reaches no 44 m
    assert ev["flights"] == len(records) * (2 + 8) and "| 0* |" in (out / "evaluation.md").read_text()
    again = octospar.api.codesign(spec, out, workers=0, evaluate=[10000, 10001])
    assert again["evaluation"]["flights"] == 0 and json.loads((out / "evaluation.json").read_text()) == records
    with pytest.raises(InputError, match="seed 3 may have chosen"):
        octospar.api.codesign(spec, out, workers=0, evaluate=[10000, 3])
    for bad in ("10000,x", "3"):  # not seeds; a seed that may have chosen
        code, text, err = cli("codesign", str(spec), "--out", str(out), "--evaluate", bad)
        assert code == 2 and text == "" and err.count("\n") == 1 and "evaluate" in err, err
    with pytest.raises(InputError, match="evaluation.seeds"):  # a spec never carries evaluation seeds
        parse_codesign({"evaluation": {"seeds": [10000]}})


def test_the_hypervolume_is_exact_for_boxes():
    from octospar.codesign.pareto import hypervolume

    box = ((0.0, 1.0), (1.0, 0.0), (1.0, 0.0))  # reach up, error and power down, each over [0, 1]
    assert hypervolume(np.array([[0.5, 0.5, 0.5]]), box) == pytest.approx(0.125)
    two = np.array([[1.0, 0.5, 0.5], [0.5, 0.0, 0.5]])  # 0.25 + 0.25, overlapping in 0.5 * 0.5 * 0.5
    assert hypervolume(two, box) == pytest.approx(0.375)
    assert hypervolume(np.array([[-1.0, 0.5, 0.5]]), box) == 0.0  # outside on the bad side: nothing
    assert hypervolume(np.array([[2.0, -1.0, -1.0]]), box) == pytest.approx(1.0)  # clipped to the box


def test_tpe_asks_past_screened_trials(tmp_path):
    # Optuna 4.9's multi-objective TPE fails on PRUNED trials once they outnumber the flown ones among its best;
    # screened trials are told FAIL, which it leaves out
    import optuna

    from octospar.codesign.sampling import distributions
    from octospar.codesign.study import open_study

    s = parse_codesign({"name": "t", "sampler": "tpe", "reach": {"seeds": [1]}})
    study = open_study(s, tmp_path, parallel=True)
    study.tell(study.ask(distributions(s, preset())), [40.0, 0.1, 600.0])
    for _ in range(12):
        study.tell(study.ask(distributions(s, preset())), state=optuna.trial.TrialState.FAIL)
    study.ask(distributions(s, preset()))  # one RUNNING, as on Dask
    asked = study.ask(distributions(s, preset()))  # with PRUNED trials this ask raised ValueError
    assert isinstance(study.sampler, optuna.samplers.TPESampler) and set(asked.params) == set(
        distributions(s, preset())
    )


def test_ones_own_log_and_rotor_masses(tmp_path):
    from importlib import resources

    from octospar.codesign.spec import load_codesign

    log = tmp_path / "logs" / "mine.csv"
    log.parent.mkdir()
    log.write_bytes((resources.files("octospar") / "data" / "rotors" / "hq-5050.csv").read_bytes())
    spec = tmp_path / "s.yaml"
    spec.write_text("space: {rotors: [HQ Prop 5045, logs/mine.csv], rotor_mass_kg: {HQ Prop 5045: 0.04, "
                    "logs/mine.csv: 0.05}}\n")  # fmt: skip
    s = load_codesign(spec)
    assert s.space.rotors[1] == str(log) and str(log) in s.space.rotor_mass_kg  # beside the spec, absolute
    base = preset()
    own = candidate(dataclasses.replace(thesis_point(base), rotor=str(log)), base, s.space.rotor_mass_kg)
    shipped = candidate(dataclasses.replace(thesis_point(base), rotor="HQ Prop 5050"), base)
    assert own.vehicle.K_F_N == pytest.approx(shipped.vehicle.K_F_N, rel=1e-12)  # the same log, the same fit
    assert own.config.vehicle.mass_kg == pytest.approx(base.vehicle.mass_kg + 8 * 0.01, rel=1e-12)
    with pytest.raises(InputError, match="rotor_mass_kg: give the base's rotor"):
        parse_codesign({"space": {"rotor_mass_kg": {"HQ Prop 5050": 0.05}}})
    with pytest.raises(InputError, match="'HQ Prop 5050' is not among the rotors"):
        parse_codesign({"space": {"rotor_mass_kg": {"HQ Prop 5045": 0.04, "HQ Prop 5050": 0.05}}})
    log.write_text("Time (s),Thrust (N)\n0,1\n")  # no torque, no speed: the study stops before it starts
    spec.write_text(TINY.replace("space: {D_max_m: [0.45, 0.5]}", "space: {rotors: [HQ Prop 5045, logs/mine.csv]}"))
    import octospar.api

    with pytest.raises(InputError, match="mine.csv.*Torque"):
        octospar.api.codesign(spec, tmp_path / "out", workers=0)
    assert not (tmp_path / "out" / "trials").exists()


def test_the_hypervolume_history_grows_with_the_front(tmp_path):
    import optuna

    from octospar.codesign.pareto import hypervolume_history, plot_hypervolumes

    study = optuna.create_study(directions=["maximize", "minimize", "minimize"])
    for values in ([40.0, 0.1, 600.0], [36.0, 0.2, 900.0], [41.0, 0.05, 300.0]):  # the second adds nothing
        study.add_trial(optuna.trial.create_trial(values=values))
    study.add_trial(optuna.trial.create_trial(state=optuna.trial.TrialState.FAIL, user_attrs={"screened": "cond(V)"}))
    (n1, h1), (n2, h2), (n3, h3), (n4, h4) = hypervolume_history(study)
    assert (n1, n4) == (1, 4) and h1 == pytest.approx(0.5 * (2 / 3) * 0.5) and h2 == h1 and h3 > h2 and h4 == h3
    assert plot_hypervolumes({"nsga2, seed 0": hypervolume_history(study)}, tmp_path / "hv.png").stat().st_size > 0


def test_a_point_asked_again_takes_the_flown_numbers(tmp_path):
    import optuna

    from octospar.codesign.run import codesign
    from octospar.codesign.spec import load_codesign
    from octospar.codesign.study import open_study

    spec = tmp_path / "tiny.yaml"
    spec.write_text(TINY.replace("trials: 2", "trials: 1"))
    out = tmp_path / "study"
    first = codesign(spec, out)
    study = open_study(load_codesign(spec), out)
    study.enqueue_trial(study.trials[0].params)  # the base's design again, as NSGA-II may ask it
    again = codesign(spec, out, trials=2)
    twin = optuna.load_study(study_name="tiny", storage=f"sqlite:///{out / 'study.sqlite3'}").trials[1]
    assert again["flights"] == 0 and again["this_run"]["reused"] == 1 and twin.user_attrs["same_as"] == 0
    assert twin.values == [first["base"][k] for k in ("reach_m", "survival_m", "hover_power_W")]
    assert again["flown"] == 1  # the twin is not a second design


def test_the_shipped_codesign_result_reaches_44_m_held_out(cli_json):
    # trial 82 of configs/codesign/spar-casings.yaml; seed 10002 is its worst of the five evaluation seeds
    folder = "configs/codesign/results/spar-casings-0082"
    m = cli_json("fly", "worst-case", "--geometry", "spar", "--disturbance", "10", "--duration", "60", "--seed",
                 "10002", "--config", f"{folder}/config.yaml", "--vehicle", f"{folder}/vehicle.json")  # fmt: skip
    assert m["end_reason"] == "collision" and m["distance_m"] >= 44.0  # 44.07 m when measured (docs/codesign.md)


@pytest.mark.parametrize(("mode", "moved"), [("pairs", [2, 3]), ("rotors", [1])])
def test_a_c_and_b_per_pair_or_rotor_hold_the_thesis_and_move_one_unit_alone(mode, moved):
    from octospar.codesign.study import distributions

    base = preset()
    p = thesis_point(base, mode)
    X0 = candidate(thesis_point(base), base).vehicle.directions
    np.testing.assert_allclose(candidate(p, base).vehicle.directions, X0, atol=1e-12)
    assert Point.from_dict(p.to_dict(), base) == p and len(p.c) == (4 if mode == "pairs" else 8)
    q = Point.from_dict({**p.to_dict(), "c_2": 0.5, "b_2": 0.9}, base)
    X = candidate(q, base).vehicle.directions
    assert np.flatnonzero(np.abs(X - X0).max(axis=0) > 1e-12).tolist() == moved
    np.testing.assert_allclose(np.linalg.norm(X, axis=0), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(X[1:, moved]), [[0.9 * np.sqrt(0.75)] * len(moved), [0.5] * len(moved)])
    np.testing.assert_array_equal(np.sign(X[:, moved]), np.sign(X0[:, moved]))  # the family's signs kept
    dists = distributions(parse_codesign({"space": {"directions": mode}}), base)
    assert set(dists) == {"D_max_m", "rotor", *(f"{n}_{k + 1}" for n in "cb" for k in range(len(p.c)))}
    assert all(d._contains(d.to_internal_repr(p.to_dict()[k])) for k, d in dists.items())


def test_the_mission_depth_stops_at_the_first_depth_a_run_failed():
    from octospar.codesign.objectives import mission_depth

    def run(depth, ok):
        return {"kind": "mission", "depth_m": depth, "value": float(ok)}

    assert mission_depth([run(34, 1), run(34, 1), run(40, 1), run(40, 0)]) == 34
    assert mission_depth([run(40, 1), run(34, 1)]) == 40
    assert mission_depth([run(34, 0), run(40, 1)]) == 0.0  # a deeper success does not count past a failure
    with pytest.raises(InputError, match="mission: .*reserved for evaluation"):
        parse_codesign({"mission": {"spec": "m.yaml", "seed": 9999, "runs": 2}})  # runs fly 9999 and 10000
    with pytest.raises(InputError, match="mission.depth"):
        parse_codesign({"mission": {"spec": "m.yaml", "depth": [3]}})


def test_a_study_with_a_mission_has_its_depth_as_fourth_objective(tmp_path):
    from octospar.codesign.run import codesign

    (tmp_path / "m.yaml").write_text("stations: [{depth_m: 1.5, hold_s: 0.5}]\ngeometry: thesis\nhover_s: 1\n")
    spec = tmp_path / "tiny.yaml"
    spec.write_text(TINY.replace("trials: 2", "trials: 1") + "mission: {spec: m.yaml, runs: 1, depths: [1.5, 60]}\n")
    info = codesign(spec, tmp_path / "study")
    assert info["front"][0]["mission_depth_m"] == 1.5  # 60 m is past the tube's end: not planned, no flight
    metrics = json.loads((tmp_path / "study" / "trials" / "0000" / "metrics.json").read_text())
    ends = {r["depth_m"]: r["end_reason"] for r in metrics["flights_detail"] if r["kind"] == "mission"}
    assert ends[1.5] == "completed" and ends[60.0].startswith("not planned")
    assert "mission depth [m]" in (tmp_path / "study" / "pareto.md").read_text()
    flown = next(r for r in metrics["flights_detail"] if r["kind"] == "mission" and r["depth_m"] == 1.5)
    spec.write_text(spec.read_text().replace("depths: [1.5, 60]}", f"depths: [1.5], max_attitude_deg: "
                                             f"{0.5 * flown['peak_attitude_error_deg']}}}"))  # fmt: skip
    strict = codesign(spec, tmp_path / "strict")  # the same flight, its attitude error now over the limit
    assert strict["front"][0]["mission_depth_m"] == 0.0


def test_start_points_are_flown_first_in_the_study_s_own_mode(tmp_path, cli):
    import optuna

    from octospar.codesign.run import codesign

    start = "start: [{D_max_m: 0.48, c_top: 0.3, c_bottom: 0.5, b_frac: 0.2}]\n"
    spec = tmp_path / "tiny.yaml"
    spec.write_text(TINY.replace("space: {D_max_m: [0.45, 0.5]}", "space: {D_max_m: [0.45, 0.5], directions: pairs}")
                    + start)  # fmt: skip
    codesign(spec, tmp_path / "study")
    trial = optuna.load_study(study_name="tiny", storage=f"sqlite:///{tmp_path / 'study' / 'study.sqlite3'}").trials[1]
    up = [z > 0 for z in preset().vehicle.sign_pattern[2][::2]]  # the pairs above the centre of mass
    assert trial.params == {"D_max_m": 0.48, **{f"c_{k + 1}": 0.3 if u else 0.5 for k, u in enumerate(up)},
                              **{f"b_{k + 1}": 0.2 for k in range(4)}, "rotor": "HQ Prop 5045"}  # fmt: skip
    for bad, words in (("c_topp: 0.3", "start.0: unknown parameter 'c_topp'"), ("D_max_m: 0.6", "start.0: D_max_m")):
        spec.write_text(TINY + start.replace("D_max_m: 0.48", bad))
        code, out, err = cli("codesign", str(spec), "--out", str(tmp_path / bad[:5]))
        assert code == 2 and words in err and len(err.strip().splitlines()) == 1, err


def test_a_study_resumes_only_with_its_spec_a_field_added_since_taken_at_its_default(tmp_path):
    from octospar.codesign.study import open_study

    spec = parse_codesign({"name": "s"})
    study = open_study(spec, tmp_path)
    started = json.loads(study.user_attrs["spec"])
    del started["start"], started["space"]["directions"]  # as a study started before these fields existed
    study.set_user_attr("spec", json.dumps(started))
    open_study(spec, tmp_path)  # their defaults: the same search
    with pytest.raises(InputError, match=r"another spec \(space, start differ\)"):
        open_study(parse_codesign({"name": "s", "space": {"directions": "pairs"}, "start": [{"D_max_m": 0.4}]}),
                   tmp_path)  # fmt: skip
    open_study(parse_codesign({"name": "s", "trials": 7, "battery": {"energy_Wh": 30}}), tmp_path)  # the budget


def test_a_rotor_moved_in_along_its_arm_moves_its_torque_arm_and_its_casing_and_may_meet_the_body():
    from octospar.codesign.study import distributions
    from octospar.environment.hull import hull_of

    base = dataclasses.replace(preset(), blade=dataclasses.replace(preset().blade, hull="casings", geometry="spar"))
    full = thesis_point(base, "rotors", arms=True)
    assert full.r == (1.0,) * 8 and candidate(full, base).config == candidate(thesis_point(base), base).config
    moved = Point.from_dict({**full.to_dict(), "r_2": 0.6}, base)
    c0, c = candidate(full, base), candidate(moved, base)
    np.testing.assert_allclose(c.vehicle.positions_m[:, 1], 0.6 * c0.vehicle.positions_m[:, 1], rtol=1e-12)
    np.testing.assert_array_equal(
        np.delete(c.vehicle.positions_m, 1, axis=1), np.delete(c0.vehicle.positions_m, 1, axis=1)
    )
    h0, h = hull_of(c0.config), hull_of(c.config)  # the casing's sphere follows the rotor (centre 0: the case)
    np.testing.assert_allclose(h.centres_m[2], 0.6 * h0.centres_m[2], rtol=1e-12)
    np.testing.assert_allclose(np.array(c.config.vehicle.inertia_kg_m2) / c0.config.vehicle.inertia_kg_m2,
                               (7 + 0.36) / 8, rtol=1e-12)  # fmt: skip
    assert not np.allclose(c.vehicle.cam[3:], c0.vehicle.cam[3:])  # a shorter torque arm
    _, s = screen_point(Point.from_dict({**full.to_dict(), "r_2": 0.2}, base), base, 40)
    assert not s.passed and "rotor 2 meets the central case" in s.reason
    spec = parse_codesign({"space": {"directions": "pairs", "arm_frac": [0.5, 1.0]}})
    assert {f"r_{k}" for k in range(1, 5)} <= set(distributions(spec, base))
    with pytest.raises(InputError, match="arm_frac: the arms move per pair or per rotor"):
        parse_codesign({"space": {"arm_frac": [0.5, 1.0]}})
    with pytest.raises(InputError, match="vehicle.arm_scale has 3 entries"):
        from_dict({"vehicle": {"arm_scale": [1.0, 0.5, 0.5]}})


@pytest.mark.parametrize("sampler", ["tpe", "nsga2"])
def test_screens_as_constraints_tell_the_sampler_an_infeasible_point_that_no_front_shows(tmp_path, sampler):
    import optuna

    from octospar.codesign.pareto import flown, front
    from octospar.codesign.run import codesign

    point = {"D_max_m": 0.5, "c_top": 0.3, "c_bottom": 0.1, "b_frac": 0.2, "rotor": "HQ Prop 5045"}  # cond(V) 238
    spec = tmp_path / "tiny.yaml"
    spec.write_text(TINY + f"screens: {{as_constraints: true}}\nsampler: {sampler}\nstart: [{json.dumps(point)}]\n")
    info = codesign(spec, tmp_path / "study")
    study = optuna.load_study(study_name="tiny", storage=f"sqlite:///{tmp_path / 'study' / 'study.sqlite3'}")
    t = study.trials[1]
    assert t.state == optuna.trial.TrialState.COMPLETE and t.user_attrs["screened"].startswith("cond(V)")
    assert t.values == [0.0, 10.0, 1e5] and t.system_attrs["constraints"] == [1.0]  # what the sampler reads
    assert study.trials[0].system_attrs["constraints"] == [-1.0]  # the flown base: feasible
    assert [x.number for x in flown(study)] == [0] == [x.number for x in front(study)]
    assert info["screened"] == 1 and info["flights"] == 9

"""``octospar tune``: Tables 7.2/7.5, Eq. 7.2-7.6/7.12, EI-plus, the surrogate method, durable studies, errors."""

import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
from contextlib import closing
from pathlib import Path

import numpy as np
import optuna
import pytest
from scipy.stats import norm

from octospar.model.layout import STATE
from octospar.params import load_config, preset, to_dict
from octospar.studies.flights import fly
from octospar.studies.tuning import (
    EIPlusSampler,
    ThesisRandomSampler,
    TuningSpec,
    apply,
    evaluate,
    expected_improvement,
    flight_value,
    load_tuning_spec,
    merge,
    open_study,
    parse_tuning_spec,
    run_study,
    space_for,
    tune,
)
from octospar.studies.tuning.eiplus import SEProcess
from octospar.studies.tuning.objective import Task
from octospar.studies.tuning.surrogate import fit_and_optimise

optuna.logging.set_verbosity(optuna.logging.WARNING)

#: a weights-only attitude study on very short flights (nothing to compile, about 0.3 s a trial)
WEIGHTS_ONLY = {"T_s": None, "N_p": None, "N_c": None}
SHORT = {"kind": "eq7.6", "scenario": "stabilization", "duration_s": 0.5, "seeds": [0]}


def spec_of(**fields) -> TuningSpec:
    return parse_tuning_spec({"name": "t", "controller": "attitude", "base": {"preset": "matched"},
                              "parameters": WEIGHTS_ONLY, "objective": SHORT, **fields})  # fmt: skip


def test_table_7_2_and_7_5_spaces():
    att = {p.name: p for p in space_for("attitude")}
    assert list(att) == ["T_s", "N_p", "N_c", "Q_q", "Q_w", "R", "R_d"]
    assert (att["T_s"].low, att["T_s"].high, att["T_s"].integer, att["T_s"].config_value(12)) == (8, 16, True, 0.012)
    assert (att["N_p"].low, att["N_p"].high, att["N_c"].low, att["N_c"].high) == (6, 15, 2, 5)
    assert all(att[n].log and (att[n].low, att[n].high) == (1e3, 1e5) for n in ("Q_q", "R", "R_d"))
    assert (att["Q_w"].low, att["Q_w"].high) == (1.0, 100.0)  # App. G.6.2's span (E13)
    pos = {p.name: p for p in space_for("position")}
    assert len(pos) == 13 and pos["T_s"].step == 10 and (pos["T_s"].low, pos["T_s"].high) == (80, 160)
    assert {n: (p.low, p.high) for n, p in pos.items() if n.startswith("Q_d")} == {
        "Q_dx": (1e3, 1e8), "Q_dy": (1e3, 1e8), "Q_dz": (1e3, 1e8)}  # fmt: skip
    assert pos["R_dz"].path == "position_mpc.R_d.2" and pos["Q_y"].path == "position_mpc.Q_pos.1"


def test_apply_writes_config_fields_and_scales_milliseconds():
    base = to_dict(preset("matched"))
    values = {"T_s": 120, "Q_y": 12.5, **{p.name: p.low for p in space_for("position") if p.name not in ("T_s", "Q_y")}}
    out = apply(base, space_for("position"), values)
    cfg = load_config(None, preset_name="matched")
    assert out["position_mpc"]["sample_time_s"] == pytest.approx(0.12)
    assert out["position_mpc"]["Q_pos"][1] == 12.5 and base["position_mpc"]["Q_pos"][1] == cfg.position_mpc.Q_pos[1]


@pytest.mark.parametrize(
    ("parameters", "message"),
    [({"Q_nope": {"low": 1, "high": 2}}, "parameters.Q_nope: unknown parameter; choose one of: T_s, N_p"),
     ({"Q_q": {"low": 10, "high": 10}}, "parameters.Q_q: empty span [10, 10]"),
     ({"Q_q": {"low": 0, "high": 10}}, "parameters.Q_q: a log span must be positive"),
     ({"Q_q": {"lo": 1}}, "parameters.Q_q.lo: unknown key"),
     ({"N_p": {"step": "x"}}, "parameters.N_p: step must be an integer"),
     ({"Q_q": {"scale": 0}}, "parameters.Q_q: scale must be a positive number"),
     ({"N_p": {"log": True, "step": 2}}, "parameters.N_p: a log span of integers takes step 1"),
     ({n: None for n in ("T_s", "N_p", "N_c", "Q_q", "Q_w", "R", "R_d")}, "parameters: nothing left to tune")],
)  # fmt: skip
def test_bad_parameter_spans_are_named(parameters, message):
    with pytest.raises(ValueError, match=None) as err:
        space_for("attitude", parameters)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_spans_can_be_changed_dropped_and_added():
    space = space_for("attitude", {"Q_w": {"low": 1, "high": 10}, "N_c": None,
                                   "delay": {"path": "loop.computation_delay_s", "low": 0, "high": 0.01}})  # fmt: skip
    names = {p.name: p for p in space}
    assert "N_c" not in names and (names["Q_w"].low, names["Q_w"].high, names["Q_w"].log) == (1.0, 10.0, True)
    out = apply(to_dict(preset("thesis")), space, {**{p.name: p.low for p in space}, "delay": 0.004})
    assert out["loop"]["computation_delay_s"] == 0.004


def test_a_base_config_is_relative_to_the_spec_file_or_to_the_command_line(tmp_path):
    (tmp_path / "specs").mkdir()
    path = tmp_path / "specs" / "t.yaml"
    path.write_text("base: {config: base.yaml, set: {loop.controller: cascade}}\n")
    assert load_tuning_spec(path).base.config == str(tmp_path / "specs" / "base.yaml")
    given = load_tuning_spec(path, {"base.config": "runs/best.yaml"}).base  # --config: from the working folder
    assert given.config == "runs/best.yaml" and given.overrides == {"loop.controller": "cascade"}


def test_objective_defaults_follow_the_controller():
    assert parse_tuning_spec({"controller": "attitude"}).objective.model_dump(include={"kind", "scenario", "duration_s"}) == {
        "kind": "eq7.6", "scenario": "stabilization", "duration_s": 10.0}  # fmt: skip
    position = parse_tuning_spec({"controller": "position"}).objective
    assert (position.kind, position.scenario, position.duration_s) == ("eq7.12", "worst-case", 25.0)
    reach = parse_tuning_spec({"controller": "pose", "objective": {"kind": "reach"}}).objective
    assert (reach.scenario, reach.geometry, reach.disturbance, reach.constraint) == (
        "worst-case",
        "spar",
        [10.0],
        "none",
    )


def test_expected_improvement_is_eq_7_2():
    mu, sd, best = np.array([1.0, 0.5, 2.0, 1.0]), np.array([0.5, 0.2, 1.0, 0.0]), 0.8
    z = (best - mu[:3]) / sd[:3]
    expected = (best - mu[:3]) * norm.cdf(z) + sd[:3] * norm.pdf(z)
    np.testing.assert_allclose(expected_improvement(mu, sd, best), [*expected, 0.0])
    assert expected_improvement(np.array([0.0]), np.array([1.0]), 0.0)[0] == pytest.approx(norm.pdf(0))


def _quadratic(trial):
    x = trial.suggest_float("x", 1.0, 1e4, log=True)
    y = trial.suggest_float("y", 0.0, 1.0)
    n = trial.suggest_int("n", 2, 9)
    return (math.log10(x) - 2.5) ** 2 + (y - 0.3) ** 2 + 0.05 * (n - 6) ** 2


@pytest.mark.parametrize("ard", [True, False])
def test_the_direct_posterior_is_sklearns_without_the_noise(ard):
    rng = np.random.default_rng(7)
    X = rng.random((12, 3))
    gp = SEProcess(X, np.sin(3 * X.sum(axis=1)) + rng.normal(0, 0.1, 12), ard=ard)
    cands = rng.random((40, 3))
    for model in (gp, gp.widened(12.0)):
        mu, sd = model.predict(cands)
        mu_sk, sd_sk = model.gp.predict(cands, return_std=True)
        assert np.allclose(mu, mu_sk, atol=1e-12)
        assert np.allclose(sd, np.sqrt(np.maximum(sd_sk**2 - model.noise_sd**2, 0.0)), atol=1e-12)
        assert sd.min() >= 0 and np.all(sd <= np.sqrt(model._signal) * model._y_std + 1e-12)


def test_eiplus_finds_the_minimum_and_is_reproducible():
    def study(sampler):
        s = optuna.create_study(sampler=sampler)
        s.optimize(_quadratic, n_trials=20)
        return s

    seeds = (3, 4, 5)
    runs = [study(EIPlusSampler(seed, n_startup_trials=5)) for seed in seeds]
    again = study(EIPlusSampler(3, n_startup_trials=5))
    assert [t.params for t in again.trials] == [t.params for t in runs[0].trials]
    assert [t.params for t in runs[0].trials] != [t.params for t in runs[1].trials]
    # _quadratic's minimum is 0 (x = 10^2.5, y = 0.3, n = 6). Within 0.01 of it takes n = 6 (1 in 8) and a disc of
    # radius 0.1 in the (log10 x, y) box of area 4: 20 uniform draws land there with a probability of 2 %
    chance = 1 - (1 - math.pi * 0.1**2 / 4 / 8) ** 20
    assert 0.015 < chance < 0.025
    assert sum(r.best_value < 0.01 for r in runs) >= 2  # 2 of 3 by chance: 3 chance^2 = 0.1 %
    assert all(study(optuna.samplers.RandomSampler(seed)).best_value > 0.01 for seed in seeds)  # random: as chance says
    assert "eiplus" in runs[0].trials[-1].user_attrs and runs[0].trials[0].user_attrs == {}


def test_thesis_training_draws_are_eq_7_4_and_7_5():
    study = optuna.create_study(sampler=ThesisRandomSampler(1))
    ts, qp = [], []
    for _ in range(400):
        t = study.ask()
        ts.append(t.suggest_int("T_s", 8, 16))
        qp.append(t.suggest_float("Q_p", 1e3, 1e5, log=True))
        study.tell(t, 0.0)
    counts = np.bincount(ts, minlength=17)[8:]
    assert set(ts) == set(range(8, 17)) and counts[0] < 0.75 * counts[4] and counts[-1] < 0.75 * counts[4]  # round()
    assert 1e3 <= min(qp) and max(qp) <= 1e5 and abs(np.median(np.log10(qp)) - 4.0) < 0.2


def test_eq_7_6_and_7_12_from_a_flight():
    cfg = preset("matched")
    f = fly(cfg, "worst-case", disturbance=10, duration_s=2.0, seed=1)
    att = flight_value(f, spec_of().objective)
    q_only = float(np.sum((f.result.x[:, STATE.slice("q")] - np.array([1.0, 0, 0, 0])) ** 2))
    assert att > q_only > 0 and att - q_only < 0.01 * len(f.result.t)  # the torque term: |tau| < 0.1 N m
    pos = parse_tuning_spec({"controller": "position", "objective": {"duration_s": 2.0}}).objective
    e = f.result.x[:, STATE.slice("p")] - f.result.extra["ref_p"]
    assert flight_value(f, pos) == pytest.approx(np.sum(5 * e[:, 0] ** 2 + e[:, 1] ** 2 + 5 * e[:, 2] ** 2))
    assert flight_value(f, parse_tuning_spec({"objective": {"kind": "reach"}}).objective) == -f.metrics["distance_m"]
    peak = parse_tuning_spec({"objective": {"kind": "peak", "disturbance": [30, 10],
                                            "targets": [[0.05, 0.1], [0.025, 0.05]]}}).objective  # fmt: skip
    m = f.metrics  # flown with x10: the second pair applies
    assert flight_value(f, peak) == max(m["peak_pos_error_m"] / 0.025, m["peak_q_error"] / 0.05)
    with pytest.raises(ValueError, match="targets: give one .position, quaternion. pair per disturbance"):
        parse_tuning_spec({"objective": {"kind": "peak", "disturbance": [10, 30], "targets": [[0.05, 0.1]]}})


def test_a_trial_that_collides_is_infeasible_and_one_that_cannot_fly_fails():
    spec = spec_of()
    bad = to_dict(preset("thesis"))
    bad["attitude_mpc"]["Nc"] = 50  # Nc > Np
    out = evaluate(Task(0, bad, spec.objective.model_dump()))
    assert (
        out["error"].startswith("InputError: trial 0: attitude_mpc: Nc = 50 must not exceed Np") and not out["feasible"]
    )
    crash = to_dict(preset("thesis"))
    crash["truth"]["mass_kg"] = 4.0  # far heavier than the rotors can lift: it falls to the floor
    objective = {**spec.objective.model_dump(), "duration_s": 3.0, "kind": "eq7.12", "scenario": "worst-case"}
    out = evaluate(Task(1, crash, objective))
    assert out["flights"][0]["end_reason"] != "completed" and not out["feasible"] and math.isfinite(out["value"])
    assert evaluate(Task(2, crash, {**objective, "constraint": "none"}))["feasible"]  # reach: the wall is the measure
    tilted = evaluate(Task(3, to_dict(preset("matched")), {**spec.objective.model_dump(), "max_q_error": 1e-3}))
    assert tilted["flights"][0]["end_reason"] == "completed" and not tilted["feasible"]


def _fake(task: Task) -> dict:
    """A cheap stand-in for the flights: a smooth function of the trial's attitude weights, the same for
    each of its flights, which 'collide' when R_d >= 9e4."""
    a = task.config["attitude_mpc"]
    value = (math.log10(a["Q_q"]) - 4.2) ** 2 + (math.log10(a["R"]) - 3.5) ** 2 + 0.1 * math.log10(a["Q_w"])
    flown = "completed" if a["R_d"] < 9e4 else "collision"
    flights = [{"seed": s, "disturbance": d, "value": value, "end_reason": flown, "peak_q_error": 0.0}
               for s, d in task.flights()]  # fmt: skip
    return {"value": value, "feasible": a["R_d"] < 9e4, "flights": flights, "error": None, "wall_s": 0.0}


def test_study_keeps_its_budget_and_resume_flies_only_what_is_missing(tmp_path):
    spec = spec_of(trials=8)
    storage = f"sqlite:///{tmp_path / 's.db'}"
    study = open_study(spec, storage, resume=False, sampler=EIPlusSampler(0, 3))
    run_study(spec, study, 5, evaluate_fn=_fake)
    first = [(t.number, t.params, t.value) for t in study.trials]
    matched = preset("matched").attitude_mpc  # the first trial flies the base as it is
    assert study.trials[0].user_attrs["base"] and study.trials[0].params == pytest.approx(
        {"Q_q": matched.Q_q, "Q_w": matched.Q_w, "R": matched.R, "R_d": matched.R_d})  # fmt: skip
    assert len({tuple(sorted(t.params.items())) for t in study.trials}) == 5  # no point flown twice
    with pytest.raises(ValueError, match="already exists .* with 5 trials; pass --resume"):
        open_study(spec, storage, resume=False, sampler=EIPlusSampler(0, 3))
    with pytest.raises(ValueError, match="resume: study 't' was started with another spec"):
        open_study(spec_of(trials=8, seed=1), storage, resume=True, sampler=EIPlusSampler(0, 3))
    again = open_study(spec_of(trials=12), storage, resume=True, sampler=EIPlusSampler(0, 3))  # a larger budget
    run = run_study(spec, again, 8, evaluate_fn=_fake)
    assert run.executed == 3 and len(again.trials) == 8
    assert [(t.number, t.params, t.value) for t in again.trials[:5]] == first


def test_surrogate_finds_the_gp_minimum_without_flying(tmp_path):
    spec = spec_of(mode="surrogate", training=40, outlier_threshold=3.0)
    study = open_study(spec, f"sqlite:///{tmp_path / 's.db'}", resume=False, sampler=ThesisRandomSampler(0))
    calls = []
    run_study(spec, study, 40, evaluate_fn=lambda task: calls.append(1) or _fake(task))
    sur = fit_and_optimise(spec, study, space_for("attitude", WEIGHTS_ONLY))
    assert len(calls) == 40  # the BO steps on the GP fly nothing
    values = {t.number: t.value for t in study.trials}
    infeasible = {t.number for t in study.trials if not t.user_attrs["feasible"]}
    assert set(sur.dropped) == infeasible | {n for n, v in values.items() if v > 3.0} and sur.dropped
    assert abs(math.log10(sur.params["Q_q"]) - 4.2) < 0.4 and abs(math.log10(sur.params["R"]) - 3.5) < 0.4
    assert len(sur.history) == spec.iterations and sur.predicted <= min(sur.history) + 1e-12


def test_tune_writes_a_best_config_every_command_takes(tmp_path, cli):
    info = tune(spec_of(trials=4, startup_trials=2), tmp_path, validate_seeds=[5])
    cfg = load_config(tmp_path / "best.yaml")
    best = info["best"]["params"]
    assert cfg.attitude_mpc.Q_q == pytest.approx(best["Q_q"]) and cfg.attitude_mpc.R == pytest.approx(best["R"])
    assert info["complete"] == 4 and info["validation"]["seeds"] == [5] and info["validation"]["feasible"]
    assert info["compiled"][1:] == [0, 0, 0]  # new weights compile nothing (the first may fill the cache)
    code, out, err = cli("fly", "stabilization", "--config", str(tmp_path / "best.yaml"), "--duration", "0.5", "--json")
    assert code == 0, err
    assert json.loads(out)["end_reason"] == "completed"


def _spec_file(tmp_path: Path, trials: int, duration: float = 0.5, **extra) -> Path:
    path = tmp_path / "tune.yaml"
    lines = {"name": "k", "controller": "attitude", "base": {"preset": "matched"}, "trials": trials,
             "startup_trials": 2, "parameters": WEIGHTS_ONLY, "objective": {**SHORT, "duration_s": duration}, **extra}  # fmt: skip
    path.write_text(json.dumps(lines))  # JSON is YAML
    return path


def test_cli_json_report_and_plots(tmp_path, cli):
    path = _spec_file(tmp_path, 3)
    code, out, err = cli("tune", "attitude", "--spec", str(path), "--out", str(tmp_path / "o"), "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["complete"] == 3 and s["executed"] == 3 and s["best"]["value"] > 0 and s["trials_per_minute"] > 0
    for name in ("best.yaml", "study.sqlite3", "report.html", "summary.md", "convergence.png", "convergence.html",
                 "parallel.png", "importance.png", "plotly.min.js"):  # fmt: skip
        assert (tmp_path / "o" / name).is_file(), name
    code, out, err = cli("tune", "attitude", "--spec", str(path), "--out", str(tmp_path / "o"), "--json")
    assert code == 2 and "pass --resume" in err and err.count("\n") == 1


def test_compare_samplers_same_budget(tmp_path, cli):
    path = _spec_file(tmp_path, 3)
    code, out, err = cli("tune", "attitude", "--spec", str(path), "--out", str(tmp_path / "c"), "--compare",
                         "eiplus,random", "--repeats", "2", "--json")  # fmt: skip
    assert code == 0, err
    s = json.loads(out)
    assert set(s["curves"]) == {"eiplus", "random"} and all(
        len(c) == 2 and len(c[0]) == 3 for c in s["curves"].values()
    )
    assert all(c[0][0] >= c[0][-1] for c in s["curves"].values())  # best so far never rises
    assert (tmp_path / "c" / "compare.png").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [(["--sampler", "gp"], "--sampler: sampler gp (optuna's GPSampler) needs torch"),
     (["--scheduler", "tcp://127.0.0.1:9"], "--scheduler: cannot connect to tcp://127.0.0.1:9"),
     (["--storage", "sqlite:////proc/nope/s.db"], "--storage: cannot open sqlite:////proc/nope/s.db"),
     (["--seeds", "a,b"], "--seeds: expected seeds such as 0,1,2"),
     (["--compare", "eiplus,nope"], "--compare: unknown sampler 'nope'")],
)  # fmt: skip
def test_bad_options_are_one_line(tmp_path, cli, args, message):
    pytest.importorskip("optuna")
    if args[0] == "--sampler":
        try:
            import torch  # noqa: F401

            pytest.skip("torch is installed: the gp sampler works")
        except ImportError:
            pass
    code, out, err = cli(
        "tune", "attitude", "--spec", str(_spec_file(tmp_path, 2)), "--out", str(tmp_path / "o"), *args
    )
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_bad_spec_is_one_line(tmp_path, cli):
    path = tmp_path / "bad.yaml"
    path.write_text("controller: attitude\nparameters: {Q_zz: {low: 1, high: 2}}\n")
    code, _, err = cli("tune", "attitude", "--spec", str(path), "--out", str(tmp_path / "o"))
    assert code == 2 and "parameters.Q_zz: unknown parameter" in err and err.count("\n") == 1
    path.write_text("controller: attitude\nparameters: {Q_q: {low: 1.0e+5, high: 1.0e+3}}\n")
    code, _, err = cli("tune", "attitude", "--spec", str(path), "--out", str(tmp_path / "o"))
    assert code == 2 and "parameters.Q_q: empty span [100000, 1000]" in err and err.count("\n") == 1
    path.write_text("controller: attitude\nparameters: {c: {path: loop.controller, low: 0, high: 1}}\n")
    code, _, err = cli("tune", "attitude", "--spec", str(path), "--out", str(tmp_path / "o"))
    assert code == 2 and "parameters.c: loop.controller is not a numeric config field" in err
    assert not (tmp_path / "o" / "study.sqlite3").exists()  # refused before any storage is made
    path.write_text("controller: attitude\ntrails: 3\n")
    code, _, err = cli("tune", "attitude", "--spec", str(path), "--out", str(tmp_path / "o"))
    assert code == 2 and f"{path}: trails: unknown key" in err


def _trials(db: Path) -> list[tuple[int, str]]:
    try:
        with closing(sqlite3.connect(db, timeout=30)) as conn:
            return list(conn.execute("SELECT number, state FROM trials ORDER BY number"))
    except sqlite3.OperationalError:  # not there yet
        return []


def _values(db: Path) -> dict[int, tuple]:
    with closing(sqlite3.connect(db, timeout=30)) as conn:
        rows = conn.execute("SELECT t.number, v.value FROM trials t JOIN trial_values v ON t.trial_id = v.trial_id")
        return {n: v for n, v in rows}


def test_kill_9_mid_trial_then_resume_loses_nothing(tmp_path, cli):
    path = _spec_file(tmp_path, 8, duration=2.0)
    folder, db = tmp_path / "k", tmp_path / "k" / "study.sqlite3"
    cmd = [sys.executable, "-m", "octospar", "tune", "attitude", "--spec", str(path), "--out", str(folder), "--json"]
    with open(tmp_path / "log", "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=log, start_new_session=True)
        deadline = time.monotonic() + 120
        while sum(s == "COMPLETE" for _, s in _trials(db)) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    before = _values(db)
    states = dict(_trials(db))
    assert 2 <= len(before) < 8, (tmp_path / "log").read_text()
    code, out, err = cli("tune", "attitude", "--spec", str(path), "--out", str(folder), "--resume", "--json")
    assert code == 0, err
    s = json.loads(out)
    after = _values(db)
    assert {n: after[n] for n in before} == before  # every finished trial kept, unchanged
    assert (
        s["complete"] == 8
        and s["executed"] == 8 - len(before)
        and s["interrupted"] == list(states.values()).count("RUNNING")
    )
    study = optuna.load_study(study_name="k", storage=f"sqlite:///{db}")
    requeued = [t for t in study.trials if "requeued_from" in t.user_attrs]
    for t in requeued:  # an interrupted trial is flown again with its own parameters, and gives its own value
        old = study.trials[t.user_attrs["requeued_from"]]
        assert old.user_attrs["interrupted"] and old.params == t.params and t.state.name == "COMPLETE"
    flying = [t for t in study.trials if t.user_attrs.get("interrupted") and t.params]  # not those killed in ask()
    assert len(requeued) == len(flying) <= s["interrupted"] <= 1


def _die_on_trial_1(task: Task) -> dict:
    if task.number == 1 and task.flights() == [(1, 10.0)]:  # the middle one of its three flights
        os._exit(1)
    return _fake(task)


def test_dask_workers_and_a_worker_that_dies(tmp_path):
    import cloudpickle
    import dask

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers cannot import this test module
    spec = spec_of(trials=4, objective={**SHORT, "seeds": [0, 1, 2]})  # each trial: three tasks, one per flight
    study = open_study(spec, f"sqlite:///{tmp_path / 's.db'}", resume=False, sampler=EIPlusSampler(0, 2))
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        run = run_study(spec, study, 4, workers=2, evaluate_fn=_die_on_trial_1)
    assert run.executed == 4 and len(study.trials) == 4
    died = study.trials[1]
    assert died.state.name == "FAIL" and died.user_attrs["error"] == "worker died"
    assert [f["seed"] for f in died.user_attrs["flights"]] == [0]  # what flew before the part that died
    for t in (t for t in study.trials if t.number != 1):  # merged from three parts: the fake's own value
        assert t.state.name == "COMPLETE" and [f["seed"] for f in t.user_attrs["flights"]] == [0, 1, 2]
        assert t.value == pytest.approx(
            _fake(Task(t.number, apply(run.base, run.space, t.params), {}, ((0, 10.0),)))["value"]
        )


def test_a_trial_flown_again_gives_the_same_value():
    spec = spec_of()
    config = apply(
        to_dict(preset("matched")), space_for("attitude", WEIGHTS_ONLY), {"Q_q": 2e4, "Q_w": 30.0, "R": 2e3, "R_d": 5e4}
    )
    task = Task(0, config, {**spec.objective.model_dump(), "seeds": [0, 3]})
    first, again = evaluate(task), evaluate(Task(7, config, task.objective))
    assert first["value"] == again["value"] and [f["value"] for f in first["flights"]] == [
        f["value"] for f in again["flights"]
    ]
    assert first["flights"][0]["value"] != first["flights"][1]["value"]  # the seeds are the flights' own
    parts = task.parts()  # what Dask workers fly: one flight each, merged in order
    assert [p.flights() for p in parts] == [[(0, 10.0)], [(3, 10.0)]]
    merged = merge(task, [evaluate(p) for p in reversed(parts)][::-1])  # flown in another order
    timeless = lambda r: [{k: v for k, v in f.items() if k != "wall_time_s"} for f in r["flights"]]  # noqa: E731
    assert (merged["value"], merged["feasible"], merged["error"]) == (first["value"], first["feasible"], None)
    assert timeless(merged) == timeless(first)


def test_merge_stops_at_the_first_part_that_failed():
    spec = spec_of(objective={**SHORT, "seeds": [0, 1, 2]})
    task = Task(0, to_dict(preset("matched")), spec.objective.model_dump())
    ok = {"flights": [{"value": 1.0, "end_reason": "completed", "peak_q_error": 0.01}], "error": None, "wall_s": 1.0}
    failed = {"flights": [], "error": "RuntimeError: boom", "wall_s": 0.5}
    out = merge(task, [ok, failed, ok])
    assert math.isnan(out["value"]) and not out["feasible"] and out["error"] == "RuntimeError: boom"
    assert len(out["flights"]) == 1 and out["wall_s"] == 1.5
    both = merge(task, [ok, {**ok, "flights": [{**ok["flights"][0], "value": 3.0}]}])
    assert both["value"] == 2.0 and both["feasible"] and both["wall_s"] == 2.0

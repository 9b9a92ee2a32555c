"""``octospar campaign``: spec expansion, statistics, durable results (kill -9, resume), failures, JSON."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from contextlib import closing
from pathlib import Path

import pytest
import yaml

from octospar.report.campaign import write_campaign_report
from octospar.studies.campaign import expand, parse_spec, run_campaign, runner, summarize, wilson
from octospar.studies.campaign.runs import run_key
from octospar.studies.campaign.stats import Outcome, survival

SHORT = {"scenario": "stabilization", "duration_s": 0.5}


def spec_of(**fields):
    return parse_spec({"name": "t", "base": {"preset": "thesis"}, "flight": SHORT, **fields})


def write_spec(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return path


def rows(db: Path) -> list[str]:
    try:
        with closing(sqlite3.connect(db, timeout=30)) as conn:
            return [k for (k,) in conn.execute("SELECT key FROM results")]
    except sqlite3.OperationalError:  # not there yet
        return []


@pytest.mark.parametrize(
    ("k", "n", "expected"),
    [(8, 10, (0.490, 0.943)), (0, 5, (0.0, 0.434)), (5, 5, (0.566, 1.0)), (50, 100, (0.404, 0.596)), (0, 0, (0, 1))],
)
def test_wilson_interval(k, n, expected):
    assert wilson(k, n) == pytest.approx(expected, abs=5e-4)


def test_grid_times_samples_reproducible_draws_stable_keys(tmp_path):
    axes = {"disturbance": [0, 10, 30], "seed": [0, 1], "truth.mass_kg": {"uniform": [0.8, 0.9]},
            "truth.rotor_gain": {"normal": [1.0, 0.02], "size": 8}, "sensors.rate_hz": {"choice": [100, 200]}}  # fmt: skip
    runs = expand(spec_of(axes=axes, samples=4, seed=7))
    assert len(runs) == 3 * 2 * 4 and len({r.key for r in runs}) == 24
    assert [r.cell for r in runs[::8]] == [{"disturbance": 0}, {"disturbance": 10}, {"disturbance": 30}]
    assert runs[0].config["truth"]["mass_kg"] == runs[0].draws["truth.mass_kg"]
    assert len(runs[0].draws["truth.rotor_gain"]) == 8 and runs[0].config["sensors"]["rate_hz"] in (100, 200)
    again = expand(spec_of(axes=axes, samples=4, seed=7))
    assert [(r.key, r.draws) for r in again] == [(r.key, r.draws) for r in runs]
    other = expand(spec_of(axes=axes, samples=4, seed=8))
    assert [r.draws["truth.mass_kg"] for r in other] != [r.draws["truth.mass_kg"] for r in runs]
    assert runs[0].key == run_key(runs[0].config, runs[0].flight, runs[0].seed)
    # editing the spec (one more grid value, more samples) keeps the runs already there, keys and all
    more = expand(spec_of(axes={**axes, "disturbance": [0, 10, 30, 5]}, samples=6, seed=7))
    assert {r.key for r in runs} < {r.key for r in more} and len(more) == 4 * 2 * 6


def test_seeds_without_a_seed_axis_and_a_base_config_file(tmp_path):
    (tmp_path / "base.yaml").write_text("preset: matched\nsensors: {rate_hz: 200}\n")
    spec = parse_spec({"name": "b", "base": {"config": "base.yaml", "set": {"truth.mass_kg": 0.9}}, "samples": 3})
    runs = expand(spec, tmp_path)
    assert len(runs) == 3 and len({r.seed for r in runs}) == 3
    assert runs[0].config["sensors"]["rate_hz"] == 200 and runs[0].config["truth"]["mass_kg"] == 0.9
    assert [r.seed for r in expand(spec, tmp_path)] == [r.seed for r in runs]


def test_survival_against_depth():
    outs = [Outcome("a", {}, False, None, {"distance_m": 1.0, "end_reason": "collision"}),
            Outcome("b", {}, True, None, {"distance_m": 2.0, "end_reason": "completed"}),
            Outcome("c", {}, False, None, {"distance_m": 3.0, "end_reason": "collision"}),
            Outcome("d", {}, True, None, {"distance_m": 4.0, "end_reason": "completed"}),
            Outcome("e", {}, False, "RuntimeError: boom", {})]  # fmt: skip
    s = survival(outs)
    assert s["depth_m"] == [0.0, 1.0, 3.0] and s["fraction"] == pytest.approx([1.0, 0.75, 0.375])


def test_report_of_a_campaign_with_faults_and_collisions(tmp_path):
    runs = expand(spec_of(axes={"seed": [0, 1, 2, 3]}, base={"preset": "thesis", "set": {"faults.rotor": 3}},
                          outcome="named"))  # fmt: skip
    # (end, reach, named rotor, detected at): the fault is at 5 s
    ends = [("completed", 0.4, 3, 6.2), ("collision", 0.1, None, None), ("completed", 0.5, 3, 5.9),
            ("divergence", 0.3, 3, 6.1)]  # fmt: skip
    results = {r.key: {"success": end == "completed", "error": None, "metrics": {"end_reason": end, "distance_m": d,
                       "fault_detected_rotor": k, "fault_detected_at_s": t}} for r, (end, d, k, t) in zip(runs, ends)}  # fmt: skip
    s = summarize(runs, results, ["distance_m"])
    assert s["failure_modes"] == {"collision": 1, "divergence": 1}
    assert s["fault_detection_time_s"] == pytest.approx([1.2, 0.9, 1.1])
    assert s["survival"]["fraction"] == pytest.approx([1.0, 0.75, 0.5]) and s["cells"][0]["medians"] == {
        "distance_m": pytest.approx(0.35)
    }
    assert s["false_alarms"] == 0 and s["false_alarm_ci95"] == pytest.approx(wilson(0, 4))
    write_campaign_report(tmp_path, "t", s)
    for name in ("summary.md", "report.html", "success_rate.png", "reach.png", "survival.png", "detection_time.png"):
        assert (tmp_path / name).is_file(), name
    text = (tmp_path / "summary.md").read_text()
    assert (
        "| collision | 1 |" in text and "false alarm" in text and "named, at or after the fault, in **3** of 4" in text
    )


def test_success_needs_the_failed_rotor_named_and_an_early_detection_is_a_false_alarm():
    """A wrong name, no name and a detection before the fault are failures under ``named``; under ``completed``
    only the flight counts, and the false alarm is counted either way (never as a negative time)."""
    base = {"preset": "thesis", "set": {"faults.rotor": 2, "faults.time_s": 5.0}}
    named = [("completed", 2, 5.04), ("completed", 7, 5.05), ("completed", None, None), ("completed", 2, 4.5),
             ("collision", 2, 5.03)]  # fmt: skip

    def summary(outcome):
        runs = expand(spec_of(axes={"seed": [0, 1, 2, 3, 4]}, base=base, outcome=outcome))
        results = {r.key: {"success": True, "error": None, "metrics": {"end_reason": e, "distance_m": 0.0,
                           "fault_detected_rotor": k, "fault_detected_at_s": t}} for r, (e, k, t) in zip(runs, named)}  # fmt: skip
        return summarize(runs, results, [])

    s = summary("named")
    assert s["successes"] == 1 and s["success_rate"] == pytest.approx(0.2)
    assert s["failure_modes"] == {"wrong rotor named": 1, "fault not detected": 1, "false alarm": 1, "collision": 1}
    assert s["false_alarms"] == 1 and s["false_alarm_rate"] == pytest.approx(0.2)
    assert s["false_alarm_ci95"] == pytest.approx(wilson(1, 5))
    assert min(s["fault_detection_time_s"]) > 0 and len(s["fault_detection_time_s"]) == 3
    assert (s["rotor_named"], s["fault_runs"]) == (2, 5)  # the right rotor after the fault: runs 1 and 5
    loose = summary("completed")
    assert loose["successes"] == 4 and loose["failure_modes"] == {"collision": 1} and loose["false_alarms"] == 1


def test_a_fault_free_detection_is_a_false_alarm_and_a_fault_spec_must_say_what_it_tests(tmp_path, cli):
    runs = expand(spec_of(axes={"seed": [0, 1, 2]}))
    found = [(None, None), (4, 12.0), (None, None)]
    results = {r.key: {"success": True, "error": None, "metrics": {"end_reason": "completed", "distance_m": 0.0,
                       "fault_detected_rotor": k, "fault_detected_at_s": t}} for r, (k, t) in zip(runs, found)}  # fmt: skip
    s = summarize(runs, results, [])
    assert s["successes"] == 3 and s["false_alarms"] == 1 and s["cells"][0]["false_alarm_rate"] == pytest.approx(1 / 3)
    assert s["fault_detection_time_s"] == [] and s["fault_runs"] == 0
    path = write_spec(tmp_path, "name: f\nbase: {preset: thesis}\naxes: {faults.rotor: [1, 2]}\n")
    code, _, err = cli("campaign", str(path), "--out", str(tmp_path / "c"), "--workers", "0")
    assert code == 2 and err.count("\n") == 1 and "outcome: the runs inject a rotor fault" in err, err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("axes: {truth.mass_typo: [0.9]}", "axes.truth.mass_typo: truth.mass_typo: unknown key"),
        ("axes: {nosuch.path: [1]}", "axes.nosuch.path: nosuch: unknown key"),
        ("axes: {truth.mass_kg: []}", "axes.truth.mass_kg: empty grid"),
        ("axes: {sensors.rate_hz: [-1]}", "axes.sensors.rate_hz: sensors.rate_hz: Input should be greater than 0"),
        ("axes: {faults.rotor: [1, 9]}", "axes.faults.rotor: faults.rotor is 9 but the vehicle has 8 rotors"),
        ("axes: {truth.mass_kg: {uniform: [1, 0.5]}}", "axes.truth.mass_kg: uniform: lo must not exceed hi"),
        ("axes: {truth.mass_kg: {gauss: [1, 0.5]}}", "axes.truth.mass_kg: gauss: Extra inputs"),
        ("axes: {scenario: [hover]}", "axes.scenario: unknown scenario 'hover'"),
        ("base: {config: missing.yaml}", "missing.yaml: cannot read base config"),
        ("base: {set: {truth.mass_kg: -1}}", "base.set.truth.mass_kg: truth.mass_kg"),
        ("sample: 3", "sample: unknown key"),
        ("flight: {duration_s: 0}", "flight.duration_s: Input should be greater than 0"),
        ("axes: {disturbance: [1]\n  seed: [0]", "line 4"),
    ],
)
def test_bad_spec_is_one_line(tmp_path, cli, text, message):
    path = write_spec(tmp_path, f"name: bad\nbase: {{preset: thesis}}\n{text}\n")
    code, out, err = cli("campaign", str(path), "--out", str(tmp_path / "c"), "--workers", "0")
    assert code == 2 and err.count("\n") == 1 and message in err, err


def test_missing_spec_and_unreachable_scheduler(tmp_path, cli):
    code, _, err = cli("campaign", str(tmp_path / "none.yaml"))
    assert code == 2 and "cannot read campaign spec" in err and err.count("\n") == 1
    path = write_spec(tmp_path, "name: s\nbase: {preset: thesis}\nflight: {duration_s: 0.2}\n")
    t0 = time.perf_counter()
    code, _, err = cli("campaign", str(path), "--out", str(tmp_path / "c"), "--scheduler", "tcp://127.0.0.1:9")
    assert code == 2 and err.startswith("error: --scheduler: cannot connect") and err.count("\n") == 1, err
    assert time.perf_counter() - t0 < 30


def test_failing_runs_are_recorded_then_reused(tmp_path, cli, monkeypatch):
    real = runner.fly

    def fly(config, scenario, **kw):
        if kw["seed"] == 1:
            raise RuntimeError("boom\nsecond line")
        return real(config, scenario, **kw)

    monkeypatch.setattr(runner, "fly", fly)
    path = write_spec(tmp_path, "name: f\nbase: {preset: thesis}\nflight: {duration_s: 1.2}\naxes: {seed: [0, 1, 2]}\n"
                                "metrics: [peak_pos_error_m, no_such_metric]\n")  # fmt: skip
    args = ("campaign", str(path), "--out", str(tmp_path / "c"), "--workers", "0", "--json")
    code, out, err = cli(*args, "--max-runs", "2")
    first = json.loads(out)
    assert code == 0 and first["executed"] == 2 and first["pending"] == 1 and first["failed"] == 1, err
    assert first["failure_modes"] == {"RuntimeError: boom second line": 1}
    code, out, _ = cli(*args)
    done = json.loads(out)
    assert done["skipped"] == 2 and done["executed"] == 1 and done["finished"] == 3 and done["successes"] == 2
    cell = done["cells"][0]
    assert cell["medians"]["no_such_metric"] is None and cell["medians"]["peak_pos_error_m"] > 0
    assert cell["ci95"] == pytest.approx(wilson(2, 3))
    for name in ("summary.md", "report.html", "spec.yaml", "success_rate.png", "survival.png", "results.sqlite"):
        assert (tmp_path / "c" / name).is_file(), name


def _die_on_seed_1(run, db, metrics):
    if run.seed == 1:
        os._exit(1)
    return runner.execute_run(run, db, metrics)


def test_a_worker_that_dies_is_a_failed_run(tmp_path):
    import cloudpickle
    import dask

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers cannot import this test module
    runs = expand(spec_of(axes={"seed": [0, 2, 1]}))
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        result = run_campaign(runs, tmp_path, workers=1, run_fn=_die_on_seed_1)
    assert [result.results[r.key]["error"] for r in runs] == [None, None, "worker died"]
    assert summarize(runs, result.results, [])["failure_modes"] == {"worker died": 1}


def test_kill_9_then_resume(tmp_path, cli):
    path = write_spec(tmp_path, "name: k\nbase: {preset: thesis}\nflight: {scenario: stabilization, duration_s: 2}\n"
                                "axes: {seed: [0, 1, 2, 3, 4, 5, 6, 7]}\nmetrics: [peak_pos_error_m]\n")  # fmt: skip
    folder, db = tmp_path / "c", tmp_path / "c" / "results.sqlite"
    cmd = [sys.executable, "-m", "octospar", "campaign", str(path), "--out", str(folder), "--workers", "1", "--json"]
    with open(tmp_path / "log", "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=log, start_new_session=True)
        deadline = time.monotonic() + 120
        while not rows(db) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    before = rows(db)
    assert 1 <= len(before) < 8, (tmp_path / "log").read_text()
    code, out, err = cli("campaign", str(path), "--out", str(folder), "--workers", "1", "--json")
    assert code == 0, err
    s = json.loads(out)
    after = rows(db)
    assert sorted(after) == sorted({r.key for r in expand(parse_spec(yaml.safe_load(path.read_text())))})
    assert len(after) == len(set(after)) == 8 and set(before) <= set(after)
    assert s["skipped"] >= len(before) and s["skipped"] + s["executed"] == 8 and s["finished"] == s["runs"] == 8
    for key in ("runs", "finished", "failed", "skipped", "success_rate", "cells", "folder", "runs_per_minute",
                "wall_time_s"):  # fmt: skip
        assert key in s, key
    cell = s["cells"][0]
    assert {"params", "runs", "success_rate", "ci95", "reach_percentiles", "medians"} <= set(cell)
    assert set(cell["reach_percentiles"]) == {"p5", "p25", "p50", "p75", "p95"} and s["success_rate"] == 1.0

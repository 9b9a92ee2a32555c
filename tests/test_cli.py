import json
import re
import subprocess
import sys

import numpy as np
import pytest


def test_design_json_keys(cli_json):
    d = cli_json("design")["design"]
    for key in ("cam", "cam_real", "condition_number", "hover_forces_N", "candidates", "feasible", "elapsed_s"):
        assert key in d
    assert np.shape(d["cam"]) == (6, 8) and np.shape(d["cam_real"]) == (6, 8)
    assert len(d["hover_forces_N"]) == 8
    assert d["candidates"] == 390_625 and d["feasible"] == 19
    assert d["refinement"]["improved"] is True


def test_design_levels_option(cli_json):
    d = cli_json("design", "--levels", "6", "--no-refine")["design"]
    assert d["candidates"] == 6**8 and "refinement" not in d


def test_bad_levels_is_one_line(cli):
    code, out, err = cli("design", "--levels", "1")
    assert code == 2 and out == "" and err.count("\n") == 1
    # the option as typed, not the field it sets (design.levels)
    assert err == "error: --levels: Input should be greater than or equal to 2 (got 1)\n"


def test_feasibility_json(cli_json):
    rows = cli_json("feasibility")["feasibility"]
    assert len(rows) == 19
    assert set(rows[0]) == {"angle_deg", "vx", "vy", "vz", "vroll", "vpitch", "vyaw"}


def test_rotors_json(cli_json):
    r = cli_json("rotors")["rotors"]
    assert r["chosen"] == {"id": 3, "name": "HQ Prop 5045"}
    assert r["e4_mismatched_hover_rpm"] == [3, 4, 5]
    for c in r["candidates"]:
        for key in ("name", "fit_a", "fit_b", "K_F_N", "K_tau_Nm", "kappa_m", "hover_rpm", "max_force_N",
                    "max_torque_Nm"):  # fmt: skip
            assert key in c


def test_sizing_json(cli_json):
    s = cli_json("sizing")["sizing"]
    assert round(s["L_rod_eq227_m"] * 1e3, 1) == 124.5


def test_plots_are_written(tmp_path, cli):
    for cmd in ("design", "feasibility", "rotors"):
        code, _, err = cli(cmd, "--plots", str(tmp_path))
        assert code == 0, err
    names = {p.name for p in tmp_path.iterdir()}
    assert {"thrust_vectors_planes.png", "thrust_vectors_3d.png", "feasibility.png", "rotor_force_fits.png",
            "rotor_coefficients.png"} <= names  # fmt: skip


@pytest.mark.slow
def test_mission_writes_a_new_run_folder_each_time(tmp_path, cli):
    code, out, err = cli("mission", "--out", str(tmp_path), "--json", "--flight-duration", "2", "--compare", "none",
                         "--spar", "octospar")  # fmt: skip
    assert code == 0, err
    first = json.loads(out)["run_folder"]
    code, out, _ = cli("mission", "--out", str(tmp_path), "--json", "--no-flights")
    second = json.loads(out)["run_folder"]
    assert first != second
    for folder in (first, second):
        summary = (tmp_path / folder.split("/")[-1] / "summary.md").read_text()
        assert "Chosen: **3. HQ Prop 5045**" in summary
    results = json.loads((tmp_path / first.split("/")[-1] / "results.json").read_text())
    assert results["design"]["feasible"] == 19
    assert [(f["scenario"], f["disturbance"]) for f in results["flights"]] == [
        (s, d) for s in ("stabilization", "normal", "worst-case") for d in (10, 30)
    ]
    assert {f["geometry"] for f in results["flights_octospar_spar"]} == {"spar"}
    table = (tmp_path / first.split("/")[-1] / "reproduction.md").read_text()
    assert table.count("\n| ") == 2 * (6 + 1)  # two tables: header and six flights each
    assert "Preset `octospar`, geometry `spar`" in table and "depth y from the blade root" in table
    assert "flights" not in json.loads((tmp_path / second.split("/")[-1] / "results.json").read_text())
    assert len(list((tmp_path / first.split("/")[-1] / "figures").glob("*.png"))) == 5
    for folder in (first, second):  # report.html in every run folder, every link in it resolves inside the folder
        run = tmp_path / folder.split("/")[-1]
        page = (run / "report.html").read_text()
        links = re.findall(r'(?:href|src)="([^"#]+)"', page)
        assert links and all((run / link).is_file() for link in links), [k for k in links if not (run / k).is_file()]
        assert "http://" not in page and "https://" not in page
    replays = sorted((tmp_path / first.split("/")[-1]).glob("flights/*/replay.html"))
    assert len(replays) == 12 and all('src="../../plotly.min.js"' in p.read_text() for p in replays)


def test_unknown_command_and_option(cli):
    for args in (["fly-to-mars"], ["design", "--levls", "3"]):
        code, out, err = cli(*args)
        assert code == 2 and err.count("\n") == 1 and err.startswith("error: ")


def test_console_script_runs_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("rotor:\n  K_F_N: -3\n")
    proc = subprocess.run([sys.executable, "-m", "octospar", "sizing", "--config", str(bad)],
                          capture_output=True, text=True)  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip().endswith("rotor.K_F_N: Input should be greater than 0 (got -3)")
    assert "Traceback" not in proc.stderr


@pytest.mark.slow
def test_bench_quick_prints_json(cli):
    code, out, err = cli("bench", "--quick")
    assert code == 0, err
    data = json.loads(out)
    assert data["design_5_levels"]["candidates"] == 390_625
    assert data["design_7_levels"]["candidates"] == 7**8
    assert data["design_7_levels"]["peak_rss_MB"] > 0
    tuning = data["tune_speedup_2_workers"]
    assert tuning["trials"] == 4 and tuning["speedup"] > 0
    assert tuning["cpu_2_s"] > 0.5 * tuning["cpu_1_s"]  # the workers' CPU is counted, not only the study's
    pose = data["mpc_pose"]
    assert pose["free_moves"] == 40 and pose["decision_variables"] == 320 and pose["problems"] == 200
    assert pose["blocked"]["plan_cost_ratio"]["median"] > 1.0  # 4 blocked moves plan worse than 40 free ones
    assert set(data["realtime_factor"]) == {"pose", "cascade"} and data["pose_c_step"]["calls"] == 200
    assert data["campaign_pose_2_workers"]["runs_per_minute_2"] > 0


def test_bench_config_is_timed_not_only_validated(tmp_path, cli, monkeypatch):
    from octospar.studies import bench

    calls = []
    monkeypatch.setattr(bench, "in_subprocess", lambda case, *args: calls.append((case, args)) or {"case": case})
    path = tmp_path / "mine.yaml"
    path.write_text("design:\n  levels: 6\n")
    code, out, err = cli("bench", "--config", str(path), "--quick")
    assert code == 0, err
    data = json.loads(out)
    assert data["config"] == str(path.resolve()) and data["closed_loop"] == {"case": "flight"}
    assert {case for case, _ in calls} == {"design", "plant", "estimation", "flight"}
    assert all(str(path.resolve()) in args for _, args in calls)  # every case is given the file
    assert [args[0] for case, args in calls if case == "design"] == [6]  # at the file's own levels
    # and a case flies it: the file's 20 ms attitude period, not the preset's 15 ms, in 0.6 s
    from octospar.studies.bench.closed_loop import flight_case

    path.write_text("preset: thesis\nattitude_mpc:\n  sample_time_s: 0.02\n")  # the cascade (octospar flies pose)
    assert flight_case(str(path), 0.6, 0)["mpc_att"]["calls"] == 30


def test_bench_bad_config_is_one_line_and_runs_nothing(tmp_path, cli, monkeypatch):
    from octospar.studies import bench

    monkeypatch.setattr(bench, "in_subprocess", lambda *a: pytest.fail("a case ran"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("rotor:\n  K_F_N: -3\n")
    code, out, err = cli("bench", "--config", str(bad))
    assert code == 2 and out == "" and err.count("\n") == 1 and "rotor.K_F_N" in err


def test_config_show_json_round_trips(cli_json):
    from octospar.params import from_dict, preset

    data = cli_json("config", "show", "matched")
    assert from_dict(data) == preset("matched")

import numpy as np
import pytest

from octospar.errors import InputError
from octospar.params import RankingWeights
from octospar.rotors import rank, read_thrust_stand_csv, shipped_candidates

HOVER = 0.8422 * 9.8 / 2  # Eq. 2.24 [N]


@pytest.fixture(scope="module")
def candidates():
    return shipped_candidates(HOVER)


def by_id(candidates, i):
    return next(c for c in candidates if c.id == i)


def test_eq_2_26_quadratic_fit_of_hq5045(candidates):
    fit = by_id(candidates, 3).fit
    assert f"{fit.fit_a * 1e7:.3f}" == "0.182"  # 0.182e-7 N/RPM^2
    assert f"{fit.fit_b * 1e4:.3f}" == "-0.323"  # -0.323e-4 N/RPM
    assert fit.fit_r2 > 0.9997


def test_lowest_r2_is_0_9997(candidates):
    # §3.1.1: "the lowest R^2 value at 0.9997"
    assert round(min(c.fit.fit_r2 for c in candidates), 4) == 0.9997


def test_eq_3_1_to_3_3_coefficients(candidates):
    fit = by_id(candidates, 3).fit
    assert f"{fit.K_F_N:.3f}" == "10.414"
    assert f"{fit.K_tau_Nm:.4f}" == "0.1123"
    # Eq. 3.3 divides the printed coefficients: 0.1123 / 10.414 = 10.78e-3 m; the unrounded
    # fit gives 10.79e-3 m (docs/errata.md, E17).
    assert f"{round(fit.K_tau_Nm, 4) / round(fit.K_F_N, 3) * 1e3:.2f}" == "10.78"
    assert fit.kappa_m == pytest.approx(fit.K_tau_Nm / fit.K_F_N)
    assert f"{fit.kappa_m * 1e3:.2f}" == "10.79"


def test_table_2_3_max_force_and_torque(candidates):
    forces = [round(by_id(candidates, i).fit.max_force_N, 2) for i in range(1, 6)]
    torques = [round(by_id(candidates, i).fit.max_torque_Nm * 1e3, 2) for i in range(1, 6)]
    assert forces == [4.77, 4.62, 10.59, 10.55, 10.27]
    assert torques == [44.64, 43.81, 110.7, 115.12, 168.18]


def test_ranking_chooses_candidate_3(candidates):
    r = rank(candidates, RankingWeights())
    assert r.chosen == 3
    assert r.scores == {1: 17.5, 2: 13.0, 3: 7.0, 4: 10.0, 5: 12.5}


def test_weights_change_the_choice(candidates):
    torque_only = RankingWeights(motor_efficiency=0, total_efficiency=0, max_force=0, max_torque=1)
    assert rank(candidates, torque_only).chosen == 5


def test_candidates_short_of_hover_force_are_excluded(candidates):
    heavy = shipped_candidates(4.7)
    r = rank(heavy, RankingWeights())
    assert r.excluded == (2,)  # 4.62 N max < 4.7 N
    assert r.chosen == 3


def test_e4_hover_rpm_check(candidates):
    hq = by_id(candidates, 3).fit
    assert hq.hover_rpm == pytest.approx(15_970, abs=30)  # SPEC E4: about 15,970, not 13,639
    assert hq.fit_a * hq.hover_rpm**2 + hq.fit_b * hq.hover_rpm == pytest.approx(HOVER)
    matches = {c.id: c.printed_hover_rpm_matches for c in candidates}
    assert matches == {1: True, 2: True, 3: False, 4: False, 5: False}


LOG_HEADER = (
    "Time (s),ESC signal (µs),Torque (N·m),Thrust (gf),Voltage (V),Current (A),"
    "Motor Electrical Speed (RPM),Motor Optical Speed (RPM),Electrical Power (W),Motor Efficiency (%),\n"
)


def write(tmp_path, text, name="log.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_import_tyto_log_converts_and_sorts(tmp_path):
    rows = [
        "2.0,1500,-0.030,300,16.0,5.0,20000,0,80,70,",
        "0.0,1000,0.0,0,16.0,0.1,0,0,0,,",
        "1.0,1300,-0.010,100,16.0,2.0,0,11000,30,60,",  # electrical reads 0: optical is used
    ]
    path = write(tmp_path, LOG_HEADER + "\n".join(rows) + "\n")
    data = read_thrust_stand_csv(path)
    np.testing.assert_array_equal(data.rpm, [0, 11000, 20000])
    np.testing.assert_allclose(data.thrust_N, [0, 0.1 * 9.80665, 0.3 * 9.80665])
    np.testing.assert_allclose(data.torque_Nm, [0, 0.010, 0.030])
    np.testing.assert_array_equal(data.motor_efficiency_pct[1:], [60, 70])


@pytest.mark.parametrize(
    ("header", "unit_scale"),
    [("Thrust (kgf)", 9.80665), ("Thrust (N)", 1.0), ("Thrust (gf)", 9.80665e-3)],
)
def test_thrust_units(tmp_path, header, unit_scale):
    text = f"Motor Electrical Speed (RPM),{header},Torque (N·m)\n10000,2,0.01\n20000,8,0.04\n"
    data = read_thrust_stand_csv(write(tmp_path, text))
    np.testing.assert_allclose(data.thrust_N, [2 * unit_scale, 8 * unit_scale])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("Motor Electrical Speed (RPM),Torque (N·m)\n100,0.1\n", "missing column 'Thrust"),
        ("Thrust (N),Torque (N·m)\n1,0.1\n", "missing column 'Motor Electrical Speed (RPM)'"),
        ("Motor Electrical Speed (RPM),Thrust (N),Torque (N·m)\n100,abc,0.1\n",
         "line 2, column 'Thrust (N)': not a number ('abc')"),
        ("Motor Electrical Speed (RPM),Thrust (N),Torque (N·m)\n100,1,0.1\n-5,1,0.1\n",
         "line 3, column 'Motor Electrical Speed (RPM)': negative speed (-5 RPM)"),
        ("Motor Electrical Speed (RPM),Thrust (N),Torque (N·m)\n100,,0.1\n", "line 2, column 'Thrust (N)': empty"),
    ],
)  # fmt: skip
def test_bad_logs_name_the_problem(tmp_path, text, message):
    with pytest.raises(InputError, match=None) as info:
        read_thrust_stand_csv(write(tmp_path, text))
    assert message in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    "text",
    [
        "Motor Electrical Speed (RPM),Torque (N·m)\n100,0.1\n",
        "Motor Electrical Speed (RPM),Thrust (N),Torque (N·m)\n100,x,0.1\n",
        "Motor Electrical Speed (RPM),Thrust (N),Torque (N·m)\n-100,1,0.1\n",
    ],
)
def test_cli_bad_log_exits_2_with_one_line(tmp_path, cli, text):
    path = write(tmp_path, text)
    code, out, err = cli("rotors", "--data", str(path))
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("error: ") and str(path) in err
    assert "Traceback" not in err


def test_cli_imports_a_log_beside_the_shipped_sets(tmp_path, cli_json):
    rpm = np.linspace(0, 30000, 16)
    lines = [f"{r:.0f},{1.5e-8 * r * r:.5f},{1.5e-10 * r * r:.6f}" for r in rpm]
    path = write(tmp_path, "Motor Electrical Speed (RPM),Thrust (N),Torque (N·m),\n" + ",\n".join(lines) + ",\n")
    out = cli_json("rotors", "--data", str(path))["rotors"]
    assert [c["id"] for c in out["candidates"]] == [1, 2, 3, 4, 5, 6]
    new = out["candidates"][-1]
    assert new["fit_a"] == pytest.approx(1.5e-8, rel=1e-3)
    assert new["K_F_N"] == pytest.approx(1.5e-8 * 30000**2, rel=1e-3)
    assert new["kappa_m"] == pytest.approx(0.01, rel=1e-3)
    for key in ("name", "fit_a", "fit_b", "K_F", "K_tau", "kappa", "hover_rpm", "max_force_N", "max_torque_Nm"):
        assert any(k.startswith(key) for k in new)
    assert out["chosen"]["id"] in {3, 6}

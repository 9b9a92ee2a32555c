import dataclasses

import numpy as np
import pytest

from octospar.design import vehicle_of
from octospar.estimation import AKF, UKF, sqrt_psd
from octospar.params import preset
from octospar.studies.estimation_experiment import SETUP, fly_setup, metrics, run_estimators, setup_config


@pytest.fixture(scope="module")
def setup5():
    cfg = setup_config(preset("thesis"))
    result = fly_setup(cfg, 5.0, seed=0)
    return cfg, result


def test_ukf_beats_raw_quaternion_measurements(setup5):
    cfg, result = setup5
    m = metrics(run_estimators(cfg, result))
    assert m["rmse_est_q"] < 0.5 * m["rmse_meas_q"]
    assert m["rmse_est_p_m"] < m["rmse_meas_p_m"]
    assert m["nan_count"] == 0 and m["samples"] == 500


def test_thesis_tuning_is_not_nis_consistent_and_a_consistent_one_is(setup5):
    cfg, result = setup5
    thesis = metrics(run_estimators(cfg, result))
    lo, hi = thesis["nis_band"]
    assert thesis["nis_mean"] < 1e-2 * lo  # R_T = 1 m^2 and R_R = 100 against 4e-4 of real noise
    m = metrics(run_estimators(cfg, result, preset("matched").ukf))
    assert lo <= m["nis_mean"] <= hi
    assert m["rmse_est_p_m"] < thesis["rmse_est_p_m"]


def test_compiled_ukf_matches_the_numpy_reference():
    cfg = preset("thesis")
    x0 = np.array([0, 24, 0, 1, 0, 0, 0.0])
    a = UKF(cfg.ukf, cfg.vehicle, 0.01, x0)
    b = UKF(cfg.ukf, cfg.vehicle, 0.01, x0, compiled=False)
    rng = np.random.default_rng(0)
    for _ in range(100):
        v, w = rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.2
        F, z = np.array([0, 0.01, 8.25]) + rng.normal(size=3) * 0.1, x0 + rng.normal(size=7) * 0.02
        for f in (a, b):
            f.predict(v, w, F)
            f.update(z)
    np.testing.assert_allclose(a.x, b.x, atol=1e-8)
    np.testing.assert_allclose(a.P, b.P, atol=1e-10)
    # nis ~ 3e-5 is a small innovation (~5e-3) squared: the states' 1e-8 allow it a relative 1e-5 or so
    assert a.nis == pytest.approx(b.nis, rel=1e-4) and a.fallbacks == 0
    assert np.linalg.norm(a.x[3:]) == pytest.approx(1.0)


def test_ukf_predict_update_in_one_call_is_predict_then_update():
    cfg = preset("octospar")
    x0 = np.array([0, 24, 0, 1, 0, 0, 0.0])
    one, two, slow = (UKF(cfg.ukf, cfg.vehicle, 0.01, x0, compiled=c) for c in (True, True, False))
    rng = np.random.default_rng(7)
    for _ in range(50):
        v, w = rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.2
        F, z = np.array([0, 0.01, 8.25]) + rng.normal(size=3) * 0.1, x0 + rng.normal(size=7) * 0.02
        z[3:] *= -1 if rng.random() < 0.3 else 1  # the measured quaternion in either hemisphere
        one.predict_update(v, w, F, z[:3], z[3:])
        slow.predict_update(v, w, F, z[:3], z[3:])  # uncompiled: the numpy steps one by one
        two.predict(v, w, F)
        two.update(z)
    for got, want in ((one.x, two.x), (one.P, two.P), (one.innovation, two.innovation), (one.S, two.S)):
        np.testing.assert_array_equal(got, want)  # the same operations: the same bits
    assert one.nis == two.nis and one.fallbacks == 0
    np.testing.assert_allclose(one.x, slow.x, atol=1e-8)


def test_ukf_survives_a_near_singular_covariance():
    cfg = preset("thesis")
    f = UKF(cfg.ukf, cfg.vehicle, 0.01, np.array([0, 0, 0, 1, 0, 0, 0.0]))
    f.P = np.zeros((7, 7))
    f.P[0, 0] = -1e-18  # lost definiteness: Cholesky fails, the eigen fallback takes over
    f.predict(np.zeros(3), np.zeros(3), np.array([0, 0, 8.25]))
    assert np.all(np.isfinite(f.x)) and np.all(np.isfinite(f.P))
    S = sqrt_psd(np.diag([1.0, 0.0, -1e-16]))
    np.testing.assert_allclose(S @ S.T, np.diag([1.0, 0.0, 0.0]), atol=1e-12)


def test_quaternion_sign_is_identified():
    cfg = preset("thesis")
    f = UKF(cfg.ukf, cfg.vehicle, 0.01, np.array([0, 0, 0, 1, 0, 0, 0.0]))
    f.update(np.array([0, 0, 0, -1, 0, 0, 0.0]))
    np.testing.assert_allclose(f.x[3:], [1, 0, 0, 0], atol=1e-12)


def akf_truth(step_N=0.3, t_step=1.0, T=0.01, n=400, seed=0):
    cfg = preset("thesis")
    m, cd = cfg.vehicle.mass_kg, cfg.vehicle.drag_N_s_m
    rng = np.random.default_rng(seed)
    v = z = 0.0
    zs, vs, Fs = [], [], []
    for k in range(n):
        F = step_N if k * T >= t_step else 0.0
        a = F / m - cd * v / m  # the rotors hold the weight exactly
        v, z = v + T * a, z + T * v
        zs.append(z + rng.normal() * 0.02)
        vs.append(v + rng.normal() * np.sqrt(1e-3))
        Fs.append(F)
    return cfg, np.array(zs), np.array(vs), np.array(Fs)


def akf_step_response(akf_settings, n=600):
    cfg, z, v, F = akf_truth(n=n)
    cam = vehicle_of(cfg).cam
    hover = np.linalg.pinv(cam) @ np.array([0, 0, cfg.vehicle.hover_force_N, 0, 0, 0])
    akf = AKF(akf_settings, cfg.vehicle, cfg.rotor, cam, 0.01, f0=hover)
    est = []
    for k in range(len(z)):
        akf.step(np.array([1.0, 0, 0, 0]), hover, v[k], z[k])
        est.append(akf.force)
    t = np.arange(len(z)) * 0.01
    return t, np.array(est)


@pytest.mark.parametrize("variant", ["thesis", "full"])
def test_matched_akf_settles_on_a_force_step_within_one_second(variant):
    # a 0.3 N step at t = 1 s; the 0.5 s window from 1 s after it averages out the estimate noise
    t, est = akf_step_response(dataclasses.replace(preset("matched").akf, variant=variant))
    assert abs(est[(t > 0.5) & (t < 1.0)].mean()) < 0.03
    assert est[(t >= 2.0) & (t < 2.5)].mean() == pytest.approx(0.3, abs=0.03)


def test_table_5_3_akf_converges_but_slower():
    # Table 5.3 puts M_1 = 1.3 on z' (>> m_3's effect through dt/m), so a change of z' is mostly
    # explained as noise on z' itself: the force estimate needs about 3 s (docs/errata.md, E22)
    t, est = akf_step_response(preset("thesis").akf)
    one_s_after = est[(t >= 2.0) & (t < 2.5)].mean()
    assert 0.15 < one_s_after < 0.25
    assert est[(t >= 4.0) & (t < 6.0)].mean() == pytest.approx(0.3, abs=0.03)


def test_akf_follows_the_ground_ceiling_force():
    cfg = setup_config(preset("matched"))
    old = SETUP["force_y_N"]
    SETUP["force_y_N"] = 0.1  # Fig. 5.6: F_gen = [0, 0.1, m g, 0, 0, 0]
    try:
        s = run_estimators(cfg, fly_setup(cfg, 3.0))
    finally:
        SETUP["force_y_N"] = old
    on = s.true_force > 0.01
    assert on.any() and (~on).any()
    settled = ~on & (s.t > 0.5)  # after the start-up transient from P0 (the filters start at the first sample)
    assert abs(s.akf_force[settled].mean()) < 0.01
    late = on & (s.t > s.t[on][0] + 0.5)
    assert s.akf_force[late].mean() == pytest.approx(s.true_force[late].mean(), rel=0.15)


def test_dropout_predicts_only_and_recovers():
    cfg = setup_config(preset("thesis"), dropout=(2.0, 1.0))
    s = run_estimators(cfg, fly_setup(cfg, 5.0))
    m = metrics(s)
    assert m["nan_count"] == 0
    gap = (s.t >= 2.0) & (s.t < 3.0)
    assert not s.valid[gap].any() and np.all(np.isnan(s.nis[gap]))
    err = np.linalg.norm(s.ukf[:, :3] - s.truth[:, :3], axis=1)
    assert err[(s.t > 3.5)].mean() < 2 * err[s.t < 2.0].mean()


def test_same_seed_same_estimates():
    cfg = setup_config(preset("thesis"))
    a = run_estimators(cfg, fly_setup(cfg, 1.0, seed=4))
    b = run_estimators(cfg, fly_setup(cfg, 1.0, seed=4))
    np.testing.assert_array_equal(a.ukf, b.ukf)


def test_estimate_cli(cli, cli_json):
    out = cli_json("estimate", "--duration", "2")
    for key in ("rmse_meas_p_m", "rmse_est_p_m", "rmse_meas_q", "rmse_est_q", "akf_rmse_N", "nis_mean", "nis_band",
                "nan_count"):  # fmt: skip
        assert key in out
    sensors = preset("thesis").sensors
    assert out["samples"] == 2 * sensors.rate_hz and out["nan_count"] == 0
    # the measurement errors are the sensors' white noise (Table 3.5): RMS over 3 axes (4 components) of 200
    # samples, to within 4 standard errors of an RMS of 600 (800) normals, 12 %
    assert out["rmse_meas_p_m"] == pytest.approx(np.sqrt(3 * sensors.var_position_m2), rel=0.12)
    assert out["rmse_meas_q"] == pytest.approx(np.sqrt(4 * sensors.var_quaternion), rel=0.12)
    assert out["rmse_est_q"] < 0.5 * out["rmse_meas_q"]  # the UKF filters the quaternion
    code, _, err = cli("estimate", "--duration", "2", "--dropout", "1.5", "1")
    assert code == 2 and "--dropout: the window 1.5..2.5 s ends after the run" in err and err.count("\n") == 1


def test_non_positive_covariance_in_config(tmp_path, cli):
    bad = tmp_path / "ukf.yaml"
    bad.write_text("ukf:\n  R_T: 0\n")
    code, _, err = cli("estimate", "--config", str(bad))
    assert code == 2 and "ukf.R_T: Input should be greater than 0" in err
    bad.write_text("akf:\n  M: [1.3, -2, 1]\n")
    code, _, err = cli("estimate", "--config", str(bad))
    assert code == 2 and "akf.M.1: Input should be greater than 0" in err


def test_the_ukf_grid_search_is_judged_on_a_run_it_was_not_tuned_on():
    from octospar.errors import InputError
    from octospar.params import from_dict, to_dict
    from octospar.studies.ukf_tuning import tune_ukf

    base = to_dict(preset("thesis"))
    grid = {"parameters": ["R_T", "R_R"], "levels": 3, "resolutions": [1.0], "duration_s": 2.0, "workers": 1}
    cfg = from_dict({**base, "ukf_tuning": {**base["ukf_tuning"], **grid}}, source="test")
    r = tune_ukf(cfg, seed=0)
    assert (r.seed, r.held_out_seed, r.evaluations) == (0, 10_000, 9)
    run = setup_config(cfg)
    held = fly_setup(run, 2.0, 10_000)
    assert r.held_out_sse == pytest.approx(run_estimators(run, held, r.settings, with_akf=False).sse(), rel=1e-12)
    assert r.held_out_baseline_sse == pytest.approx(run_estimators(run, held, with_akf=False).sse(), rel=1e-12)
    assert r.held_out_sse < r.held_out_baseline_sse and r.held_out_sse != r.sse  # another run, still better
    with pytest.raises(InputError, match="reserved for evaluation"):
        tune_ukf(cfg, seed=10_000)
    with pytest.raises(InputError, match="held_out_seed: must differ"):
        tune_ukf(cfg, seed=3, held_out_seed=3)


@pytest.mark.slow
def test_tune_ukf_improves_on_table_5_2_and_writes_a_config(tmp_path, cli, cli_json):
    path = tmp_path / "tuned.yaml"
    r = cli_json("tune-ukf", "--levels", "3", "--resolution", "1", "--resolution", "0.25", "--workers", "2",
                 "--out", str(path), "--preset", "thesis")  # fmt: skip
    assert r["evaluations"] == 2 * 3**4
    assert r["held_out_seed"] == 10_000 and r["held_out_sse"] < r["held_out_sse_with_config_ukf"]
    tuned = cli_json("estimate", "--config", str(path), "--preset", "thesis")
    assert tuned["sse"] == pytest.approx(r["sse"], rel=1e-9)  # the file is what was tuned (on seed 0)
    # judged on a run it was not tuned on: a reserved evaluation seed, against Table 5.2's UKF
    held_out = cli_json("estimate", "--config", str(path), "--seed", "10000", "--preset", "thesis")
    assert held_out["sse"] < cli_json("estimate", "--seed", "10000", "--preset", "thesis")["sse"]
    code, _, err = cli("tune-ukf", "--levels", "2", "--out", str(path))
    assert code == 2 and "exists" in err


def test_wrench_observer_finds_a_heavier_vehicle_and_a_weak_rotor():
    import dataclasses

    from octospar.studies.flights import fly

    cfg = preset("octospar")
    heavy = dataclasses.replace(cfg, truth=dataclasses.replace(cfg.truth, mass_kg=1.1 * cfg.vehicle.mass_kg))
    f = fly(heavy, "stabilization", disturbance=0.0, duration_s=6.0)
    late = f.result.extra["est_t"] > 3.0
    missing = 0.1 * cfg.vehicle.mass_kg * cfg.vehicle.gravity_m_s2  # N the believed mass does not carry
    assert np.mean(f.result.extra["est_f_ext_z"][late]) == pytest.approx(-missing, rel=0.1)
    assert abs(f.metrics["peak_pos_error_m"]) < 0.05  # and the position MPC flies with it
    weak = dataclasses.replace(cfg, truth=dataclasses.replace(cfg.truth, rotor_gain=(0.8,) + (1.0,) * 7),
                               fault_detection=dataclasses.replace(cfg.fault_detection, enabled=False))  # fmt: skip
    f = fly(weak, "stabilization", disturbance=0.0, duration_s=6.0)
    late = f.result.extra["est_t"] > 3.0
    lost = f.loop.cam[:, 0] * -0.2 * np.mean(f.result.rotor_forces[3000:, 0])  # wrench rotor 1 does not give
    est = np.mean(f.result.extra["est_wrench_ext"][late], axis=0)
    np.testing.assert_allclose(est[3:], lost[3:], atol=0.15 * np.abs(lost[3:]).max())


def test_compiled_wrench_observer_matches_the_numpy_one():
    from octospar.design import vehicle_of
    from octospar.estimation.wrench import WrenchObserver
    from octospar.model.blocks import Estimate, Measurement

    cfg = preset("octospar")
    vehicle = vehicle_of(cfg)
    args = (cfg.wrench_observer, cfg.vehicle, cfg.rotor, vehicle, 0.01)
    fast, slow = WrenchObserver(*args), WrenchObserver(*args, compiled=False)
    rng = np.random.default_rng(8)
    hover = vehicle.allocate(np.array([0, 0, cfg.vehicle.hover_force_N, 0, 0, 0]))
    for k in range(300):
        q = np.array([1.0, *rng.normal(0, 0.02, 3)])
        q /= np.linalg.norm(q)
        m = Measurement(0.01 * k, rng.normal(0, 0.02, 3), rng.normal(0, 0.05, 3), np.zeros(3),
                        rng.normal(0, 0.05, 3), q, valid=k % 37 != 5)  # fmt: skip
        est = Estimate(m.t, m.p, m.v, q, m.w)
        f = hover + rng.normal(0, 0.2, vehicle.n_rotors)
        a, b = fast.step(est, m, f), slow.step(est, m, f)
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-10)
    assert fast._fast is not None and np.abs(a).max() > 0

import dataclasses
import json

import numpy as np
import pytest

from octospar.analysis import bandwidths
from octospar.control.solver import SolveInfo
from octospar.design import vehicle_of
from octospar.loop import ClosedLoop, Reference
from octospar.loop.closed_loop import loop_tick
from octospar.params import preset
from octospar.sim.simulator import InitialState, Simulator
from octospar.studies.flights import fly, scenario_config


@pytest.fixture(scope="module")
def short():
    return fly(preset("thesis"), "stabilization", disturbance=10.0, duration_s=3.0, seed=1)


def run_from(initial: InitialState, duration: float = 3.0, **cfg_changes):
    cfg = scenario_config(preset("thesis"), "stabilization", disturbance=0.0)
    cfg = dataclasses.replace(cfg, **cfg_changes) if cfg_changes else cfg
    vehicle = vehicle_of(cfg)
    loop = ClosedLoop(cfg, vehicle, Reference(cfg.blade, 0.0))
    r = Simulator(cfg, vehicle).run(duration, initial=initial, controller=loop, control_period_s=loop.tick_s)
    return r, loop


def test_the_loop_closes_position_and_attitude_errors_shrink():
    start = InitialState.hover_at(x=0.1, y=0.0, z=-0.1)
    q = np.array([0.995, 0.0, 0.0998, 0.0])
    start.x[9:13] = q / np.linalg.norm(q)
    r, _ = run_from(start, 4.0)
    err_p = np.linalg.norm(r.x[:, 3:6], axis=1)
    err_q = np.abs(r.x[:, 11])
    assert err_p[-1] < 0.3 * err_p[0]
    # The attitude error falls to a tenth no sooner than physics allows (nothing acts for a dead time, then at most
    # K_F sum|V_pitch| of torque turns J_yy) and within the translation's time scale, 1 / (Table 4.2's bandwidth):
    # the inner loop of a cascade must be faster than the outer. Then it stays there.
    cfg, vehicle = preset("thesis"), vehicle_of(preset("thesis"))
    alpha = vehicle.K_F_N * np.abs(vehicle.cam[4]).sum() / cfg.vehicle.inertia_kg_m2[1]  # [rad/s^2]
    turn = 2 * np.arcsin(err_q[0]) - 2 * np.arcsin(0.1 * err_q[0])  # [rad]
    fastest = cfg.rotor.dead_time_s + np.sqrt(2 * turn / alpha)  # 0.04 s
    outer = 1 / bandwidths(cfg).translational_rad_s  # 0.62 s
    tenth = r.t[np.argmax(err_q < 0.1 * err_q[0])]
    assert fastest < tenth < outer and err_q[r.t >= outer].max() < 0.1 * err_q[0]
    assert not r.events


def test_multi_rate_schedule(short):
    m, est_t = short.metrics, short.result.extra["est_t"]
    T = m["sim_time_s"]
    assert loop_tick(preset("thesis")) == pytest.approx(0.005)
    assert m["mpc_att"]["calls"] == pytest.approx(T / 0.015, abs=1)
    assert m["mpc_pos"]["calls"] == pytest.approx(T / 0.12, abs=1)
    assert len(est_t) == pytest.approx(T / 0.01, abs=1)  # UKF/AKF at 100 Hz
    np.testing.assert_allclose(np.diff(est_t), 0.01, atol=1e-9)


def test_same_seed_same_metrics(short):
    again = fly(preset("thesis"), "stabilization", disturbance=10.0, duration_s=3.0, seed=1)
    for key in ("peak_q_error", "rms_q_error", "peak_pos_error_m", "sse", "distance_m", "rotor_sign_changes"):
        assert again.metrics[key] == short.metrics[key]
    other = fly(preset("thesis"), "stabilization", disturbance=10.0, duration_s=3.0, seed=2)
    assert other.metrics["sse"] != short.metrics["sse"]


def test_stabilization_holds_with_disturbance(short):
    m = short.metrics
    assert not m["collided"]
    assert m["peak_pos_error_m"] < 0.1 and m["peak_q_error"] < 0.15
    assert m["mpc_att"]["failures"] == 0 and m["mpc_pos"]["failures"] == 0


class FailingSolver:
    """Stands in for the SQP: every solve fails."""

    def solve(self, u0, p):
        return u0, SolveInfo("qp_failed", 1, float("nan"), 0.0)


def _cascade():
    cfg = scenario_config(preset("thesis"), "stabilization", disturbance=10.0)
    return ClosedLoop(cfg, vehicle_of(cfg), Reference(cfg.blade, 0.0)).controller


def test_solver_failure_is_a_counted_fallback():
    att = _cascade().att
    att.step(np.array([0.3, 0, 0]), np.array([1.0, 0, 0, 0]))  # a plan to fall back on
    before = att.horizon.plan.copy()
    att.horizon.solver = FailingSolver()
    torque, info = att.step(np.array([0.3, 0, 0]), np.array([1.0, 0, 0, 0]))
    assert info.status == "qp_failed"
    assert att.horizon.stats.summary()["failures"] == 1
    np.testing.assert_array_equal(torque, before[3:6])  # the shifted previous plan


def test_nonfinite_parameters_fall_back_instead_of_crashing():
    att = _cascade().att
    torque, info = att.step(np.array([np.nan, 0, 0]), np.array([1.0, 0, 0, 0]))
    assert info.status == "nonfinite" and np.all(np.isfinite(torque))
    assert att.horizon.stats.summary()["failures"] == 1


def test_nan_state_ends_the_flight_with_an_event():
    start = InitialState.hover_at()
    start.x[6] = np.nan
    r, _ = run_from(start, 1.0)
    assert any(e.kind.value == "divergence" for e in r.events)
    assert r.t[-1] < 0.1


def test_quaternion_leaving_the_unit_sphere_is_recorded():
    start = InitialState.hover_at()
    start.x[6:9] = [3000.0, -2000.0, 1500.0]  # rad/s: one RK4 step moves |q| off 1 by more than 1e-3
    r, _ = run_from(start, 0.2)
    assert any(e.kind.value == "quaternion_norm" for e in r.events)
    np.testing.assert_allclose(np.linalg.norm(r.x[np.all(np.isfinite(r.x), axis=1), 9:13], axis=1), 1.0, atol=1e-9)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["fly", "hover"], "unknown scenario 'hover'"),
        (["fly", "normal", "--disturbance", "-1"], "--disturbance: must be >= 0"),
        (["fly", "normal", "--geometry", "box"], "--geometry: must be one of thesis, spar, duct, pipe"),
    ],
)
def test_fly_bad_input(cli, args, message):
    code, out, err = cli(*args)
    assert code == 2 and out == "" and err.count("\n") == 1 and message in err


def test_fly_rejects_nc_above_np(tmp_path, cli):
    bad = tmp_path / "mpc.yaml"
    bad.write_text("attitude_mpc:\n  Nc: 12\n")
    code, _, err = cli("fly", "stabilization", "--config", str(bad))
    assert code == 2 and "attitude_mpc: Nc = 12 must not exceed Np = 10" in err
    bad.write_text("pose_mpc:\n  Nc: 10\n  move_steps: 5\n")
    code, _, err = cli("fly", "stabilization", "--config", str(bad))
    assert code == 2 and "pose_mpc: Nc = 10 moves of move_steps = 5 do not fit in Np = 40" in err


def test_fly_json(cli_json, tmp_path):
    out = cli_json("fly", "worst-case", "--duration", "2", "--seed", "3", "--out", str(tmp_path / "run"))
    for key in ("scenario", "disturbance", "seed", "collided", "collision_time_s", "distance_m", "peak_q_error",
                "rms_q_error", "peak_pos_error_m", "rms_pos_error_m", "sse", "rotor_sign_changes", "mpc_att",
                "mpc_pos", "sim_time_s", "wall_time_s", "realtime_factor", "events"):  # fmt: skip
        assert key in out
    for k in ("p50_ms", "p99_ms", "max_ms", "calls", "failures"):
        assert k in out["mpc_pose"]  # the default preset flies the pose NMPC
    assert out["mpc_att"] == {} and out["mpc_pos"] == {}
    assert out["scenario"] == "worst-case" and out["seed"] == 3 and out["end_reason"] == "completed"
    # the figures against the saved time series, recomputed here
    ts = np.load(tmp_path / "run" / "timeseries.npz")
    assert out["sim_time_s"] == ts["t"][-1] == pytest.approx(2.0)
    assert out["distance_m"] == ts["y"].max() > 0.5  # the ramp started after 1 s
    assert abs(out["distance_m"] - ts["ref_p"][:, 1].max()) <= out["peak_pos_error_m"]  # and it follows the ramp
    q = np.stack([ts[k] for k in ("q0", "q1", "q2", "q3")], axis=1)
    q_err = np.sign(q[:, :1]) * q - np.array([1.0, 0, 0, 0])
    assert out["peak_q_error"] == pytest.approx(np.abs(q_err).max(), rel=1e-12)
    assert out["sse"] == pytest.approx(np.sum(q_err**2), rel=1e-12)
    assert 0 < out["rms_pos_error_m"] <= out["peak_pos_error_m"]
    assert out["realtime_factor"] == pytest.approx(out["sim_time_s"] / out["wall_time_s"], rel=1e-9)
    pose_s = preset("octospar").pose_mpc.sample_time_s
    assert out["mpc_pose"]["calls"] == pytest.approx(out["sim_time_s"] / pose_s, abs=1)
    assert json.loads((tmp_path / "run" / "metrics.json").read_text())["sse"] == out["sse"]
    assert (tmp_path / "run" / "worst-case_x10_positions.png").exists()


def test_shipped_example_config_is_the_matched_preset():
    from pathlib import Path

    from octospar.params import load_config

    assert load_config(Path(__file__).parents[1] / "configs" / "matched.yaml") == preset("matched")


@pytest.mark.slow
@pytest.mark.parametrize("mult", [10.0, 30.0])
def test_matched_preset_holds_stabilization_for_60_s(mult):
    m = fly(preset("matched"), "stabilization", disturbance=mult, duration_s=60.0).metrics
    assert not m["collided"]
    assert m["peak_pos_error_m"] < 0.2 and m["peak_q_error"] < 0.2  # thesis: 0.06 / 0.2 m, 0.1 / 0.4


@pytest.mark.slow
@pytest.mark.parametrize(("scenario", "mult"), [("normal", 10.0), ("worst-case", 30.0)])
def test_travelling_flights_reach_two_thirds_of_the_thesis_distance(scenario, mult):
    from octospar.studies.flights import SCENARIOS

    m = fly(preset("thesis"), scenario, disturbance=mult, duration_s=60.0).metrics
    assert m["distance_m"] >= 2 / 3 * SCENARIOS[scenario].thesis[int(mult)]["distance_m"]


@pytest.mark.slow
def test_thesis_as_flown_holds_stabilization_x30():
    # App. G as flown (G.1's weights, +-15 N m, G.2's rotor model): the thesis printed 0.2 m
    m = fly(preset("thesis"), "stabilization", disturbance=30.0, duration_s=60.0, seed=4).metrics
    assert not m["collided"] and m["peak_pos_error_m"] <= 0.3


@pytest.mark.slow
@pytest.mark.parametrize(
    ("scenario", "mult", "reach"), [("normal", 10.0, 39.5), ("worst-case", 10.0, 33.0), ("worst-case", 30.0, 31.0)]
)
def test_octospar_flies_the_spar(scenario, mult, reach):
    m = fly(preset("octospar"), scenario, disturbance=mult, geometry="spar", duration_s=60.0, seed=5).metrics
    assert m["distance_m"] >= reach and m["rotor_sign_changes"] == 0
    matched = fly(preset("matched"), scenario, disturbance=mult, geometry="spar", duration_s=60.0, seed=5).metrics
    assert matched["distance_m"] < m["distance_m"] - 5.0  # the wave-1 controller hits the side wall far earlier


def test_failed_solves_and_unattainable_wrenches_are_events_and_the_flight_goes_on():
    cascade = preset("octospar")
    cascade = dataclasses.replace(cascade, loop=dataclasses.replace(cascade.loop, controller="cascade"))
    cfg = scenario_config(cascade, "worst-case", disturbance=10.0, geometry="spar")
    vehicle = vehicle_of(cfg)
    loop = ClosedLoop(cfg, vehicle, Reference(cfg.blade, 1.0, 1.0, "centre_line", "trajectory"))

    class SometimesFailing:
        def __init__(self, solver):
            self.solver, self.calls = solver, 0

        def solve(self, u0, p):
            self.calls += 1
            return (
                (u0, SolveInfo("qp_failed", 1, float("nan"), 0.0)) if self.calls % 50 == 0 else self.solver.solve(u0, p)
            )

    loop.controller.att.horizon.solver = SometimesFailing(loop.controller.att.horizon.solver)
    r = Simulator(cfg, vehicle).run(4.0, initial=InitialState.hover_at(), controller=loop, control_period_s=loop.tick_s)
    kinds = [e.kind.value for e in loop.events]
    assert kinds.count("solver_failure") >= 4 and r.t[-1] == pytest.approx(4.0)
    assert all(e.data["mpc"] == "attitude" for e in loop.events if e.kind.value == "solver_failure")
    # a controller that asks for far more than the rotors can give: one event per episode, finite commands
    too_much = np.array([40.0, 0, 8.25, 0, 0, 0])
    loop.controller.step = lambda t, est, traj: too_much.copy()
    before = len(loop.events)
    for k in range(3):
        f = loop.step(4.0 + 0.005 * k, None)
    new = [e for e in loop.events[before:] if e.kind.value == "unattainable_wrench"]
    assert len(new) == 1 and np.all(np.isfinite(f)) and np.all(np.abs(f) <= vehicle.K_F_N)


@pytest.mark.slow
def test_pose_nmpc_flies_on_rotor_forces_without_reversal():
    cfg = preset("octospar")  # the pose NMPC
    assert cfg.loop.controller == "pose"
    f = fly(cfg, "worst-case", disturbance=10.0, geometry="spar", duration_s=8.0, seed=6)
    m = f.metrics
    assert not m["collided"] and m["rotor_sign_changes"] == 0 and m["peak_pos_error_m"] < 0.05
    assert m["mpc_pose"]["calls"] == pytest.approx(8.0 / cfg.pose_mpc.sample_time_s, abs=1)
    assert m["mpc_pose"]["failures"] == 0 and m["mpc_att"] == {}
    # the commands are rotor forces: the loop does not allocate, and they keep the hover signs
    hover = np.sign(vehicle_of(cfg).allocate(np.array([0, 0, cfg.vehicle.hover_force_N, 0, 0, 0])))
    assert np.all(np.sign(f.result.commands[1:]) == hover)


def test_pose_weights_free_x_only_in_the_tube_and_hold_it_after_a_rotor_is_lost():
    from octospar.control.pose import PoseController

    cfg = preset("octospar")
    s = cfg.pose_mpc
    assert s.Q_p_unwalled is not None and s.Q_p_unwalled < s.Q_p[0]
    assert s.sample_time_s == 0.01 and s.Np * s.sample_time_s >= 0.4  # 100 Hz over 0.4 s (issue 9)
    assert s.Nc == s.Np and s.move_steps == 1 and s.solver == "riccati"  # every move free (issue 25)
    weights = {}
    for geometry in ("thesis", "spar"):
        c = scenario_config(cfg, "stabilization", disturbance=10, geometry=geometry)
        ctrl = PoseController(c, vehicle_of(c), c.simulation.dt_s)
        weights[geometry] = ctrl._p[ctrl.layout.slice("sqrt_Q")][3:6] ** 2
        if geometry == "thesis":
            ctrl.disable_rotor(2)
            weights["after"] = ctrl._p[ctrl.layout.slice("sqrt_Q")][3:6] ** 2
    assert weights["thesis"] == pytest.approx([s.Q_p_unwalled, *s.Q_p[1:]])
    assert weights["spar"] == pytest.approx(s.Q_p) and weights["after"] == pytest.approx(s.Q_p_after_fault)


def test_reference_lookahead_is_preview_velocity_and_acceleration_in_one_evaluation():
    cfg = scenario_config(preset("octospar"), "worst-case", disturbance=10.0, geometry="spar")
    ref = Reference(cfg.blade, 0.5, 1.0, "centre_line", "trajectory")
    for t in (0.5, 3.3, 17.0, 3.30371):  # before the ramp starts, on it, and off the lookahead's 10 ms grid
        preview, v, a = ref.lookahead(t, 40, 0.01)
        ts = t + 0.01 * np.arange(40)
        # on the grid the times are whole multiples of 10 ms, which t + k 0.01 misses by a rounding error
        exact = dict(rtol=0, atol=0) if t == 3.30371 else dict(rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(preview, ref.preview(t, 40, 0.01), **exact)
        np.testing.assert_allclose(v, ref.velocity(ts), **exact)
        np.testing.assert_allclose(a, ref.acceleration(ts), **exact)
    assert np.any(v != 0) and np.any(a != 0)


def test_reference_lookahead_on_its_grid_does_not_depend_on_what_was_asked_before():
    cfg = scenario_config(preset("octospar"), "worst-case", disturbance=10.0, geometry="spar")
    times = np.round(np.arange(2.0, 9.0, 0.01), 2)
    fresh = Reference(cfg.blade, 0.5, 1.0, "centre_line", "trajectory")
    backwards = {t: fresh.lookahead(t, 40, 0.01) for t in times[::-1]}  # each block evaluated anew
    for t in times[::37]:
        once = Reference(cfg.blade, 0.5, 1.0, "centre_line", "trajectory").lookahead(t, 40, 0.01)
        for got, want in zip(backwards[t], once):
            np.testing.assert_array_equal(got, want)
    slow = Reference(cfg.blade, 0.5, 1.0, "centre_line", "trajectory").lookahead(3.0, 40, 0.015)  # 5 ms grid
    np.testing.assert_allclose(slow[0], fresh.preview(3.0, 40, 0.015), rtol=1e-12, atol=1e-12)
    odd = Reference(cfg.blade, 0.5, 1.0, "centre_line", "trajectory")  # a 10 us grid: looked ahead directly
    np.testing.assert_array_equal(odd.lookahead(3.0, 40, 0.01001)[0], odd.preview(3.0, 40, 0.01001))
    assert not odd._grids

import dataclasses

import numpy as np
import pytest

from octospar.design import vehicle_of
from octospar.model import STATE_NAMES
from octospar.model.quaternion import rotation_np
from octospar.params import preset
from octospar.sim.openloop import ground_effect_demo, run_openloop, with_options
from octospar.sim.simulator import InitialState, Simulator


def quiet(cfg, **sim):
    """No torques, no ground effect, no walls: the bare model of §3.4."""
    cfg = with_options(cfg, disturbance=0.0, walls=False)
    return dataclasses.replace(cfg, simulation=dataclasses.replace(cfg.simulation, **sim)) if sim else cfg


@pytest.fixture(scope="module")
def bare():
    return quiet(preset("thesis"), ideal_rotors=True)


def test_state_order_is_eq_3_60():
    assert STATE_NAMES == ("vx", "vy", "vz", "x", "y", "z", "p", "q", "r", "q0", "q1", "q2", "q3")


def test_hover_with_ideal_inputs_stays_put(bare):
    r = run_openloop(bare, vehicle_of(bare), (0, 0, 0, 0, 0, 0), duration_s=10.0, y0=5.0)
    assert r.t[-1] == pytest.approx(10.0)
    np.testing.assert_allclose(r.x[:, 3:6] - [0, 5.0, 0], 0, atol=1e-9)
    np.testing.assert_allclose(r.x[:, 9:13] - [1, 0, 0, 0], 0, atol=1e-9)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_body_force_moves_along_that_axis_with_drag(bare, axis):
    F, m, cd = 0.1, bare.vehicle.mass_kg, bare.vehicle.drag_N_s_m
    w = np.zeros(6)
    w[axis] = F
    r = run_openloop(bare, vehicle_of(bare), w, duration_s=5.0)
    others = [i for i in range(3) if i != axis]
    np.testing.assert_allclose(r.x[:, 3 + np.array(others)], 0, atol=1e-9)
    np.testing.assert_allclose(r.x[:, 9:13] - [1, 0, 0, 0], 0, atol=1e-9)
    # m v' = F - C_d v: v = F/C_d (1 - exp(-C_d t / m)); x = F/C_d (t - m/C_d (1 - exp(-C_d t/m)))
    t = r.t
    tau = m / cd
    np.testing.assert_allclose(r.x[:, axis], F / cd * (1 - np.exp(-t / tau)), atol=1e-9)
    np.testing.assert_allclose(r.x[:, 3 + axis], F / cd * (t - tau * (1 - np.exp(-t / tau))), atol=1e-8)


@pytest.mark.parametrize(("axis", "drift"), [(3, 1), (4, 0), (5, None)])
def test_torque_rotates_and_translates_only_through_tilted_thrust(bare, axis, drift):
    w = np.zeros(6)
    w[axis] = 1e-4
    r = run_openloop(bare, vehicle_of(bare), w, duration_s=3.0)
    I = bare.vehicle.inertia_kg_m2[axis - 3]
    rate = r.x[:, 6 + axis - 3]
    np.testing.assert_allclose(rate, 1e-4 / I * r.t, rtol=1e-6, atol=1e-12)  # omega = M t / I, about one axis
    others = [6 + i for i in range(3) if i != axis - 3]
    np.testing.assert_allclose(r.x[:, others], 0, atol=1e-9)
    # the translation is what the hover force, tilted by the attitude, produces
    thrust = np.array([rotation_np(q) @ [0, 0, bare.vehicle.hover_force_N] for q in r.x[::100, 9:13]])
    if drift is None:  # yaw: the hover force stays vertical, nothing moves
        np.testing.assert_allclose(r.x[:, 3:6], 0, atol=1e-9)
    else:
        assert np.abs(r.x[-1, 3 + drift]) > 1e-3
        assert np.sign(r.x[-1, 3 + drift]) == np.sign(thrust[-1, drift])
        assert abs(r.x[-1, 3 + (1 - drift)]) < 1e-9


def test_quaternion_norm_is_one(bare):
    cfg = quiet(preset("thesis"))
    cfg = dataclasses.replace(cfg, disturbance=dataclasses.replace(cfg.disturbance, multiplier=30.0))
    r = run_openloop(cfg, vehicle_of(cfg), (0, 0, 0, 0, 0, 0), duration_s=5.0, seed=3)
    np.testing.assert_allclose(np.linalg.norm(r.x[:, 9:13], axis=1), 1.0, atol=1e-12)
    assert np.abs(r.x[-1, 10:13]).max() > 0.01  # the torques did rotate it


def rotor_response(f0, f1):
    cfg = quiet(preset("thesis"))
    sim = Simulator(cfg, vehicle_of(preset("thesis")))
    r = sim.run(1.0, initial=InitialState(InitialState.hover_at().x, np.full(8, f0)), commands=np.full(8, f1))
    return r.t, r.rotor_forces[:, 0]


def settling(t, f, f0, f1, tol):
    outside = np.flatnonzero(np.abs(f - f1) > tol * abs(f1 - f0))
    return t[outside[-1] + 1]


def test_rotor_step_same_direction_settles_in_about_0_2_s():
    t, f = rotor_response(1.6, 2.0)
    assert np.all(f[t <= 0.02 + 1e-9] == 1.6)  # 20 ms dead time
    assert f[t > 0.0205][0] > 1.6
    assert 0.18 <= settling(t, f, 1.6, 2.0, 0.10) <= 0.25


def test_rotor_reversal_settles_in_about_0_45_s():
    t, f = rotor_response(-0.2, 0.2)
    assert 0.40 <= settling(t, f, -0.2, 0.2, 0.05) <= 0.50
    t2, f2 = rotor_response(1.6, 2.0)
    assert settling(t, f, -0.2, 0.2, 0.10) > 1.8 * settling(t2, f2, 1.6, 2.0, 0.10)


def test_rotor_saturation():
    cfg = quiet(preset("thesis"))
    r = run_openloop(cfg, vehicle_of(cfg), (30, 0, 0, 0, 0, 0), duration_s=0.5)
    assert np.abs(r.rotor_forces).max() <= cfg.rotor.K_F_N + 1e-12
    assert r.info["saturated_rotors"] > 0


def test_drop_with_rotor_model_falls_and_ideal_does_not():
    cfg = quiet(preset("thesis"))
    real = run_openloop(cfg, vehicle_of(cfg), (0, 0, 0, 0, 0, 0), duration_s=2.0, rotors_from_rest=True)
    ideal = run_openloop(
        with_options(cfg, ideal=True), vehicle_of(cfg), (0, 0, 0, 0, 0, 0), duration_s=2.0, rotors_from_rest=True
    )
    assert abs(ideal.x[-1, 5]) < 1e-9
    assert real.x[-1, 5] < -0.5
    # the rotors spin up slowly first (0.18 s at tau = 5 s after the 20 ms dead time, Fig. 3.13)
    assert np.abs(real.rotor_forces[real.t <= 0.2]).max() < 0.25
    assert np.abs(real.rotor_forces[real.t >= 0.3]).min() > 2.0


def test_ground_ceiling_demo_fig_3_16():
    result, summary = ground_effect_demo(preset("thesis"), vehicle_of(preset("thesis")))
    assert summary["effect_start_y_m"] == pytest.approx(24.79, abs=0.01)  # 0.615 - 0.012 y = 5 R
    assert 16 < summary["effect_start_time_s"] < 20
    assert summary["thrust_max_N"] > summary["thrust_before_N"]
    (hit,) = [e for e in summary["events"] if e["type"] == "collision"]
    assert hit["wall"] == "ceiling" and hit["time_s"] > summary["effect_start_time_s"]
    before = result.t < summary["effect_start_time_s"]
    assert np.all(result.f_ext_z[before] == 0)


def test_same_seed_same_numbers_and_chunking_does_not_matter():
    cfg = with_options(preset("thesis"), disturbance=10.0, walls=False)
    a = run_openloop(cfg, vehicle_of(cfg), (0, 0, 0, 0, 0, 0), duration_s=1.0, seed=7)
    b = run_openloop(cfg, vehicle_of(cfg), (0, 0, 0, 0, 0, 0), duration_s=1.0, seed=7)
    c = run_openloop(cfg, vehicle_of(cfg), (0, 0, 0, 0, 0, 0), duration_s=1.0, seed=8)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.y_meas, b.y_meas)
    assert not np.array_equal(a.x, c.x)

    class Hold:
        def __init__(self, u):
            self.u = u

        def step(self, t, m):
            return self.u

        def due(self, tick):
            return True

    sim = Simulator(cfg, vehicle_of(preset("thesis")))
    u = a.info["rotor_commands_N"]
    d = sim.run(1.0, initial=InitialState.hover_at(), controller=Hold(np.array(u)), seed=7)
    np.testing.assert_allclose(d.x, a.x, atol=1e-12)
    np.testing.assert_allclose(d.y_meas, a.y_meas, atol=1e-12)
    # a 1 ms controller (e.g. T_s = 11 ms beside 120 ms) advances the plant one step at a time
    e = sim.run(0.05, initial=InitialState.hover_at(), controller=Hold(np.array(u)), seed=7, control_period_s=0.001)
    np.testing.assert_allclose(e.x, a.x[: len(e.x)], atol=1e-12)


def test_compiled_and_virtual_machine_agree():
    cfg = with_options(preset("thesis"), disturbance=5.0, walls=False)
    vm = dataclasses.replace(cfg, simulation=dataclasses.replace(cfg.simulation, compiled=False))
    a = run_openloop(cfg, vehicle_of(cfg), (0.05, 0, 0, 0, 1e-4, 0), duration_s=0.5, seed=2, y0=24.5)
    b = run_openloop(vm, vehicle_of(vm), (0.05, 0, 0, 0, 1e-4, 0), duration_s=0.5, seed=2, y0=24.5)
    assert b.info["compiled"] is False
    np.testing.assert_allclose(a.x, b.x, atol=1e-10)


def test_a_function_object_is_hashed_once_and_the_lookups_kept_are_bounded(monkeypatch):
    import casadi as ca

    from octospar.model import codegen

    hashed = []
    real = codegen.content_named
    monkeypatch.setattr(codegen, "content_named", lambda fn, prefix=None: hashed.append(fn) or real(fn, prefix))
    x = ca.SX.sym("x")
    twice = ca.Function("twice", [x], [2 * x])
    first = codegen.native(twice, compiled=False, kind="test")
    assert codegen.native(twice, compiled=False, kind="test") is first and len(hashed) == 1
    again = ca.Function("twice", [x], [2 * x])  # another object of the same content: hashed, the same entry
    assert codegen.native(again, compiled=False, kind="test") is first and len(hashed) == 2
    for k in range(codegen._RECENT_SIZE + 5):
        codegen.native(ca.Function(f"f{k}", [x], [k * x]), compiled=False, kind="test")
    assert len(codegen._RECENT) == codegen._RECENT_SIZE


def test_a_plant_is_built_once_per_settings_and_vehicle():
    from octospar.sim.plant import PlantStepper

    cfg = preset("octospar")
    vehicle = vehicle_of(cfg)
    first = PlantStepper(cfg, vehicle)
    assert PlantStepper(preset("octospar"), vehicle_of(cfg)).step is first.step  # equal settings and arrays
    heavier = dataclasses.replace(cfg, truth=dataclasses.replace(cfg.truth, mass_kg=cfg.vehicle.mass_kg * 1.1))
    moved = dataclasses.replace(vehicle, cam=vehicle.cam * 1.01)
    assert PlantStepper(heavier, vehicle).step is not first.step and PlantStepper(cfg, moved).step is not first.step
    x = np.zeros(first.layout.size)
    x[first.layout.rigid] = InitialState.hover_at().x
    u, tau = np.full((vehicle.n_rotors, 1), 1.0), np.zeros((3, 10))
    base, heavy = first.run(x, u, tau)[0], PlantStepper(heavier, vehicle).run(x, u, tau)[0]
    assert not np.allclose(base, heavy)  # the heavier truth falls otherwise

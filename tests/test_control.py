"""The control blocks on their own: allocation, the E15 bounds, the SQP, both MPCs."""

import itertools

import casadi as ca
import numpy as np
import pytest

from octospar.control import Allocator, AttitudeMPC, GaussNewtonSQP, PositionMPC, derive_bounds
from octospar.design import vehicle_of
from octospar.errors import InputError
from octospar.params import preset


@pytest.fixture(scope="module")
def vehicle():
    return vehicle_of(preset("thesis"))


def test_allocator_realises_a_feasible_wrench_exactly(vehicle):
    alloc = Allocator(vehicle)
    w = np.array([0.3, -0.2, 8.5, 0.02, -0.05, 0.01])
    f = alloc(w)
    np.testing.assert_allclose(vehicle.cam @ f, w, atol=1e-12)
    assert alloc.saturations == 0 and np.abs(f).max() < vehicle.K_F_N


def test_allocator_clips_and_counts(vehicle):
    alloc = Allocator(vehicle)
    f = alloc(np.array([0, 0, 60.0, 0, 0, 0]))  # far beyond what 8 rotors of 10.4 N can push up
    assert np.abs(f).max() == pytest.approx(vehicle.K_F_N)
    assert alloc.saturations > 0
    up, down = alloc(np.array([0, 0, 8.0, 0.3, 0, 0])), alloc(np.array([0, 0, 8.0, -0.3, 0, 0]))
    flipped = int(np.sum(up * down < 0))
    assert alloc.summary()["command_sign_changes"] == flipped + int(np.sum(f * up < 0))


def test_bounds_are_the_largest_boxes_every_corner_of_which_is_realisable(vehicle):
    cfg = preset("thesis")
    b = derive_bounds(vehicle.cam, vehicle.K_F_N, cfg.vehicle.hover_force_N, 0.5)
    P = np.linalg.pinv(vehicle.cam)
    corners = np.array(np.meshgrid(*[[-1, 1]] * 6)).reshape(6, -1).T
    worst = 0.0
    for c in corners:
        w = np.concatenate([b.hover_force_N + b.force_dev_N * c[:3], b.torque_Nm * c[3:]])
        worst = max(worst, np.abs(P @ w).max())
    assert worst <= vehicle.K_F_N + 1e-9
    assert worst == pytest.approx(vehicle.K_F_N, rel=0.05)  # and nearly tight: no slack thrown away
    assert b.torque_Nm == pytest.approx(0.172, abs=1e-3) and b.force_dev_N == pytest.approx(2.85, abs=0.01)


def test_bounds_reject_rotors_that_cannot_hover(vehicle):
    with pytest.raises(InputError, match="rotor.K_F_N: 1 N cannot hold the vehicle's weight"):
        derive_bounds(vehicle.cam, 1.0, 8.25, 0.5)


def _box_ls(n=4):
    u, p = ca.SX.sym("u", n), ca.SX.sym("p", n)
    return ca.Function("box_ls", [u, p], [ca.vertcat(u - p, 0.1 * u[0] * u[1])])


def test_sqp_solves_a_box_constrained_least_squares_problem():
    solver = GaussNewtonSQP(_box_ls(), -np.ones(4), np.ones(4), max_iter=20, compiled=False)
    target = np.array([0.3, -2.0, 0.5, 3.0])
    u, info = solver.solve(np.zeros(4), target)
    assert info.status == "ok" and info.success
    np.testing.assert_allclose(u[[1, 3]], [-1.0, 1.0])  # on the bounds
    # free entries: u2 = 0.5; u0 minimises (u0 - 0.3)^2 + (0.1 u0 u1)^2 with u1 = -1
    assert u[2] == pytest.approx(0.5, abs=1e-9)
    assert u[0] == pytest.approx(0.3 / 1.01, abs=1e-7)
    assert solver.cost(u, target) <= solver.cost(np.clip(target, -1, 1), target) + 1e-12


def test_a_second_solver_of_the_same_residual_reuses_its_functions_not_its_buffers(monkeypatch):
    import octospar.control.solver as solver_module

    monkeypatch.setattr(solver_module, "_BUILT", {})
    monkeypatch.setattr(solver_module, "KEEP_BUILT", 2)
    first, second = (GaussNewtonSQP(_box_ls(), -np.ones(4), np.ones(4), compiled=False) for _ in range(2))
    other = GaussNewtonSQP(_box_ls(5), -np.ones(5), np.ones(5), compiled=False)  # another residual
    assert first._rj.fn is second._rj.fn and first._line.fn is second._line.fn and other._rj.fn is not first._rj.fn
    assert first._rj.outputs[1] is not second._rj.outputs[1] and first._qp.inputs[0] is first._rj.outputs[1]
    target = np.array([0.3, -2.0, 0.5, 3.0])
    alone, _ = first.solve(np.zeros(4), target)
    second.solve(np.zeros(4), -target)  # between two solves of the first: its buffers are its own
    again, _ = first.solve(np.zeros(4), target)
    np.testing.assert_array_equal(alone, again)
    GaussNewtonSQP(_box_ls(6), -np.ones(6), np.ones(6), compiled=False)  # a third residual: the oldest goes
    assert len(solver_module._BUILT) == 2
    rebuilt = GaussNewtonSQP(_box_ls(), -np.ones(4), np.ones(4), compiled=False)
    np.testing.assert_array_equal(rebuilt.solve(np.zeros(4), target)[0], alone)


def test_sqp_reports_nonfinite_parameters():
    solver = GaussNewtonSQP(_box_ls(), -np.ones(4), np.ones(4), compiled=False)
    u, info = solver.solve(np.zeros(4), np.array([np.nan, 0, 0, 0]))
    assert info.status == "nonfinite" and not info.success


def _attitude(**weights):
    import dataclasses

    cfg = preset("matched")
    return AttitudeMPC(dataclasses.replace(cfg.attitude_mpc, **weights), cfg.vehicle, cfg.rotor, 0.172)


def test_attitude_mpc_turns_against_a_tilt_within_its_bounds():
    mpc = _attitude()
    q = np.array([np.cos(0.05), np.sin(0.05), 0, 0])  # rolled by +0.1 rad
    tau, info = mpc.step(np.zeros(3), q)
    assert info.success and tau[0] < 0 and abs(tau[1]) < 1e-6 * abs(tau[0])
    assert np.all(np.abs(mpc.horizon.plan) <= 0.172 + 1e-12)
    # q and -q are the same attitude: the same answer
    np.testing.assert_allclose(_attitude().step(np.zeros(3), -q)[0], tau, rtol=1e-9)


def test_attitude_weights_act_at_run_time():
    q = np.array([np.cos(0.05), np.sin(0.05), 0, 0])
    soft = _attitude(R=1e6).step(np.zeros(3), q)[0]
    firm = _attitude().step(np.zeros(3), q)[0]
    assert abs(soft[0]) < 0.5 * abs(firm[0])


def test_the_slsqp_baseline_solves_the_nmpcs_problem_to_its_optimum():
    import time

    from octospar.control.slsqp import FMINCON_DEFAULTS, STRICT, attitude_cost, solve_slsqp

    mpc, inertia = _attitude(), preset("matched").vehicle.inertia_kg_m2
    p = mpc.parameters(np.array([0.2, -0.1, 0.05]), np.array([np.cos(0.05), np.sin(0.05), 0, 0]))
    solver = mpc.horizon.solver
    U = np.random.default_rng(0).uniform(solver.lb, solver.ub)
    assert attitude_cost(U, p, mpc, inertia) == pytest.approx(solver.cost(U, p), rel=1e-12)  # two implementations
    u0 = np.zeros_like(solver.lb)
    _, ours = solver.solve(u0, p)
    t0 = time.perf_counter()
    fair = solve_slsqp(mpc, p, u0, inertia)
    wall = time.perf_counter() - t0
    strict = solve_slsqp(mpc, p, u0, inertia, STRICT)
    assert fair.success and fair.iterations <= min(strict.iterations, FMINCON_DEFAULTS.max_iter)
    assert 0 < fair.seconds < wall  # the scaling's and the result's cost evaluations are outside the timer
    # another solver, run to machine precision, confirms octospar's optimum; stopping earlier costs it
    assert strict.cost == pytest.approx(ours.cost, rel=1e-9) and fair.cost >= strict.cost * (1 - 1e-12)


def test_position_mpc_climbs_to_a_reference_above():
    cfg = preset("matched")
    hover = np.array([0.0, 0.0, cfg.vehicle.hover_force_N])
    mpc = PositionMPC(cfg.position_mpc, cfg.vehicle, cfg.rotor, hover, 2.85)
    ref = np.zeros((cfg.position_mpc.Np, 6))
    ref[:, 5] = 0.2
    F, info = mpc.step(np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0]), 0.0, ref)
    assert info.success and F[2] > hover[2] and abs(F[0]) < 1e-6 and abs(F[1]) < 1e-6
    assert np.all(mpc.horizon.plan <= np.tile(hover + 2.85, cfg.position_mpc.Nc) + 1e-12)


def test_reference_follows_the_spar_centre_line_the_walls_are_built_on():
    from octospar.environment import centre_line, find_collision
    from octospar.loop import Reference
    from octospar.studies.flights import scenario_config

    cfg = scenario_config(preset("octospar"), "worst-case", disturbance=10.0, geometry="spar")
    ref = Reference(cfg.blade, 1.0, 1.0, follow="centre_line")
    t = np.linspace(1.0, 40.0, 4000)
    p = ref.position(t)
    cx, cz = centre_line(cfg.blade, p[:, 1], t)
    np.testing.assert_allclose(p[:, 0], cx, atol=1e-12)
    np.testing.assert_allclose(p[:, 2], cz, atol=1e-12)
    assert find_collision(cfg.blade, t, p[:, 0], p[:, 1], p[:, 2]) is None  # flying the reference touches nothing
    old = Reference(cfg.blade, 1.0, 1.0, follow="deflection").position(t)
    assert find_collision(cfg.blade, t, old[:, 0], old[:, 1], old[:, 2]) is not None  # the thesis's does


def test_reference_derivatives():
    from octospar.loop import Reference
    from octospar.studies.flights import scenario_config

    cfg = scenario_config(preset("thesis"), "worst-case", disturbance=10.0)
    ref = Reference(cfg.blade, 1.0, 1.0)
    t = np.linspace(5.0, 40.0, 50)
    w, L, X = 2 * np.pi * cfg.blade.frequency_hz, cfg.blade.length_m, cfg.blade.deflection_x_m / 2
    y = t - 1.0  # x = X (y/L)^2 cos(w (t - 1)) (App. G.2, E10)
    A, dA, ddA = X * (y / L) ** 2, 2 * X * y / L**2, 2 * X / L**2
    c, s = np.cos(w * y), np.sin(w * y)
    v, a = dA * c - A * w * s, ddA * c - 2 * dA * w * s - A * w**2 * c
    # central differences over +-50 ms: within (w h)^2 / 6 of the exact derivatives
    np.testing.assert_allclose(ref.velocity(t)[:, 0], v, atol=0.01 * np.abs(v).max())
    np.testing.assert_allclose(ref.acceleration(t)[:, 0], a, atol=0.01 * np.abs(a).max())
    np.testing.assert_allclose(ref.velocity(t)[:, 1], 1.0, rtol=1e-9)


def _constrained(vehicle):
    from octospar.control.constrained import ConstrainedAllocator

    cfg = preset("octospar")
    return ConstrainedAllocator(vehicle, cfg.vehicle.hover_force_N, cfg.allocator), cfg


def test_constrained_allocation_keeps_every_rotor_sign(vehicle):
    alloc, cfg = _constrained(vehicle)
    hover_sign = np.sign(vehicle.allocate(np.array([0, 0, cfg.vehicle.hover_force_N, 0, 0, 0])))
    rng = np.random.default_rng(11)
    for _ in range(200):
        w = np.r_[rng.normal(0, 6, 3) + [0, 0, cfg.vehicle.hover_force_N], rng.normal(0, 0.3, 3)]
        f = alloc(w)
        assert np.all(np.sign(f) == hover_sign) and np.all(np.abs(f) >= cfg.allocator.min_force_N - 1e-9)
        assert np.all(np.abs(f) <= vehicle.K_F_N + 1e-9)
    assert alloc.summary()["unattainable"] > 0  # some of those were beyond the rotors


def test_constrained_allocation_is_exact_when_attainable_and_holds_torque_first(vehicle):
    alloc, cfg = _constrained(vehicle)
    w = np.array([5.0, 1.0, 8.5, 0.02, -0.05, 0.03])  # the pinv answer reverses a rotor; the null space fixes it
    f = alloc(w)
    np.testing.assert_allclose(vehicle.cam @ f, w, atol=1e-6)
    too_much = np.array([30.0, 0.0, 8.25, 0.03, 0.05, 0.02])
    f = alloc(too_much)
    err = vehicle.cam @ f - too_much
    assert abs(err[0]) > 1.0 and np.abs(err[3:]).max() < 1e-3  # F_x given up, torques held


def test_attainable_bounds_are_attainable(vehicle):
    from octospar.control.constrained import attainable_bounds

    alloc, cfg = _constrained(vehicle)
    b = attainable_bounds(vehicle, cfg.vehicle.hover_force_N, cfg.allocator)
    lo, hi = b.force_box_N()
    assert hi[0] - b.hover_force_N[0] > 2 * 2.85  # far beyond E15's uniform box in x
    for axis in range(3):
        for edge in (lo, hi):
            F = b.hover_force_N.copy()
            F[axis] = edge[axis]
            for tau in itertools.product(*[(-t, t) for t in cfg.allocator.torque_reserve_Nm]):
                w = np.r_[F, tau]
                np.testing.assert_allclose(vehicle.cam @ alloc(w), w, atol=1e-5)


def test_receding_horizon_shifts_by_one_move_every_shift_every_solves():
    from octospar.control.mpc import RecedingHorizon

    U, p = ca.MX.sym("U", 3), ca.MX.sym("p", 3)
    h = RecedingHorizon(ca.Function("r", [U, p], [U - p]), 1, 3, [-10.0], [10.0], max_iter=5, compiled=False,
                        shift_every=2)  # fmt: skip
    h.plan = np.array([1.0, 2.0, 3.0])
    guesses = []
    for _ in range(4):
        guesses.append(h._shifted())
        h.solve(np.array([1.0, 2.0, 3.0]))
    # solves 0 and 2 start from the plan shifted by one move, solves 1 and 3 from the plan as it is
    assert [g.tolist() for g in guesses] == [[2.0, 3.0, 3.0], [1.0, 2.0, 3.0], [2.0, 3.0, 3.0], [1.0, 2.0, 3.0]]

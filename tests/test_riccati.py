"""The pose OCP's Riccati RTI (C) against the dense Gauss-Newton QP of the same linearisation."""

import dataclasses
import itertools
import math

import casadi as ca
import numpy as np
import pytest

from octospar.api import load_config
from octospar.control.pose import pose_residual
from octospar.errors import InputError
from octospar.params import preset
from octospar.studies.bench.pose import record


def residual_jacobian(settings, config, vehicle, delay) -> ca.Function:
    """(U, p) -> (r, dr/dU) of the full pose OCP."""
    res = pose_residual(settings, config, vehicle, delay)
    U, p = ca.MX.sym("U", res.size1_in(0)), ca.MX.sym("p", res.size1_in(1))
    r = res(U, p)
    return ca.Function("rj", [U, p], [r, ca.jacobian(r, U)])


@pytest.fixture(scope="module")
def recorded():
    """A 3 s spar worst-case x10 flight of the default preset: its controller, the problems it solved, and the
    residual's Jacobian."""
    ctl, problems = record(3.0, seed=10_201)
    return ctl, problems, residual_jacobian(ctl.settings, ctl.config, ctl.vehicle, ctl.delay)


def dense_step(rj, u0, p, lb, ub):
    """The box-constrained Gauss-Newton QP on the condensed problem, by CasADi's qrqp: its plan and r(u0)."""
    r, J = (np.array(v) for v in rj(u0, p))
    r = r.ravel()
    n = u0.size
    qp = ca.conic("qp", "qrqp", {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity(0, n)},
                  {"print_iter": False, "print_header": False, "print_info": False})  # fmt: skip
    return u0 + np.array(qp(h=J.T @ J, g=J.T @ r, lbx=lb - u0, ubx=ub - u0)["x"]).ravel(), r


def test_the_rti_is_the_exact_box_qp_step_of_the_full_ocp(recorded):
    ctl, problems, rj = recorded
    solver = ctl.horizon.solver
    assert solver.N == 40 and ctl.settings.Nc == 40 and ctl.settings.move_steps == 1  # all 40 moves free
    for p, u0 in problems[5::25]:
        u0 = np.clip(u0, solver.lb, solver.ub)
        plan, cost, passes, status = solver.iterate(u0, p)
        exact, r = dense_step(rj, u0, p, solver.lb, solver.ub)
        assert status == 0 and passes >= 1
        assert cost == pytest.approx(r @ r, rel=1e-10)  # the C rollout's cost is the residual's
        assert np.max(np.abs(plan - exact)) < 1e-7 * max(1.0, np.max(np.abs(exact - u0)))


def test_the_rti_is_exact_with_an_attitude_reference_too(recorded):
    """A yaw of 30 degrees about z turning at 0.3 rad/s, and a small roll: the reference's w and q[1:4] (the
    last 6 of each stage's 12) enter the C recursion as the residual's."""
    ctl, problems, rj = recorded
    solver = ctl.horizon.solver
    ref = np.zeros((40, 12))
    ref[:, 6:] = [0.0, 0.0, 0.3, 0.02, 0.0, math.sin(math.radians(15))]
    for p, u0 in problems[5::50]:
        p = ctl.layout.pack(p.copy(), ref=np.c_[ctl.layout.split(p)["ref"].reshape(40, 12)[:, :6], ref[:, 6:]].ravel())
        u0 = np.clip(u0, solver.lb, solver.ub)
        plan, cost, passes, status = solver.iterate(u0, p)
        exact, r = dense_step(rj, u0, p, solver.lb, solver.ub)
        assert status == 0 and np.max(np.abs(plan - u0)) > 0.1  # the attitude's step is a large one
        assert cost == pytest.approx(r @ r, rel=1e-10)
        assert np.max(np.abs(plan - exact)) < 1e-7 * max(1.0, np.max(np.abs(exact - u0)))


def test_tight_bounds_and_a_lost_rotor_are_honoured_exactly(recorded):
    ctl, problems, rj = recorded
    solver = ctl.horizon.solver
    p, u0 = problems[-1]
    lb, ub = solver.lb.copy(), solver.ub.copy()
    try:  # a tighter upper bound on every rotor and rotor 3 gone: many inputs on their bounds
        solver.ub = np.maximum(lb, np.minimum(ub, np.tile(np.median(u0.reshape(-1, 8), axis=0), 40) + 0.05))
        solver.lb = np.where(np.tile(np.arange(8) == 2, 40), 0.0, lb)
        solver.ub = np.where(np.tile(np.arange(8) == 2, 40), 0.0, solver.ub)
        u0 = np.clip(u0, solver.lb, solver.ub)
        solver.max_pass = 1
        assert solver.iterate(u0, p)[3] == 3  # one pass from all free cannot settle this active set
        solver.max_pass = 40
        plan, _, passes, status = solver.iterate(u0, p)  # from all free: no warm start
        exact, _ = dense_step(rj, u0, p, solver.lb, solver.ub)
        assert status == 0 and passes > 1
        assert np.all(plan.reshape(-1, 8)[:, 2] == 0.0) and np.all(plan <= solver.ub) and np.all(plan >= solver.lb)
        assert np.max(np.abs(plan - exact)) < 1e-6
    finally:
        solver.lb, solver.ub, solver.max_pass = lb, ub, 20


def test_a_non_finite_problem_is_reported_and_the_plan_kept(recorded):
    ctl, problems, _ = recorded
    p, u0 = problems[0]
    bad = p.copy()
    bad[0] = np.nan
    plan, info = ctl.horizon.solver.solve(u0, bad)
    assert info.status == "nonfinite" and not info.success and np.all(np.isfinite(plan))


def test_riccati_needs_every_move_free():
    with pytest.raises(InputError, match="solver riccati plans all Np = 40 moves free"):
        load_config({"pose_mpc": {"Nc": 4, "move_steps": 2}})
    cfg = load_config({"pose_mpc": {"Nc": 4, "move_steps": 2, "solver": "condensed"}})
    assert dataclasses.asdict(cfg.pose_mpc)["solver"] == "condensed"


def test_any_number_of_rotors():
    """A six-rotor vehicle (the default one without two of its rotors): the same exactness, its own sizes."""
    from octospar.control.pose import PoseController
    from octospar.design import vehicle_of
    from octospar.model.vehicle import VehicleModel

    cfg = preset("octospar")
    eight = vehicle_of(cfg)
    keep = next(list(c) for c in itertools.combinations(range(8), 6) if np.linalg.matrix_rank(eight.cam[:, c]) == 6)
    six = VehicleModel(**{**{f: getattr(eight, f) for f in eight.__dataclass_fields__},
                          "directions": eight.directions[:, keep], "positions_m": eight.positions_m[:, keep],
                          "cam": eight.cam[:, keep], "name": "six"})  # fmt: skip
    ctl = PoseController(cfg.belief(), six, cfg.simulation.dt_s)
    solver = ctl.horizon.solver
    assert solver.n == 6 and solver.lb.size == 6 * 40
    rng = np.random.default_rng(7)
    x = np.r_[0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    hover = ctl.horizon.plan[:6]
    p = ctl.layout.pack(ctl._p.copy(), x=x, f=hover, pending=np.tile(hover, 2), u_last=hover,
                        ref=np.tile([0, 0, 0, 0.05, 0.0, 0.0, *np.zeros(6)], 40), u_ff=np.tile(hover, 40))  # fmt: skip
    u0 = np.clip(np.tile(hover, 40) + 0.01 * rng.standard_normal(240), solver.lb, solver.ub)
    plan, cost, _, status = solver.iterate(u0, p)
    exact, rv = dense_step(residual_jacobian(ctl.settings, ctl.config, six, ctl.delay), u0, p, solver.lb, solver.ub)
    assert status == 0 and cost == pytest.approx(rv @ rv, rel=1e-10)
    assert np.max(np.abs(plan - exact)) < 1e-7 * max(1.0, np.max(np.abs(exact - u0)))

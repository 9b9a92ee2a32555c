"""The pose OCP's Riccati RTI (C) against the dense Gauss-Newton QP of the same linearisation."""

import ctypes
import dataclasses
import itertools
import math
import shutil

import casadi as ca
import numpy as np
import pytest

from octospar.api import load_config
from octospar.control.pose import pose_residual, rigid_step
from octospar.control.riccati import c_source, compile_source, lanes_source, step_jacobians
from octospar.errors import InputError
from octospar.model.codegen import build_library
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


def test_the_vector_form_of_a_function_is_its_scalar_form_lane_by_lane(tmp_path):
    """lanes_source on every operation a step uses: each lane of the vectors is CasADi's own number, bit for bit."""
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler")
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    out = ca.vertcat(2 * x[0] * y[1] + 3.5, x[1] ** 2 / y[0], -x[2] - x[0], (x[0] - y[1]) * x[1] / 7.0)
    fn = ca.Function("f", [x, y], [out, x[2] * y])
    c = tmp_path / "lanes.c"
    c.write_text("typedef double vd __attribute__((vector_size(16)));\n"  # two lanes, as without AVX
                 "static inline vd bc(double c) { vd r = {c, c}; return r; }\n" + lanes_source(fn) +
                 "void run(const double* a, double* r) {\n  vd x[3], y[2], o0[4], o1[2];\n"
                 "  for (int l = 0; l < 2; l++) {\n    for (int i = 0; i < 3; i++) x[i][l] = a[5 * l + i];\n"
                 "    for (int i = 0; i < 2; i++) y[i][l] = a[5 * l + 3 + i];\n  }\n  lin_lanes(x, y, o0, o1);\n"
                 "  for (int l = 0; l < 2; l++) {\n    for (int i = 0; i < 4; i++) r[6 * l + i] = o0[i][l];\n"
                 "    for (int i = 0; i < 2; i++) r[6 * l + 4 + i] = o1[i][l];\n  }\n}\n")  # fmt: skip
    assert build_library(cc, c, tmp_path / "tmp.so", tmp_path / "lanes.so", ("-O2", "-ffp-contract=off")) is None
    run = ctypes.CDLL(str(tmp_path / "lanes.so")).run
    a = np.random.default_rng(3).standard_normal(10)
    r = np.zeros(12)
    run(a.ctypes.data_as(ctypes.c_void_p), r.ctypes.data_as(ctypes.c_void_p))
    for lane in range(2):
        want = np.concatenate(
            [np.array(v).ravel() for v in fn(a[5 * lane : 5 * lane + 3], a[5 * lane + 3 : 5 * lane + 5])]
        )
        assert np.array_equal(r[6 * lane : 6 * lane + 6], want)
    with pytest.raises(ValueError, match="no vector form"):
        lanes_source(ca.Function("g", [x], [ca.sin(x)]))


def test_multiple_shooting_along_the_rollout_is_the_single_shooting_step(recorded):
    """The states of the guess's own rollout as the nodes (the stages linearised a vector of them at a time): the
    same QP as single shooting but for the nodes' quaternions normalised, so the same plan to rounding. Nodes
    moved off the rollout by 1e-6 leave gaps that the QP closes: its predicted states stay those of single
    shooting to well under the move (without the gaps they would be off by about 25 times it)."""
    ctl, problems, _ = recorded
    solver = ctl.horizon.solver
    step = rigid_step(ctl.config, ctl.vehicle, ctl.settings.sample_time_s)
    a, cam = solver.lag, solver.cam
    rng = np.random.default_rng(1)
    for p, u0 in problems[7::40]:
        u0 = np.clip(u0, solver.lb, solver.ub)
        v = ctl.layout.split(p)
        x, f, ext = v["x"], v["f"], v["wrench_ext"]

        def advance(x, f, u, ext=ext):
            f = a * f + (1 - a) * u  # the rotors' exact lag, then one step of the rigid body
            return np.array(step(x, cam @ f, ext)).ravel(), f

        for u in v["pending"].reshape(-1, 8):  # the dead time's commands
            x, f = advance(x, f, u)
        nodes = [x]  # the first row is not read
        for u in u0.reshape(-1, 8):
            x, f = advance(x, f, u)
            nodes.append(x)
        states = np.vstack(nodes)
        single, *_, status = solver.iterate(u0, p)
        predicted = solver._X.copy()
        multiple, *_, status_ms = solver.iterate(u0, p, states=states)
        assert status == status_ms == 0
        assert np.max(np.abs(multiple - single)) < 1e-9 * max(1.0, np.max(np.abs(single - u0)))
        moved = states + 1e-6 * rng.standard_normal(states.shape)
        assert solver.iterate(u0, p, states=moved)[3] == 0
        assert np.max(np.abs(solver._X[1:] - predicted[1:])) < 3e-6


def test_a_step_without_a_vector_form_is_linearised_lane_by_lane():
    """A step with a square root: its C falls back to the scalar function for each lane, and compiles."""
    if shutil.which("gcc") is None and shutil.which("cc") is None:
        pytest.skip("no C compiler")
    x, w, ext = ca.SX.sym("x", 13), ca.SX.sym("w", 6), ca.SX.sym("ext", 6)
    step = ca.Function("odd_step", [x, w, ext], [x + 0.01 * ca.sqrt(1 + x**2) * ca.sum1(w + ext)])
    source = c_source(step_jacobians(step), 6, 6, 1, 8)
    assert "#define LIN_LANES_SCALAR" in source and "lin_lanes(const vd* i0" not in source
    assert compile_source(source) is not None

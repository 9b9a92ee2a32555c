"""The peer of octospar's pose NMPC: the same OCP, the same problems, solved with acados (``make peer``).

Runs in the peer's venv (``.venv-peer``, Python 3.12, the ``comma-deps-acados`` wheel) and imports only
numpy, the casadi vendored there and acados. It reads the problems that
``python -m octospar.studies.bench.peer record`` saved, writes the model again in casadi (the rigid body of
``octospar.model.rigid_body.rhs``, RK4 with the rotors' body wrench held over the step, the rotors' first-order
lag), checks on a few problems that its cost of the recorded random plan equals octospar's to a relative 1e-9,
then solves every problem in flight order, each warm-started from its own shifted previous solution.

The formulation: the dead time's known commands are applied before the OCP, whose state is then
s = [x (13), f (8), u_prev (8)] (nx = 29, nu = 8) with discrete dynamics; NONLINEAR_LS on the residual
[v, p, w, q_1:3] (against the reference's, 12 per stage), u (against the feed-forward) and u - u_prev;
SQP_RTI, Gauss-Newton, HPIPM after partial condensing to 5 stages.

Usage: ``python bench/peer/acados_pose.py RECORDED.npz OUT.npz [--build DIR]`` with ACADOS_SOURCE_DIR,
ACADOS_PYTHON_INTERFACE_PATH, TERA_PATH and LD_LIBRARY_PATH set (``bench/peer/run.sh`` sets them).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

NX, NU = 29, 8


def rhs(x, fb, tb, c, few):
    """dx/dt of the 13-state rigid body [v, p, w, q] (octospar.model.rigid_body.rhs) [m/s^2, m/s, rad/s^2, 1/s]."""
    v, w, q = x[0:3], x[6:9], x[9:13]
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    R = ca.vertcat(
        ca.horzcat(q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q0 * q3), 2 * (q0 * q2 + q1 * q3)),
        ca.horzcat(2 * (q1 * q2 + q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q2 * q3 - q0 * q1)),
        ca.horzcat(2 * (q1 * q3 - q0 * q2), 2 * (q0 * q1 + q2 * q3), q0**2 - q1**2 - q2**2 + q3**2),
    )
    acc = (ca.mtimes(R, fb) + few) / c["mass"] - ca.vertcat(0, 0, c["gravity"]) - c["drag"] * v / c["mass"]
    J = ca.vertcat(*[float(i) for i in c["inertia"]])
    wdot = (tb - ca.cross(w, J * w)) / J
    p_, qq, r = w[0], w[1], w[2]
    qdot = 0.5 * ca.vertcat(-p_ * q1 - qq * q2 - r * q3, p_ * q0 + r * q2 - qq * q3, qq * q0 - r * q1 + p_ * q3,
                            r * q0 + qq * q1 - p_ * q2)  # fmt: skip
    return ca.vertcat(acc, v, wdot, qdot)


def step_function(c) -> ca.Function:
    """(x, f, u acting, ext) -> (x+, f+): the lag f+ = a f + (1 - a) u, then RK4 with CAM f+ held over T."""
    x, f, u, ext = ca.SX.sym("x", 13), ca.SX.sym("f", NU), ca.SX.sym("u", NU), ca.SX.sym("ext", 6)
    a, T = float(c["a"]), float(c["T"])
    f_next = a * f + (1 - a) * u
    w = ca.mtimes(ca.DM(c["CAM"]), f_next)

    def d(s):
        return rhs(s, w[:3], w[3:] + ext[3:], c, ext[:3])

    k1 = d(x)
    k2 = d(x + T / 2 * k1)
    k3 = d(x + T / 2 * k2)
    k4 = d(x + T * k3)
    return ca.Function("step", [x, f, u, ext], [x + T / 6 * (k1 + 2 * k2 + 2 * k3 + k4), f_next])


def model_functions(c):
    """The OCP's discrete dynamics (s, u, ext) -> s+ and stage output (s, u) -> y (28), and their symbols."""
    step = step_function(c)
    s, u, ext = ca.SX.sym("s", NX), ca.SX.sym("u", NU), ca.SX.sym("ext", 6)
    xn, fn = step(s[0:13], s[13:21], u, ext)
    s_next = ca.vertcat(xn, fn, u)
    y = ca.vertcat(s[0:9], s[10:13], u, u - s[21:29])
    return step, ca.Function("F", [s, u, ext], [s_next]), ca.Function("Y", [s, u], [y]), (s, u, ext, s_next, y)


def stage_targets(c, R: dict, i: int):
    """Problem i's initial state s0 (29, after the dead time), dead-time cost, yref (N, 28) and weights (N, 28)."""
    step, N, D = c["step"], int(c["N"]), int(c["delay"])
    sqrt_Q, ref = R["sqrt_Q"][i], R["ref"][i].reshape(N, -1)  # [v, p, w, q_1:3] per stage (older files: [v, p])
    ref = np.pad(ref, ((0, 0), (0, 12 - ref.shape[1])))
    x, f, ext = ca.DM(R["x"][i]), ca.DM(R["f"][i]), R["wrench_ext"][i]
    dead = 0.0
    for k in range(D):
        x, f = step(x, f, R["pending"][i][k * NU : (k + 1) * NU], ext)
        xa = np.asarray(x).ravel()
        e = sqrt_Q * (np.r_[xa[0:9], xa[10:13]] - ref[k])
        dead += float(e @ e)
    s0 = np.r_[np.asarray(x).ravel(), np.asarray(f).ravel(), R["u_last"][i]]
    yref = np.zeros((N, 28))
    yref[1 : N - D + 1, 0:12] = ref[D:N]  # stage j's state is x_{D+j}, the reference's row D + j - 1
    yref[:, 12:20] = R["u_ff"][i].reshape(N, NU)
    W = np.zeros((N, 28))
    W[1 : N - D + 1, 0:12] = sqrt_Q**2  # x_D is fixed; u_{N-D}.. move no state within the horizon
    W[:, 12:20], W[:, 20:28] = R["sqrt_R"][i][0] ** 2, R["sqrt_R_d"][i][0] ** 2
    return s0, dead, yref, W


def peer_cost(c, R: dict, i: int, U: np.ndarray) -> float:
    """Problem i's cost of the plan U (8 N) in this formulation: dead time, then the stages [-]."""
    s0, cost, yref, W = stage_targets(c, R, i)
    s, ext = ca.DM(s0), R["wrench_ext"][i]
    for j, u in enumerate(U.reshape(-1, NU)):
        e = np.asarray(c["Y"](s, u)).ravel() - yref[j]
        cost += float(e @ (W[j] * e))
        s = c["F"](s, u, ext)
    return cost


def check_costs(c, R: dict, count: int = 5) -> float:
    """The largest relative gap between this model's and octospar's cost of U_check on ``count`` problems."""
    n = len(R["p"])
    gaps = []
    for i in np.unique(np.linspace(0, n - 1, count).astype(int)):
        ours, theirs = peer_cost(c, R, int(i), R["U_check"][i]), float(R["cost_check"][i])
        gaps.append(abs(ours - theirs) / max(abs(theirs), 1e-300))
        print(f"  problem {i}: acados model {ours:.12e}, octospar {theirs:.12e}, rel. gap {gaps[-1]:.1e}")
    return max(gaps)


def build_solver(c, sym, build: Path):
    """The acados OCP solver (code generated and compiled into ``build``)."""
    from acados.acados_template import AcadosModel, AcadosOcp, AcadosOcpSolver

    s, u, ext, s_next, y = sym
    N = int(c["N"])
    m = AcadosModel()
    m.name, m.x, m.u, m.p, m.disc_dyn_expr, m.cost_y_expr = "octospar_pose", s, u, ext, s_next, y
    ocp = AcadosOcp()
    ocp.model, ocp.dims.N, ocp.parameter_values = m, N, np.zeros(6)
    ocp.cost.cost_type, ocp.cost.W, ocp.cost.yref = "NONLINEAR_LS", np.eye(28), np.zeros(28)
    ocp.constraints.idxbu, ocp.constraints.lbu, ocp.constraints.ubu = np.arange(NU), c["lb"], c["ub"]
    ocp.constraints.x0 = np.zeros(NX)
    o = ocp.solver_options
    o.tf, o.integrator_type, o.nlp_solver_type, o.hessian_approx = (
        N * float(c["T"]),
        "DISCRETE",
        "SQP_RTI",
        "GAUSS_NEWTON",
    )
    o.qp_solver, o.qp_solver_cond_N, o.print_level = "PARTIAL_CONDENSING_HPIPM", 5, 0
    o.ext_fun_compile_flags = "-O2"
    build.mkdir(parents=True, exist_ok=True)
    ocp.code_export_directory = str(build / "c_generated_code")
    t0 = time.perf_counter()
    solver = AcadosOcpSolver(ocp, json_file=str(build / "octospar_pose.json"), verbose=False)
    print(f"acados solver built in {time.perf_counter() - t0:.0f} s")
    return solver


def solve_all(c, R: dict, solver) -> dict[str, np.ndarray]:
    """Every problem in order, warm-started from the shifted previous solution: plans, times, QP iterations."""
    N, n = int(c["N"]), len(R["p"])
    out = {"plans": np.zeros((n, N * NU)), "time_tot_s": np.zeros(n), "wall_s": np.zeros(n),
           "qp_iter": np.zeros(n, dtype=int), "status": np.zeros(n, dtype=int)}  # fmt: skip
    W_set, U, X = None, R["u0"][0].reshape(N, NU), None  # the first guess: the flight's, rolled out
    for i in range(n):
        s0, _, yref, W = stage_targets(c, R, i)
        ext = R["wrench_ext"][i]
        if X is None:
            X = [s0]
            for u in U:
                X.append(np.asarray(c["F"](X[-1], u, ext)).ravel())
        X[0] = s0
        solver.set(0, "lbx", s0)
        solver.set(0, "ubx", s0)
        for j in range(N):
            solver.set(j, "p", ext)
            solver.cost_set(j, "yref", yref[j])
            if W_set is None or not np.array_equal(W_set[j], W[j]):
                solver.cost_set(j, "W", np.diag(W[j]))
            solver.set(j, "u", U[j])
            solver.set(j, "x", X[j])
        solver.set(N, "p", ext)
        solver.set(N, "x", X[N])
        W_set = W
        t0 = time.perf_counter()
        out["status"][i] = solver.solve()
        out["wall_s"][i] = time.perf_counter() - t0
        out["time_tot_s"][i] = float(solver.get_stats("time_tot")[0])
        out["qp_iter"][i] = int(np.asarray(solver.get_stats("qp_iter")).ravel()[-1])
        U_sol = np.array([solver.get(j, "u") for j in range(N)])
        X_sol = [solver.get(j, "x") for j in range(N + 1)]
        out["plans"][i] = U_sol.ravel()
        U = np.vstack([U_sol[1:], U_sol[-1:]])  # the next guess: this solution shifted by one stage
        X = X_sol[1:] + [np.asarray(c["F"](X_sol[-1], U_sol[-1], ext)).ravel()]
    return out


def main(argv: list[str] | None = None) -> int:
    """Check the model, build, solve every recorded problem and save plans and times; 1 if the check fails."""
    ap = argparse.ArgumentParser(description="acados on octospar's recorded pose OCPs")
    ap.add_argument("recorded")
    ap.add_argument("out")
    ap.add_argument("--build", default=None, help="where acados generates and compiles its solver")
    args = ap.parse_args(argv)
    R = dict(np.load(args.recorded))
    c = {k: R[k] for k in ("T", "a", "delay", "N", "mass", "inertia", "drag", "gravity", "CAM", "lb", "ub")}
    if int(c["delay"]) < 1 or len(R["u0"][0]) != int(c["N"]) * NU:
        print("peer: needs a dead time >= 1 sample and all N moves free (8 N inputs)", file=sys.stderr)
        return 1
    c["step"], c["F"], c["Y"], sym = model_functions(c)
    print("cost check (the recorded random plan's cost, this model against octospar's residual):")
    gap = check_costs(c, R)
    if not gap <= 1e-9:
        print(f"peer: the acados model's cost differs from octospar's by {gap:.2e} relative (> 1e-9); "
              "the two OCPs are not the same, nothing solved", file=sys.stderr)  # fmt: skip
        return 1
    print(f"cost check passed: largest relative gap {gap:.1e} <= 1e-9")
    solver = build_solver(c, sym, Path(args.build or Path(args.out).with_suffix("").as_posix() + "_build"))
    out = solve_all(c, R, solver)
    np.savez(args.out, **out, formulation="SQP_RTI GN, disc. dyn., NONLINEAR_LS, HPIPM partial cond. N=5",
             cost_check_gap=gap)  # fmt: skip
    print(
        f"{len(R['p'])} problems solved, {int(np.sum(out['status'] != 0))} with a non-zero status, "
        f"time_tot p50 {np.median(out['time_tot_s']) * 1e3:.3f} ms -> {args.out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

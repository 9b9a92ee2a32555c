"""A peer benchmark of the pose NMPC against acados on the problems it solved in flight (``make peer``).

:func:`record` flies the default preset through the worst case x10 in the spar and saves every pose OCP
the controller was given, with the OCP's constants, octospar's own plan and solve time for each, and a
random input sequence with its cost, by which the peer checks its model. The peer
(``bench/peer/acados_pose.py``, in a venv of its own) solves the same problems in the same order with
acados; :func:`compare` evaluates both sides' plans in the full OCP with octospar's residual and prints
one table. See ``docs/peer.md``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from octospar.control.pose import pose_residual
from octospar.studies.bench import pose

#: how each side solves the OCP (one real-time iteration of Gauss-Newton SQP per solve on both)
FORMULATIONS = {
    "octospar": "RiccatiRTI: GN RTI, 40 free moves, Riccati in C, exact box QP",
    "acados": "SQP_RTI GN, discrete dyn., NONLINEAR_LS, HPIPM partial cond. N=5",
}


def record(path: str | Path, duration_s: float = 20.0, seed: int = 0) -> dict[str, Any]:
    """Fly the default preset and save every pose OCP its controller solved to the .npz ``path``.

    Parameters
    ----------
    path
        The .npz written: the OCP's constants (``T`` [s], ``tau`` [s], ``a`` [-], ``delay`` [samples],
        ``N``, ``mass`` [kg], ``inertia`` [kg m^2], ``drag`` [N s/m], ``gravity`` [m/s^2], ``CAM`` (6, 8),
        ``lb``/``ub`` (8,) [N]); per problem (rows): ``p`` and its parts by name (``x``, ``f``, ``pending``,
        ``u_last``, ``wrench_ext``, ``ref`` (12 per stage: [v, p, w, q[1:4]]), ``u_ff``, ``sqrt_Q``, ``sqrt_R``,
        ``sqrt_R_d``), the warm start ``u0`` [N], octospar's plan ``octo_plan`` [N] and solve time
        ``octo_time_s`` [s], ``octo_status``, a random plan within the bounds ``U_check`` [N] and its cost
        ``cost_check`` [-]; ``residual``: the OCP residual (U, p) -> r, serialised (CasADi).
    duration_s
        Flight time [s] (the controller solves at 100 Hz).
    seed
        The flight's seed; also seeds ``U_check``.

    Returns
    -------
    dict
        ``problems``, ``path`` and ``replay_max_N`` [N]: the largest difference between a re-solved plan,
        shifted, and the warm start the flight gave the next solve (0: the replay is the flight's).
    """
    ctl, problems = pose.record(duration_s, seed)
    solver = ctl.horizon.solver
    n, N, v = ctl.vehicle.n_rotors, ctl.settings.Np, ctl.config.vehicle
    P = np.array([p for p, _ in problems])
    U0 = np.array([u for _, u in problems])
    lb, ub = np.asarray(solver.lb).reshape(N, n), np.asarray(solver.ub).reshape(N, n)
    if not (np.all(lb == lb[0]) and np.all(ub == ub[0])):
        raise RuntimeError("the rotor bounds changed in flight (a rotor fault?); the peer assumes constant bounds")
    plans, times, status = _resolve(solver, P, U0)
    residual = pose_residual(ctl.settings, ctl.config, ctl.vehicle, ctl.delay)
    rng = np.random.default_rng(seed)
    U_check = rng.uniform(np.tile(lb[0], N), np.tile(ub[0], N), size=(len(P), n * N))
    cost_check = np.array([_cost(residual, U, p) for U, p in zip(U_check, P)])
    tau = ctl.config.rotor.time_constant_s
    T = ctl.settings.sample_time_s
    arrays: dict[str, Any] = {k: np.array([ctl.layout.split(p)[k] for p in P]) for k in ctl.layout.slices}
    arrays.update(T=T, tau=tau, a=math.exp(-T / tau), delay=ctl.delay, N=N, mass=v.mass_kg,
                  inertia=np.asarray(v.inertia_kg_m2, dtype=float), drag=v.drag_N_s_m, gravity=v.gravity_m_s2,
                  CAM=np.asarray(ctl.vehicle.cam, dtype=float), lb=lb[0], ub=ub[0], p=P, u0=U0, octo_plan=plans,
                  octo_time_s=times, octo_status=status, U_check=U_check, cost_check=cost_check,
                  residual=np.array(residual.serialize()))  # fmt: skip
    np.savez(path, **arrays)
    shifted = np.concatenate([plans[:-1, n:], plans[:-1, -n:]], axis=1)
    return {"problems": len(P), "path": str(path), "replay_max_N": float(np.max(np.abs(shifted - U0[1:]), initial=0))}


def _resolve(solver, P: np.ndarray, U0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """octospar's solver on every problem in flight order from its warm start: plans [N], times [s], statuses."""
    solver.reset()  # the active set and predicted states the flight started from
    out = [solver.solve(u0, p) for p, u0 in zip(P, U0)]
    return (np.array([U for U, _ in out]), np.array([i.solve_time_s for _, i in out]),
            np.array([i.status for _, i in out]))  # fmt: skip


def _cost(residual: ca.Function, U: np.ndarray, p: np.ndarray) -> float:
    """||r(U, p)||^2, the OCP's cost [-]."""
    r = np.asarray(residual(U, p)).ravel()
    return float(r @ r)


def compare(recorded: str | Path, peer_results: str | Path) -> dict[str, Any]:
    """Both sides' solve times and plan costs on the recorded problems; prints one table.

    Parameters
    ----------
    recorded
        The .npz of :func:`record`.
    peer_results
        The peer's .npz (``bench/peer/acados_pose.py``): ``plans`` (problems, 8 N) [N], ``time_tot_s`` [s]
        (acados's own timer), ``wall_s`` [s] (around its Python call), ``qp_iter``, ``status``.

    Returns
    -------
    dict
        ``problems``; per side (``octospar``, ``acados``): ``formulation``, ``p50_ms``/``p99_ms`` [ms] per solve,
        ``cost_ratio_p50``/``p10``/``p90`` [-] (its plan's cost over acados's plan's, in octospar's residual),
        ``failures``, ``bound_violation_max_N`` [N]; acados also ``wall_p50_ms`` [ms] and ``qp_iter_p50``.
    """
    rec, peer = np.load(recorded), np.load(peer_results)
    residual = ca.Function.deserialize(str(rec["residual"]))
    P, lb, ub, N = rec["p"], rec["lb"], rec["ub"], int(rec["N"])
    plans = {"octospar": rec["octo_plan"], "acados": peer["plans"]}
    times = {"octospar": rec["octo_time_s"], "acados": peer["time_tot_s"]}
    fails = {"octospar": int(np.sum(~np.isin(rec["octo_status"], ["ok", "max_iter"]))),
             "acados": int(np.sum(peer["status"] != 0))}  # fmt: skip
    cost = {k: np.array([_cost(residual, U, p) for U, p in zip(plans[k], P)]) for k in plans}
    out: dict[str, Any] = {"problems": len(P)}
    for k in plans:
        ratio = cost[k] / cost["acados"]
        viol = np.maximum(np.tile(lb, N) - plans[k], plans[k] - np.tile(ub, N)).max()
        out[k] = {"formulation": FORMULATIONS[k], "p50_ms": float(np.median(times[k]) * 1e3),
                  "p99_ms": float(np.percentile(times[k], 99) * 1e3), "cost_ratio_p50": float(np.median(ratio)),
                  "cost_ratio_p10": float(np.percentile(ratio, 10)), "cost_ratio_p90": float(np.percentile(ratio, 90)),
                  "failures": fails[k], "bound_violation_max_N": float(max(viol, 0.0))}  # fmt: skip
    out["acados"].update(wall_p50_ms=float(np.median(peer["wall_s"]) * 1e3),
                         qp_iter_p50=float(np.median(peer["qp_iter"])))  # fmt: skip
    print(_table(out))
    return out


def _table(out: dict[str, Any]) -> str:
    """The comparison as a Markdown table, with a note on the clocks."""
    rows = [f"{out['problems']} pose OCPs (worst case x10, spar, default preset), in flight order", "",
            "| solver | formulation | p50 [ms] | p99 [ms] | plan cost / acados's: p50 (p10, p90) | failures |",
            "|---|---|---|---|---|---|"]  # fmt: skip
    for k in ("octospar", "acados"):
        r = out[k]
        rows.append(f"| {k} | {r['formulation']} | {r['p50_ms']:.3f} | {r['p99_ms']:.3f} | {r['cost_ratio_p50']:.6f} "
                    f"({r['cost_ratio_p10']:.6f}, {r['cost_ratio_p90']:.6f}) | {r['failures']} |")  # fmt: skip
    a = out["acados"]
    rows += ["", f"octospar: wall time of its solve() in Python; acados: its time_tot (wall around the Python call: "
             f"p50 {a['wall_p50_ms']:.3f} ms); acados QP iterations p50 {a['qp_iter_p50']:g}; largest bound "
             f"violation: octospar {out['octospar']['bound_violation_max_N']:.2e} N, acados "
             f"{a['bound_violation_max_N']:.2e} N"]  # fmt: skip
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> None:
    """``python -m octospar.studies.bench.peer record OUT.npz [--duration S] [--seed K]`` or
    ``... compare RECORDED.npz PEER.npz [--json OUT.json]``."""
    ap = argparse.ArgumentParser(
        prog="python -m octospar.studies.bench.peer", description=(__doc__ or "").split("\n")[0]
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record", help="fly and save the pose OCPs")
    r.add_argument("out")
    r.add_argument("--duration", type=float, default=20.0, help="flight time [s]")
    r.add_argument("--seed", type=int, default=0)
    c = sub.add_parser("compare", help="compare octospar's plans and times with the peer's")
    c.add_argument("recorded")
    c.add_argument("peer")
    c.add_argument("--json", default=None, help="also write the numbers here")
    args = ap.parse_args(argv)
    if args.cmd == "record":
        print(json.dumps(record(args.out, args.duration, args.seed)))
        return
    result = compare(args.recorded, args.peer)
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()

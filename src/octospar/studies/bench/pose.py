"""Benchmark of the pose NMPC's solver on recorded problems: all moves free against the blocked moves."""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import casadi as ca
import numpy as np

from octospar.control.mpc import held_inputs
from octospar.control.pose import PoseController, pose_residual
from octospar.params import preset
from octospar.studies.bench.closed_loop import RecordingSolver
from octospar.studies.flights import fly

#: the formulation before issue 25: four moves of 20 ms, condensed single-shooting Gauss-Newton
BLOCKED: dict[str, Any] = {"Nc": 4, "move_steps": 2, "solver": "condensed"}


def record(duration_s: float, seed: int = 0) -> tuple[PoseController, list[tuple[np.ndarray, np.ndarray]]]:
    """Every (p, u0) the default preset's pose NMPC solves in a spar worst-case x10 flight of ``duration_s`` [s],
    and its controller (its own solver back in place)."""
    rec: dict[str, Any] = {}

    def instrument(loop) -> None:
        rec["ctl"] = loop.controller
        rec["solver"] = loop.controller.horizon.solver = RecordingSolver(loop.controller.horizon.solver)

    fly(preset("octospar"), "worst-case", disturbance=10, duration_s=duration_s, geometry="spar", seed=seed,
        instrument=instrument)  # fmt: skip
    rec["ctl"].horizon.solver = rec["solver"].solver
    return rec["ctl"], rec["solver"].problems


def full_cost(ctl: PoseController) -> ca.Function:
    """(U of N free moves, p) -> the full OCP's cost ||r||^2."""
    s = dataclasses.replace(ctl.settings, Nc=ctl.settings.Np, move_steps=1)
    res = pose_residual(s, ctl.config, ctl.vehicle, ctl.delay)
    U, p = ca.MX.sym("U", res.size1_in(0)), ca.MX.sym("p", res.size1_in(1))
    r = res(U, p)
    return ca.Function("cost", [U, p], [ca.dot(r, r)])


def _blocked_to_free(U: np.ndarray, n: int, Nc: int, move_steps: int, Np: int) -> np.ndarray:
    return np.concatenate([np.asarray(held_inputs(U, k // move_steps, n, Nc)) for k in range(Np)])


def mpc_pose_case(duration_s: float = 20.0, repeats: int = 3, compiled_blocked: bool = True) -> dict[str, Any]:
    """The pose NMPC on the problems of a ``duration_s`` [s] spar worst-case x10 flight, solved again.

    ``compiled_blocked`` False runs the blocked formulation on CasADi's virtual machine (its plans are the
    same, its times are not comparable), which spares the quick bench its 1-3 minute compile.

    Returns
    -------
    dict
        ``free_moves``, ``decision_variables``; ``p50_ms``/``p99_ms`` of one solve (medians over ``repeats``
        passes over the problems), ``active_set_passes`` (how many Riccati recursions solves took), and the
        previous formulation (:data:`BLOCKED`, warm-started from its own shifted plans) on the same problems:
        its ``p50_ms``/``p99_ms`` and ``plan_cost_ratio`` (its plan's cost in the full OCP over the free
        plan's: median, p10, p90).
    """
    ctl, problems = record(duration_s)
    solver = ctl.horizon.solver
    cost = full_cost(ctl)
    n, s = ctl.vehicle.n_rotors, ctl.settings
    sim = dataclasses.replace(ctl.config.simulation, compiled=compiled_blocked)
    blocked = PoseController(dataclasses.replace(ctl.config, pose_mpc=dataclasses.replace(s, **BLOCKED), simulation=sim),
                             ctl.vehicle, ctl.tick_s)  # fmt: skip
    bs = blocked.settings
    ours: list[list[float]] = []
    theirs: list[list[float]] = []
    ratios: list[float] = []
    passes: list[int] = []
    for rep in range(repeats):
        solver.reset()  # each pass replays the flight from its first solve
        times, times_b = [], []
        plan_b = np.tile(np.asarray(blocked.horizon.plan[:n]), bs.Nc)
        for i, (p, u0) in enumerate(problems):
            t0 = time.perf_counter()
            plan, info = solver.solve(u0, p)
            times.append(time.perf_counter() - t0)
            if i % bs.move_steps == 0 and i:  # the blocked plan shifts one move every move_steps solves
                plan_b = np.concatenate([plan_b[n:], plan_b[-n:]])
            t0 = time.perf_counter()
            plan_b, _ = blocked.horizon.solver.solve(plan_b, p)
            times_b.append(time.perf_counter() - t0)
            if rep == 0:
                passes.append(solver.passes[-1])
                free_b = _blocked_to_free(plan_b, n, bs.Nc, bs.move_steps, s.Np)
                ratios.append(float(cost(free_b, p)) / float(cost(plan, p)))
        ours.append(times)
        theirs.append(times_b)
    q = lambda ts, pct: float(np.median([np.percentile(t, pct) for t in ts]) * 1e3)  # noqa: E731
    return {
        "free_moves": s.Np,
        "decision_variables": n * s.Np,
        "problems": len(problems),
        "p50_ms": q(ours, 50),
        "p99_ms": q(ours, 99),
        "active_set_passes": {str(k): int(v) for k, v in enumerate(np.bincount(passes)) if v},
        "blocked": {
            "compiled": compiled_blocked,
            "moves": bs.Nc,
            "move_steps": bs.move_steps,
            "p50_ms": q(theirs, 50),
            "p99_ms": q(theirs, 99),
            "plan_cost_ratio": {
                k: float(np.percentile(ratios, v)) for k, v in (("p10", 10), ("median", 50), ("p90", 90))
            },
        },
    }

"""Benchmarks of the closed loop: MPC solve times, the SLSQP baseline, real-time factor, new weights."""

from __future__ import annotations

import dataclasses
import time
from typing import Any, cast

import numpy as np

from octospar.control.slsqp import FMINCON_DEFAULTS, STRICT, StopRule, solve_slsqp
from octospar.model.codegen import cache_dir
from octospar.params import preset
from octospar.studies.bench.source import config_of
from octospar.studies.flights import fly


class RecordingSolver:
    """Wraps an MPC's solver and keeps every problem it is given (parameters, warm start)."""

    def __init__(self, solver):
        self.solver = solver
        self.problems: list[tuple[np.ndarray, np.ndarray]] = []

    def solve(self, u0, p):
        """Record, then solve."""
        self.problems.append((np.array(p, copy=True), np.array(u0, copy=True)))
        return self.solver.solve(u0, p)

    def __getattr__(self, name):
        return getattr(self.solver, name)


def flight_case(preset_name: str, duration_s: float, n_slsqp: int, controller: str | None = None,
                geometry: str | None = None) -> dict[str, Any]:  # fmt: skip
    """Worst case x10 on ``preset_name`` (a preset or a config file): MPC p50/p99, real-time factor and
    (``n_slsqp`` > 0, a cascade's attitude NMPC) the SLSQP comparison (:func:`slsqp_comparison` on
    ``n_slsqp`` of the flight's attitude problems)."""
    cfg = config_of(preset_name)
    if controller is not None:
        cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, controller=cast(Any, controller)))
    fly(cfg, "worst-case", disturbance=10, duration_s=1.0, geometry=geometry)  # build and compile once
    n_slsqp = n_slsqp if cfg.loop.controller == "cascade" else 0  # the pose NMPC has no attitude OCP
    recorder: dict[str, RecordingSolver] = {}

    def instrument(loop) -> None:
        h = loop.controller.att.horizon
        recorder["att"] = h.solver = RecordingSolver(h.solver)

    f = fly(cfg, "worst-case", disturbance=10, duration_s=duration_s, geometry=geometry,
            instrument=instrument if n_slsqp > 0 else None)  # fmt: skip
    m = f.metrics
    out: dict[str, Any] = {
        "preset": preset_name,
        "controller": cfg.loop.controller,
        "geometry": cfg.blade.geometry if geometry is None else geometry,
        "mpc_att": m["mpc_att"],
        "mpc_pos": m["mpc_pos"],
        "mpc_pose": m["mpc_pose"],
        "realtime_factor": m["realtime_factor"],
        "flight": {k: m[k] for k in ("sim_time_s", "wall_time_s", "collided", "distance_m")},
    }
    if n_slsqp > 0:
        att, rec = f.loop.controller.att, recorder["att"]
        problems = rec.problems[:: max(1, len(rec.problems) // n_slsqp)][:n_slsqp]
        out.update(slsqp_comparison(att, rec.solver, problems, cfg.vehicle.inertia_kg_m2))
    return out


def slsqp_comparison(att, solver, problems: list[tuple[np.ndarray, np.ndarray]], inertia) -> dict[str, Any]:
    """octospar's SQP against SLSQP on the same attitude problems, each solve timed alone.

    SLSQP runs twice per problem: at fmincon's defaults (where the thesis stopped; the headline)
    and to near machine precision (the baseline before). Beside each time, the cost it reached
    against octospar's on the same problem.

    Parameters
    ----------
    att
        The attitude NMPC flown (its settings, rotor model and bounds define the problem).
    solver
        Its Gauss-Newton SQP (unwrapped), re-run on each problem from the same warm start.
    problems
        (parameters, warm start) pairs recorded in flight.
    inertia
        Principal inertia (I_xx, I_yy, I_zz) [kg m^2].

    Returns
    -------
    dict
        ``slsqp_att``: ``problems``, ``octospar_p50_ms`` [ms], ``octospar_max_iter`` and per stop rule
        (``fmincon_defaults``, ``strict``) its ``ftol``, ``max_iter``, ``p50_ms`` [ms], ``iterations_p50``,
        ``failures`` and ``cost_gap_p50`` / ``cost_gap_max`` [-]: (SLSQP's cost - octospar's) / octospar's
        (above 0: octospar's plan is the cheaper one); ``speedup_vs_slsqp`` [-] (median SLSQP time at
        fmincon's defaults over octospar's) with ``cost_gap_vs_slsqp`` [-] (its median gap) beside it,
        and ``speedup_vs_slsqp_strict`` [-].
    """
    ours, costs = [], []
    for p, guess in problems:
        _, info = solver.solve(guess, p)
        ours.append(info.solve_time_s)
        costs.append(info.cost)
    out: dict[str, Any] = {"problems": len(problems), "octospar_p50_ms": float(np.median(ours) * 1e3),
                           "octospar_max_iter": int(att.settings.max_iter)}  # fmt: skip
    for name, rule in (("fmincon_defaults", FMINCON_DEFAULTS), ("strict", STRICT)):
        out[name] = _slsqp_runs(att, problems, inertia, rule, costs)
    ms = out["octospar_p50_ms"]
    return {
        "slsqp_att": out,
        "speedup_vs_slsqp": out["fmincon_defaults"]["p50_ms"] / ms,
        "cost_gap_vs_slsqp": out["fmincon_defaults"]["cost_gap_p50"],
        "speedup_vs_slsqp_strict": out["strict"]["p50_ms"] / ms,
    }


def _slsqp_runs(att, problems, inertia, rule: StopRule, ours: list[float]) -> dict[str, Any]:
    """SLSQP by ``rule`` on each problem: median time [ms] and iterations, failures, cost gap to ``ours``."""
    runs = [solve_slsqp(att, p, guess, inertia, rule) for p, guess in problems]
    gaps = [(r.cost - c) / max(abs(c), 1e-12) for r, c in zip(runs, ours, strict=True)]
    return {"ftol": rule.ftol, "max_iter": rule.max_iter, "p50_ms": float(np.median([r.seconds for r in runs]) * 1e3),
            "iterations_p50": float(np.median([r.iterations for r in runs])),
            "failures": sum(not r.success for r in runs),
            "cost_gap_p50": float(np.median(gaps)), "cost_gap_max": float(np.max(gaps))}  # fmt: skip


def _cache_files() -> int:
    return sum(1 for _ in cache_dir("mpc").parent.rglob("*.so"))


def new_weights_case(duration_s: float) -> dict[str, Any]:
    """Wall time of a flight with weights flown before against one with weights never flown, and
    whether the second compiled anything (the compile cache's file count)."""
    cfg = preset("matched")
    fly(cfg, "stabilization", duration_s=0.2)  # known weights: built (and compiled) here
    t0 = time.perf_counter()
    fly(cfg, "stabilization", duration_s=duration_s)
    known = time.perf_counter() - t0
    before = _cache_files()
    # weights no preset has; before the weights became runtime parameters every new set compiled
    new = dataclasses.replace(cfg.attitude_mpc, Q_q=10**4.4321, Q_w=10**1.234, R=10**2.5678)
    cfg_new = dataclasses.replace(cfg, attitude_mpc=new)
    t0 = time.perf_counter()
    fly(cfg_new, "stabilization", duration_s=duration_s)
    fresh = time.perf_counter() - t0
    return {"flight_s": duration_s, "known_weights_wall_s": known, "new_weights_wall_s": fresh,
            "compiled_libraries_added": _cache_files() - before}  # fmt: skip

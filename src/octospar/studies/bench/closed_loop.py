"""Benchmarks of the closed loop: MPC solve times, the SLSQP baseline, real-time factor, new weights."""

from __future__ import annotations

import dataclasses
import time
from typing import Any, cast

import numpy as np

from octospar.control.slsqp import solve_slsqp
from octospar.model.codegen import cache_dir
from octospar.params import preset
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
    """Worst case x10: MPC p50/p99, real-time factor and (``n_slsqp`` > 0) the SLSQP comparison."""
    cfg = preset(preset_name)
    if controller is not None:
        cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, controller=cast(Any, controller)))
    fly(cfg, "worst-case", disturbance=10, duration_s=1.0, geometry=geometry)  # build and compile once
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
        ours, theirs, gaps = [], [], []
        for p, guess in problems:
            _, info = rec.solver.solve(guess, p)
            _, cost, t = solve_slsqp(att, p, guess, cfg.vehicle.inertia_kg_m2)
            ours.append(info.solve_time_s)
            theirs.append(t)
            gaps.append((info.cost - cost) / max(abs(cost), 1e-12))
        out["slsqp_att"] = {"p50_ms": float(np.median(theirs) * 1e3), "problems": len(problems),
                            "octospar_same_problems_p50_ms": float(np.median(ours) * 1e3),
                            "median_relative_cost_gap": float(np.median(gaps))}  # fmt: skip
        out["speedup_vs_slsqp"] = float(np.median(theirs) / np.median(ours))
    return out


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

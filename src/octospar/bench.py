"""Benchmarks (``octospar bench`` / ``make bench``): timings printed as JSON, never asserted.

Each case runs in a fresh Python process so its peak resident memory (``ru_maxrss``) is its
own; times are medians over repeats, measured around the search only.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
from typing import Any

_CASE = r"""
import json, resource, sys, time, dataclasses
from octospar.params import preset
from octospar.design import search
levels, prefilter, repeats = int(sys.argv[1]), sys.argv[2] == "1", int(sys.argv[3])
cfg = preset("thesis")
settings = dataclasses.replace(cfg.design, levels=levels, prefilter=prefilter)
times = []
for _ in range(repeats):
    t0 = time.perf_counter()
    r = search(cfg.vehicle, cfg.rotor, settings)
    times.append(time.perf_counter() - t0)
print(json.dumps({"times_s": times, "candidates": r.counts.candidates, "feasible": r.counts.feasible,
                  "objective": r.objective, "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


_PLANT = r"""
import dataclasses, json, sys, time
import numpy as np
from octospar.params import preset
from octospar.sim.openloop import run_openloop
compiled, repeats = sys.argv[1] == "1", int(sys.argv[2])
cfg = preset("thesis")
# rotor model, random torques (x1) and ground effect all on; walls off and the ground-effect
# factor capped so that the tumbling open-loop vehicle flies the whole minute (the cost of a
# step does not depend on these values).
cfg = dataclasses.replace(
    cfg,
    simulation=dataclasses.replace(cfg.simulation, compiled=compiled, collisions=False),
    ground_effect=dataclasses.replace(cfg.ground_effect, max_factor=2.0),
)
run_openloop(cfg, (0,) * 6, duration_s=1.0, y0=24.0)  # build (and compile) once
times, steps = [], 0
for seed in range(repeats):
    r = run_openloop(cfg, (0,) * 6, duration_s=60.0, y0=24.0, seed=seed)
    times.append(r.info["wall_time_s"])
    steps = len(r.t) - 1
    assert not r.events, r.events
print(json.dumps({"times_s": times, "steps": steps, "compiled": r.info["compiled"],
                  "steps_per_s": steps / sorted(times)[len(times) // 2]}))
"""


_ESTIMATION = r"""
import json, sys, time
import numpy as np
from octospar.params import preset
from octospar.estimation import AKF, UKF
from octospar.sim.simulator import vehicle_cam
n = int(sys.argv[1])
cfg = preset("thesis")
cam = vehicle_cam(cfg.vehicle, cfg.rotor, cfg.design)
rng = np.random.default_rng(0)
out = {}
for compiled in (True, False):
    x0 = np.array([0, 24.75, 0, 1, 0, 0, 0.0])
    ukf = UKF(cfg.ukf, cfg.vehicle, 0.01, x0, compiled=compiled)
    akf = AKF(cfg.akf, cfg.vehicle, cfg.rotor, cam, 0.01, f0=np.ones(8), compiled=compiled)
    v, w, F = rng.normal(size=(3, 3)) * 0.05
    F = F + np.array([0, 0.01, 8.25])
    z = x0 + rng.normal(size=7) * 0.02
    q, f = np.array([1.0, 0, 0, 0]), np.ones(8)
    tu, ta = [], []
    for _ in range(n):
        t0 = time.perf_counter(); ukf.predict(v, w, F); ukf.update(z); tu.append(time.perf_counter() - t0)
        t0 = time.perf_counter(); akf.step(q, f, 0.0, 0.0); ta.append(time.perf_counter() - t0)
    key = "compiled" if compiled else "numpy"
    out[f"ukf_{key}_p50_us"] = float(np.median(tu) * 1e6)
    out[f"akf_{key}_p50_us"] = float(np.median(ta) * 1e6)
print(json.dumps(out))
"""


_FLIGHT = r"""
import json, sys
import numpy as np
from octospar.params import preset
from octospar.sim.flights import fly
from octospar.control.slsqp import solve_slsqp
duration, n_slsqp = float(sys.argv[1]), int(sys.argv[2])
cfg = preset("thesis")
fly(cfg, "worst-case", disturbance=10, duration_s=1.0)  # build and compile once
f = fly(cfg, "worst-case", disturbance=10, duration_s=duration, record_problems=True)
m = f.metrics
att = f.controller.att
problems = att.horizon.record[:: max(1, len(att.horizon.record) // n_slsqp)][:n_slsqp]
ours, theirs, gaps = [], [], []
for p, guess in problems:
    _, info = att.horizon.solver.solve(guess, p)
    _, cost, t = solve_slsqp(att, p, guess, cfg.vehicle.inertia_kg_m2)
    ours.append(info.solve_time_s); theirs.append(t); gaps.append((info.cost - cost) / max(abs(cost), 1e-12))
print(json.dumps({
    "mpc_att": {k: m["mpc_att"][k] for k in ("p50_ms", "p99_ms", "max_ms", "calls", "failures")},
    "mpc_pos": {k: m["mpc_pos"][k] for k in ("p50_ms", "p99_ms", "max_ms", "calls", "failures")},
    "slsqp_att": {"p50_ms": float(np.median(theirs) * 1e3), "problems": len(problems),
                  "octospar_same_problems_p50_ms": float(np.median(ours) * 1e3),
                  "median_relative_cost_gap": float(np.median(gaps))},
    "speedup_vs_slsqp": float(np.median(theirs) / np.median(ours)),
    "realtime_factor_worst_case": m["realtime_factor"],
    "worst_case_flight": {"sim_time_s": m["sim_time_s"], "wall_time_s": m["wall_time_s"], "collided": m["collided"],
                          "distance_m": m["distance_m"]},
}))
"""


def _run(script: str, *args: str) -> dict[str, Any]:
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", script, *args], capture_output=True, text=True, check=True, env=env)
    return json.loads(out.stdout)


def _plant(compiled: bool, repeats: int) -> dict[str, Any]:
    data = _run(_PLANT, "1" if compiled else "0", str(repeats))
    times = data.pop("times_s")
    return {"flight_s": 60.0, "median_s": statistics.median(times), "repeats": len(times), **data}


def _case(levels: int, prefilter: bool, repeats: int) -> dict[str, Any]:
    data = _run(_CASE, str(levels), "1" if prefilter else "0", str(repeats))
    times = data.pop("times_s")
    return {"median_s": statistics.median(times), "min_s": min(times), "repeats": len(times), **data}


def run(quick: bool = False) -> dict[str, Any]:
    """Run the benchmarks; ``quick`` runs each case once and skips the slowest ones."""
    r5, r7 = (1, 1) if quick else (15, 5)
    results: dict[str, Any] = {
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(), "threads": 1},
        "design_5_levels": _case(5, True, r5),
        "design_7_levels": _case(7, True, r7),
        "design_5_levels_exhaustive": _case(5, False, r5 if quick else 5),
    }
    results["plant_60s_compiled"] = _plant(True, 1 if quick else 5)
    results["estimation"] = _run(_ESTIMATION, "500" if quick else "10000")
    results.update(_run(_FLIGHT, "3" if quick else "60", "5" if quick else "50"))
    if not quick:
        results["design_7_levels_exhaustive"] = _case(7, False, 1)
        results["plant_60s_casadi_vm"] = _plant(False, 3)
    return results

"""Benchmarks (``octospar bench`` / ``make bench``): timings printed as JSON, never asserted.

Each case is a function in one of this package's modules; :func:`run` calls every case in a
fresh Python process pinned to one BLAS thread (``python -m octospar.studies.bench CASE ARGS``),
so its peak resident memory (``ru_maxrss``) is its own. Times are medians over repeats.
:func:`run_config` times a config file of one's own in the cases that time one config.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from octospar.studies.bench import campaign, closed_loop, design, estimation, export_c, machine, plant, pose, tuning

CASES: dict[str, Callable[..., dict[str, Any]]] = {
    "design": design.search_case,
    "plant": plant.plant_case,
    "estimation": estimation.filters_case,
    "flight": closed_loop.flight_case,
    "new_weights": closed_loop.new_weights_case,
    "mpc_pose": pose.mpc_pose_case,
    "export_c": export_c.export_c_case,
    "export_pose": export_c.export_pose_case,
    "campaign": campaign.campaign_case,
    "tuning": tuning.tuning_case,
    "machine": machine.machine_case,
}


def in_subprocess(case: str, *args: Any) -> dict[str, Any]:
    """Run one case in a fresh single-threaded process; returns its JSON."""
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    cmd = [sys.executable, "-m", "octospar.studies.bench", case, json.dumps(list(args))]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _machine() -> dict[str, Any]:
    return {"python": platform.python_version(), "cpus": os.cpu_count(), "threads": 1}


def run(quick: bool = False, config: str | Path | None = None) -> dict[str, Any]:
    """Run the benchmarks; ``quick`` runs each case once and skips the slowest ones.

    Parameters
    ----------
    quick
        One repeat per case, short flights, the slowest cases left out.
    config
        A config file: time it instead of the presets (:func:`run_config`).
    """
    if config is not None:
        return run_config(config, quick)
    r5, r7 = (1, 1) if quick else (15, 5)
    results: dict[str, Any] = {
        "machine": _machine(),
        "design_5_levels": in_subprocess("design", 5, True, r5),
        "design_7_levels": in_subprocess("design", 7, True, r7),
        "design_5_levels_exhaustive": in_subprocess("design", 5, False, r5 if quick else 5),
        "plant_60s_compiled": in_subprocess("plant", True, 1 if quick else 5),
        "estimation": in_subprocess("estimation", 500 if quick else 10000),
        "closed_loop_thesis": in_subprocess("flight", "thesis", 3.0 if quick else 60.0, 5 if quick else 50),
        "closed_loop_matched": in_subprocess("flight", "matched", 3.0 if quick else 60.0, 0),
        "closed_loop_cascade_spar": in_subprocess("flight", "octospar", 3.0 if quick else 60.0, 0, "cascade", "spar"),
        "closed_loop_pose_spar": in_subprocess("flight", "octospar", 3.0 if quick else 60.0, 0, "pose", "spar"),
        "mpc_pose": in_subprocess("mpc_pose", *((2.0, 1, False) if quick else (20.0, 3, True))),
        "new_weights": in_subprocess("new_weights", 2.0 if quick else 10.0),
        "attitude_c_step": in_subprocess("export_c", "octospar", 200 if quick else 5000),
        "pose_c_step": in_subprocess("export_pose", 200 if quick else 5000),
        "two_process_ceiling": in_subprocess("machine", *((2_000_000, 1) if quick else (20_000_000, 3))),
        "campaign_speedup_2_workers": in_subprocess("campaign", *((4, 1.0) if quick else (32, 10.0))),
        "campaign_pose_2_workers": in_subprocess("campaign", *((4, 1.0) if quick else (32, 10.0)), "octospar", [2]),
        "tune_speedup_2_workers": in_subprocess(
            "tuning", *((4, 1.0, 1, "random", 1) if quick else (30, 20.0, 3, "random", 5))
        ),
    }
    results["realtime_factor"] = {k: results[f"closed_loop_{k}_spar"]["realtime_factor"] for k in ("pose", "cascade")}
    if not quick:
        results["design_7_levels_exhaustive"] = in_subprocess("design", 7, False, 1)
        results["plant_60s_casadi_vm"] = in_subprocess("plant", False, 3)
        results["tune_speedup_2_workers_eiplus"] = in_subprocess("tuning", 30, 20.0, 3, "eiplus", 1)
    return results


def run_config(config: str | Path, quick: bool = False) -> dict[str, Any]:
    """The cases that time one config, on the config file ``config``: its design search (at its own
    ``design.levels`` and ``prefilter``), the plant, the filters, and the worst case x10 in closed loop
    (with the SLSQP comparison when it flies the cascade). The preset comparisons, the C export, the
    campaign, tuning and two-process cases time fixed presets and are left out.

    Parameters
    ----------
    config
        Path of a YAML config file (merged over its ``preset:``, ``octospar`` by default).
    quick
        One repeat per case and short flights.
    """
    from octospar.params import load_config

    source = str(Path(config).resolve())
    design = load_config(source).design
    return {
        "machine": _machine(),
        "config": source,
        "design": in_subprocess("design", design.levels, design.prefilter, 1 if quick else 5, source),
        "plant_60s_compiled": in_subprocess("plant", True, 1 if quick else 5, source),
        "estimation": in_subprocess("estimation", 500 if quick else 10000, source),
        "closed_loop": in_subprocess("flight", source, 3.0 if quick else 60.0, 5 if quick else 50),
    }

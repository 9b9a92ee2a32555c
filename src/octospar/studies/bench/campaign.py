"""Benchmark of the campaign runner: the same campaign of short flights on 1 and on 2 Dask workers."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from octospar.params import preset
from octospar.studies.campaign import expand, parse_spec, run_campaign
from octospar.studies.flights import fly


def campaign_case(runs: int = 8, duration_s: float = 3.0, preset_name: str = "matched",
                  workers: tuple[int, ...] = (1, 2)) -> dict[str, Any]:  # fmt: skip
    """Wall time of ``runs`` stabilisation flights of ``duration_s`` [s] (preset ``preset_name``: ``matched``
    flies the cascade, ``octospar`` the pose NMPC) on 1 and 2 workers (``workers``), each in a fresh campaign
    folder, the compile cache warmed first by one flight.

    Returns
    -------
    dict
        ``runs``, ``wall_1_worker_s`` and ``wall_2_workers_s`` [s] (local cluster start included; its
        share in ``startup_*_s``), ``speedup`` [-], ``runs_per_minute_1`` and ``runs_per_minute_2`` [1/min];
        ``steady_runs_per_minute_*`` and ``steady_speedup``: the same once every worker has finished its
        first run (a new worker process first imports octospar and builds its functions, once).
    """
    spec = parse_spec({"name": "bench", "base": {"preset": preset_name}, "axes": {"seed": list(range(runs))},
                       "flight": {"scenario": "stabilization", "duration_s": duration_s}})  # fmt: skip
    plan = expand(spec)
    fly(preset(preset_name), "stabilization", duration_s=0.5)  # build and compile once
    out: dict[str, Any] = {"preset": preset_name, "runs": runs, "duration_s": duration_s}
    for n in workers:
        suffix = "1_worker" if n == 1 else f"{n}_workers"
        with tempfile.TemporaryDirectory() as tmp:
            result = run_campaign(plan, Path(tmp), workers=n)
        assert len(result.results) == runs and result.executed == runs
        out[f"wall_{suffix}_s"] = result.wall_time_s
        out[f"startup_{n}_s"] = result.startup_s
        out[f"runs_per_minute_{n}"] = result.runs_per_minute
        done = sorted(row["finished_at"] for row in result.results.values())
        out[f"steady_runs_per_minute_{n}"] = 60.0 * (runs - n) / (done[-1] - done[n - 1]) if runs > n else None
    if "wall_1_worker_s" in out and "wall_2_workers_s" in out:
        out["speedup"] = out["wall_1_worker_s"] / out["wall_2_workers_s"]
        if out["steady_runs_per_minute_1"] and out["steady_runs_per_minute_2"]:
            out["steady_speedup"] = out["steady_runs_per_minute_2"] / out["steady_runs_per_minute_1"]
    return out

"""Benchmark of the orientation grid search (§2.3)."""

from __future__ import annotations

import dataclasses
import resource
import statistics
import time
from typing import Any

from octospar.design import search
from octospar.studies.bench.source import config_of


def search_case(levels: int, prefilter: bool, repeats: int, config: str = "thesis") -> dict[str, Any]:
    """Median time [s] of the search at ``levels`` levels on ``config`` (a preset or a config file,
    :func:`~octospar.studies.bench.source.config_of`), its counts and the peak memory [MB]."""
    cfg = config_of(config)
    settings = dataclasses.replace(cfg.design, levels=levels, prefilter=prefilter)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = search(cfg.vehicle, cfg.rotor, settings)
        times.append(time.perf_counter() - t0)
    return {"median_s": statistics.median(times), "min_s": min(times), "repeats": repeats,
            "candidates": r.counts.candidates, "feasible": r.counts.feasible, "objective": r.objective,
            "peak_rss_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}  # fmt: skip

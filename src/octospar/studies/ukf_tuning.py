"""Three-level log-grid search of the UKF's Q/R diagonal (§5.3, Fig. 5.3, App. G.5.3).

Each level sweeps ``levels`` points per parameter, ``resolution`` decades apart, centred on
the previous level's best point (the first level on ``centre_log10``); the score is the SSE
between the true and the estimated 7 outputs over the §5.3 run. The run is simulated once and
shared with the worker processes, which only re-run the filter.
"""

from __future__ import annotations

import dataclasses
import itertools
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from octospar.params import Config, UKFSettings
from octospar.studies.estimation_experiment import fly_setup, run_estimators, setup_config

_SHARED: dict = {}


def _init(cfg: Config, result) -> None:
    _SHARED["cfg"], _SHARED["result"] = cfg, result


def _score(args: tuple[tuple[str, ...], tuple[float, ...]]) -> float:
    names, exponents = args
    cfg = _SHARED["cfg"]
    settings = dataclasses.replace(cfg.ukf, **{n: 10.0**e for n, e in zip(names, exponents)})
    series = run_estimators(cfg, _SHARED["result"], settings, with_akf=False)
    sse = series.sse()
    return sse if np.isfinite(sse) else float("inf")


@dataclass(frozen=True)
class TuningResult:
    """Best exponents per parameter, their SSE, and what it cost."""

    exponents: dict[str, float]
    settings: UKFSettings
    sse: float
    baseline_sse: float
    evaluations: int
    elapsed_s: float
    levels: list[dict]


def tune_ukf(config: Config, seed: int = 0, workers: int | None = None) -> TuningResult:
    """Run the grid search; ``config.ukf`` gives the fixed parameters and the baseline."""
    t0 = time.perf_counter()
    tuning = config.ukf_tuning
    cfg = setup_config(config)
    result = fly_setup(cfg, tuning.duration_s, seed)
    names = tuple(tuning.parameters)
    centre: dict[str, float] = {n: float(tuning.centre_log10) for n in names}
    _init(cfg, result)
    baseline = _score(((), ()))
    history: list[dict[str, Any]] = []
    evaluations = 0
    n_workers = workers or tuning.workers
    with ProcessPoolExecutor(max_workers=n_workers, initializer=_init, initargs=(cfg, result)) as pool:
        for res in tuning.resolutions:
            offsets = (np.arange(tuning.levels) - (tuning.levels - 1) / 2) * res
            grid = [tuple(round(centre[n] + o, 10) for n, o in zip(names, combo))
                    for combo in itertools.product(offsets, repeat=len(names))]  # fmt: skip
            scores = list(pool.map(_score, [(names, g) for g in grid], chunksize=max(1, len(grid) // (8 * n_workers))))
            best = int(np.argmin(scores))
            centre = {n: float(e) for n, e in zip(names, grid[best])}
            evaluations += len(grid)
            history.append({"resolution": res, "candidates": len(grid), "best": dict(centre), "sse": scores[best]})
    settings = dataclasses.replace(config.ukf, **{n: 10.0**e for n, e in centre.items()})
    return TuningResult(centre, settings, history[-1]["sse"], baseline, evaluations, time.perf_counter() - t0, history)

"""Three-level log-grid search of the UKF's Q/R diagonal (§5.3, Fig. 5.3, App. G.5.3).

Each level sweeps ``levels`` points per parameter, ``resolution`` decades apart, centred on
the previous level's best point (the first level on ``centre_log10``); the score is the SSE
between the true and the estimated 7 outputs over the §5.3 run. The run is simulated once and
shared with the worker processes, which only re-run the filter.

The tuning is then judged on another run of the same experiment, one it was not chosen on (a
reserved evaluation seed, :mod:`octospar.params.seeds`), against the config's UKF on that run.
"""

from __future__ import annotations

import dataclasses
import itertools
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from octospar.errors import InputError
from octospar.params import Config, UKFSettings
from octospar.params.seeds import EVALUATION_SEED_MIN, reserved_message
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
    """What the grid search chose and how it fares on a run it was not chosen on.

    Attributes
    ----------
    exponents : dict
        Best log10 value per parameter [decades].
    settings : UKFSettings
        The config's UKF with those values.
    sse, baseline_sse : float
        SSE of the tuned and of the config's UKF on the run tuned on (``seed``): squared position
        errors [m^2] and quaternion errors [-], summed as §5.3 does.
    evaluations : int
        Filter runs of the search.
    elapsed_s : float
        Wall time [s].
    levels : list of dict
        Per grid level: resolution, candidates, best point and its SSE.
    seed, held_out_seed : int
        The run tuned on and the one it is judged on.
    held_out_sse, held_out_baseline_sse : float
        The same on the held-out run.
    """

    exponents: dict[str, float]
    settings: UKFSettings
    sse: float
    baseline_sse: float
    evaluations: int
    elapsed_s: float
    levels: list[dict]
    seed: int
    held_out_seed: int
    held_out_sse: float
    held_out_baseline_sse: float


def tune_ukf(
    config: Config, seed: int = 0, workers: int | None = None, held_out_seed: int | None = None
) -> TuningResult:
    """Run the grid search on the §5.3 run of ``seed``, then judge its choice on the run of ``held_out_seed``.

    Parameters
    ----------
    config
        ``config.ukf`` gives the fixed parameters and the baseline; ``config.ukf_tuning`` the grid.
    seed
        Seed of the run tuned on (below :data:`~octospar.params.seeds.EVALUATION_SEED_MIN`).
    workers
        Parallel processes (None: ``config.ukf_tuning.workers``).
    held_out_seed
        Seed of the run the choice is judged on (None: ``EVALUATION_SEED_MIN + seed``); not ``seed``.

    Raises
    ------
    InputError
        ``seed`` is reserved for evaluation, or the held-out seed is the one tuned on.
    """
    reserved = reserved_message([seed])
    if reserved is not None:
        raise InputError(reserved)
    held_out = EVALUATION_SEED_MIN + seed if held_out_seed is None else held_out_seed
    if held_out == seed:
        raise InputError(f"must differ from the seed tuned on (got {held_out})", "held_out_seed")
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
    _init(cfg, fly_setup(cfg, tuning.duration_s, held_out))
    chosen = tuple(centre)
    held_sse, held_baseline = _score((chosen, tuple(centre[n] for n in chosen))), _score(((), ()))
    return TuningResult(centre, settings, history[-1]["sse"], baseline, evaluations, time.perf_counter() - t0, history,
                        seed, held_out, held_sse, held_baseline)  # fmt: skip

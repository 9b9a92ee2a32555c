"""Benchmark of closed-loop tuning: a fixed budget of trials with ``--workers 1`` (here) and 2 (Dask)."""

from __future__ import annotations

import resource
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from octospar.studies.bench.machine import pair_speedup
from octospar.studies.tuning import TuningSpec, parse_tuning_spec, tune


def tuning_case(trials: int = 30, duration_s: float = 20.0, seeds: int = 3, sampler: str = "eiplus",
                repeats: int = 5) -> dict[str, Any]:  # fmt: skip
    """Wall time of ``trials`` attitude-weight trials (stabilisation x10, ``seeds`` flights of ``duration_s`` [s]
    each, preset ``matched``) on 1 worker (in this process) and on 2 Dask workers, each in a fresh study;
    one trial warms the cache. The two are run in turn ``repeats`` times, 1 first in even repeats and 2 first
    in odd ones, so that a host whose speed drifts (it does, by up to a third within a minute) slows both
    alike; figures are medians over the repeats.
    With ``sampler="random"`` both fly the same trials (its draws do not depend on which trial finished
    first); EI-plus's proposals do (constant liar), and a proposal that crashes early is a cheaper trial,
    so its two runs fly different budgets of work.

    Returns
    -------
    dict
        ``wall_1_s``, ``wall_2_s`` [s] (cluster start included, in ``startup_2_s``), ``trials_per_minute_1``,
        ``trials_per_minute_2`` [1/min], ``speedup`` [-] (the median of each repeat's, listed in
        ``speedups``); ``trial_wall_p50_N_s`` and ``flight_wall_p50_N_s`` [s]: a trial's own time against
        its flights' simulation time on N = 1 and 2 workers (medians); ``work_ratio``: a
        trial's time on 2 over that on 1 (how much slower each of two workers flies); ``libraries_compiled``
        by those trials (0: nothing is compiled for new weights); ``ceiling_speedup``: two plain processes
        flying the same flights at once against one (see :func:`_ceiling`), the median of ``ceilings``,
        one measured after each repeat; ``of_ceiling``: the median of each repeat's speed-up over its
        ceiling (what the study got of what the host gave);
        ``cpu_1_s``, ``cpu_2_s`` [s]: CPU time of this process and its workers during each run (medians),
        and ``cpu_ratio`` [-], the median of each repeat's ratio: the work that two workers add (Dask, the
        study process competing with them, the two sharing the host). With both CPUs busy the speed-up
        is at most 2 / ``cpu_ratio``.
    """
    spec = parse_tuning_spec({
        "name": "bench", "controller": "attitude", "base": {"preset": "matched"}, "trials": trials,
        "sampler": sampler, "parameters": {"T_s": None, "N_p": None, "N_c": None},
        "objective": {"kind": "eq7.6", "duration_s": duration_s, "seeds": list(range(seeds))}})  # fmt: skip
    warm = spec.model_copy(update={"trials": 1, "name": "warm"})
    out: dict[str, Any] = {"trials": trials, "duration_s": duration_s, "seeds": seeds, "sampler": sampler,
                           "repeats": repeats}  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        tune(warm, Path(tmp))
    runs: dict[int, list[dict[str, Any]]] = {1: [], 2: []}
    ceilings = []
    for r in range(repeats):
        for n in (1, 2) if r % 2 == 0 else (2, 1):
            cpu0 = _cpu_s()
            with tempfile.TemporaryDirectory() as tmp:
                info = tune(spec, Path(tmp), workers=n)
            assert info["complete"] == trials, info
            runs[n].append({**info, "cpu_s": _cpu_s() - cpu0})
        ceilings.append(_ceiling(spec, max(2, trials // 4)))
    for n, infos in runs.items():
        out[f"wall_{n}_s"] = statistics.median(i["wall_time_s"] for i in infos)
        out[f"startup_{n}_s"] = statistics.median(i["startup_s"] for i in infos)
        out[f"trials_per_minute_{n}"] = statistics.median(i["trials_per_minute"] for i in infos)
        out[f"cpu_{n}_s"] = statistics.median(i["cpu_s"] for i in infos)
    for n, infos in runs.items():
        out[f"trial_wall_p50_{n}_s"] = statistics.median(w for i in infos for w in i["trial_wall_s"])
        out[f"flight_wall_p50_{n}_s"] = statistics.median(w for i in infos for w in i["flight_wall_s"])
    out["work_ratio"] = out["trial_wall_p50_2_s"] / out["trial_wall_p50_1_s"]
    out["libraries_compiled"] = sum(sum(i["compiled"]) for infos in runs.values() for i in infos)
    out["speedups"] = [a["wall_time_s"] / b["wall_time_s"] for a, b in zip(runs[1], runs[2], strict=True)]
    out["speedup"] = statistics.median(out["speedups"])
    out["cpu_ratio"] = statistics.median(b["cpu_s"] / a["cpu_s"] for a, b in zip(runs[1], runs[2], strict=True))
    out["ceilings"] = ceilings
    out["ceiling_speedup"] = statistics.median(ceilings)
    out["of_ceiling"] = statistics.median(s / c for s, c in zip(out["speedups"], ceilings, strict=True))
    return out


def _cpu_s() -> float:
    """CPU time [s] of this process and of its children that have ended (the cluster's workers, once it
    has closed)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _fly_tasks(spec: TuningSpec, n: int) -> float:
    """Wall time [s] of ``n`` trials' flights at the base's own weights, flown one after another."""
    from octospar.studies.tuning.objective import Task, evaluate
    from octospar.studies.tuning.study import base_config

    base, _ = base_config(spec)
    t0 = time.perf_counter()
    for i in range(n):
        evaluate(Task(i, base, spec.objective.model_dump()))
    return time.perf_counter() - t0


def _ceiling(spec: TuningSpec, n: int) -> float:
    """What two plain processes get on this machine: :func:`pair_speedup` of ``n`` trials' flights, with no
    Dask, no sampler and no storage: the bound on any 2-worker speed-up."""
    return pair_speedup(_fly_tasks, (spec, n), warm=(spec, 1))

"""The safe depth: the deepest station reached and returned from with a stated probability.

The candidates are the mission's station depths. At each, runs fly the mission to that one station
and back (:func:`~octospar.inspection.campaign.to_depth`) over seeds and the spec's model mismatch,
and a depth is *safe* when the Wilson score interval's lower bound (95 % confidence, z = 1.96) of its
success rate is at least ``probability``. That needs at least n = z² p / (1 - p) runs with none failed
(73 for p = 0.95), which is the default number of runs per depth. The search assumes that success
does not rise with depth and bisects the candidates, so it flies about log2(candidates) depths; a
depth stops as soon as its failures make the bound unreachable, so an unsafe depth costs few runs.
Every run is stored as it finishes (``results.sqlite``), so the search resumes after a kill and
takes the stored runs again. A depth whose reference the rotors cannot give
(:func:`~octospar.inspection.attainable.check`) is unsafe without a flight. ``every=True`` flies every candidate instead (a fuller plot).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from octospar.environment.hull import hull_of
from octospar.errors import InputError
from octospar.inspection.attainable import check
from octospar.inspection.campaign import execute_mission, mission_runs, to_depth
from octospar.inspection.fly import mission_config, mission_vehicle
from octospar.inspection.plan import plan
from octospar.inspection.spec import MissionSpec
from octospar.params import to_dict
from octospar.studies.campaign import store
from octospar.studies.campaign.runner import RESULTS, dask_client
from octospar.studies.campaign.stats import Z95, wilson


def runs_needed(probability: float, z: float = Z95) -> int:
    """The fewest runs whose Wilson lower bound can reach ``probability`` (all successful)."""
    return max(1, math.ceil(z * z * probability / (1.0 - probability) - 1e-9))


@dataclass
class DepthResult:
    """The runs flown at one candidate depth."""

    depth_m: float
    runs: int
    successes: int
    lower: float
    upper: float
    safe: bool
    failures: dict[str, int] = field(default_factory=dict)


@dataclass
class SafeDepth:
    """The search's outcome: the safe depth (None: not even the shallowest), and every depth flown."""

    probability: float
    runs_per_depth: int
    safe_depth_m: float | None
    depths: list[DepthResult]
    flights: int
    wall_time_s: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return asdict(self)


def _judge(depth: float, rows: list[dict[str, Any]], n_max: int, p: float) -> tuple[DepthResult, bool]:
    """The depth's result so far and whether it is decided."""
    s, n = sum(r["success"] for r in rows), len(rows)
    lo, hi = wilson(s, n)
    best = wilson(s + n_max - n, n_max)[0]  # if every run still to fly succeeds
    failures: dict[str, int] = {}
    for r in rows:
        if not r["success"]:
            why = r["error"] or (r["metrics"] or {}).get("end_reason", "failed")
            failures[why] = failures.get(why, 0) + 1
    safe = n >= n_max and lo >= p
    return DepthResult(depth, n, s, lo, hi, safe, failures), n >= n_max or best < p


def find_safe_depth(spec: MissionSpec, folder: Path, *, probability: float = 0.95, runs: int | None = None,
                    workers: int | None = None, every: bool = False, base_dir: Path = Path("."),
                    on_result=None) -> SafeDepth:  # fmt: skip
    """Search the spec's station depths for the deepest safe one (module docstring).

    Parameters
    ----------
    probability
        The success probability the Wilson lower bound must reach [-], in (0, 1).
    runs
        Runs per depth (default :func:`runs_needed`, and no fewer).

    Raises
    ------
    InputError
        Too few runs to show ``probability``, or a candidate depth that cannot be planned.
    workers
        Dask worker processes (0 or 1: here, one after another; default one per CPU).
    every
        Fly every candidate depth instead of bisecting.
    """
    import time

    if not 0 < probability < 1:
        raise InputError(f"must be in (0, 1) (got {probability:g})", "probability")
    n_max = runs or runs_needed(probability)
    if n_max < runs_needed(probability):
        raise InputError(f"{n_max} runs per depth cannot show p = {probability:g} (it takes at least "
                         f"{runs_needed(probability)})", "runs")  # fmt: skip
    depths = sorted({s.depth_m for s in spec.stations})
    cfg = mission_config(spec, base_dir)
    vehicle = mission_vehicle(spec, cfg, base_dir)
    hull = hull_of(cfg)
    reach = {d: check(cfg, vehicle, plan(cfg.blade, to_depth(spec, d), hull), spec.limits.tilt_deg) for d in depths}
    config = to_dict(cfg)
    folder.mkdir(parents=True, exist_ok=True)
    db = str((folder / RESULTS).resolve())
    store.init(db)
    t0, flights = time.perf_counter(), 0
    results: dict[float, DepthResult] = {}
    batch = max(workers or 2, 1) * 2

    def evaluate(depth: float, client) -> DepthResult:
        nonlocal flights
        if reach[depth].margin_N < 0:  # the reference asks more than the rotors give: nothing flies
            return DepthResult(depth, 0, 0, 0.0, 1.0, False, {"unattainable": 1})
        all_runs = mission_runs(to_depth(spec, depth), config, n_max)
        done = store.load(db)
        while True:
            rows = [done[r.key] for r in all_runs if r.key in done]
            result, decided = _judge(depth, rows, n_max, probability)
            if decided:
                return result
            todo = [r for r in all_runs if r.key not in done][:batch]
            if client is None:
                new = [execute_mission(r, db) for r in todo]
            else:
                new = client.gather(client.map(execute_mission, todo, db=db, pure=False))
            flights += len(new)
            for row in new:
                done[row["key"]] = row
                if on_result is not None:
                    on_result(depth, row)

    def search(client) -> None:
        if every:
            for d in depths:
                results[d] = evaluate(d, client)
            return
        lo, hi = -1, len(depths)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            results[depths[mid]] = evaluate(depths[mid], client)
            lo, hi = (mid, hi) if results[depths[mid]].safe else (lo, mid)

    if workers is not None and workers <= 1:
        search(None)
    else:
        with dask_client(workers) as client:
            search(client)
    flown = [results[d] for d in sorted(results)]
    safe = [r.depth_m for r in flown if r.safe and all(o.safe for o in flown if o.depth_m < r.depth_m)]
    out = SafeDepth(probability, n_max, max(safe) if safe else None, flown, flights, time.perf_counter() - t0)
    (folder / "safe-depth.json").write_text(json.dumps(out.to_dict(), indent=2), encoding="utf-8")
    plot(out, folder / "safe-depth.png", spec.name)
    return out


def plot(result: SafeDepth, path: Path, name: str) -> Path:
    """Success rate against depth with its Wilson intervals, the probability asked and the safe depth."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    d = [r.depth_m for r in result.depths]
    rate = [r.successes / r.runs if r.runs else float("nan") for r in result.depths]
    err = [[x - r.lower for x, r in zip(rate, result.depths)], [r.upper - x for x, r in zip(rate, result.depths)]]
    ax.errorbar(d, rate, yerr=err, fmt="o", capsize=4, label="success rate, Wilson 95 % interval")
    for x, r in zip(d, result.depths):
        ax.annotate(f"{r.successes}/{r.runs}", (x, r.lower), textcoords="offset points", xytext=(0, -14),
                    ha="center", fontsize=8)  # fmt: skip
    ax.axhline(result.probability, color="grey", ls="--", lw=1, label=f"p = {result.probability:g}")
    if result.safe_depth_m is not None:
        ax.axvline(result.safe_depth_m, color="green", lw=1, label=f"safe depth {result.safe_depth_m:g} m")
    ax.set(xlabel="station depth [m]", ylabel="missions completed [-]", ylim=(-0.05, 1.05), title=name)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

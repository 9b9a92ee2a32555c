"""Statistics of a campaign: success rates with Wilson intervals, reach, survival against depth, failure modes.

A run succeeds as its campaign's outcome rule says (:mod:`~octospar.studies.campaign.outcome`): its
flight completed, and with ``outcome: named`` the failed rotor was named. Every cell also counts the
runs whose fault detector named a rotor before the fault (or without one): false alarms. Survival against depth is
the Kaplan-Meier estimate over the flown runs: a run that did not complete ends at its reach
(``distance_m``, the deepest y it got to, where it collided or diverged); one that completed is
censored there (it survived to its max depth). Runs that failed without a flight are left out.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from octospar.studies.campaign.outcome import judge
from octospar.studies.campaign.runs import Run, canonical

#: two-sided 95 % normal quantile
Z95 = 1.959963984540054
PERCENTILES = (5, 25, 50, 75, 95)


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Parameters
    ----------
    successes, n
        Successes among ``n`` trials.
    z
        Normal quantile (1.96: 95 %).

    Returns
    -------
    tuple
        (lo, hi) in [0, 1]; (0, 1) when ``n`` is 0.
    """
    if n == 0:
        return 0.0, 1.0
    p, z2 = successes / n, z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    return lo, 1.0 if successes == n else min(1.0, centre + half)


@dataclass(frozen=True)
class Outcome:
    """A finished run: its cell, success, failure reason and kept metrics."""

    key: str
    cell: dict[str, Any]
    success: bool
    error: str | None
    metrics: dict[str, Any]
    cause: str = ""
    false_alarm: bool | None = None
    detection_time_s: float | None = None
    named_right: bool | None = None

    @property
    def reach_m(self) -> float | None:
        """Deepest y reached [m] (None when the run failed without a flight)."""
        return _number(self.metrics.get("distance_m"))


def _number(value: Any) -> float | None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    return float(value) if ok else None


def outcomes(runs: list[Run], results: dict[str, dict[str, Any]]) -> list[Outcome]:
    """The outcomes of the runs that have a result, in run order, judged by each run's outcome rule
    (so rows stored under an older rule are judged by today's)."""
    out = []
    for r in runs:
        if r.key in results:
            row = results[r.key]
            v = judge(r.config, r.outcome, row["metrics"], row["error"])
            out.append(Outcome(r.key, r.cell, v.success, row["error"], row["metrics"] or {}, v.cause, v.false_alarm,
                               v.detection_time_s, v.named_right))  # fmt: skip
    return out


def cell_label(cell: dict[str, Any]) -> str:
    """``axis=value, ...`` of a cell; ``all`` without grid axes."""
    return ", ".join(f"{k}={v}" for k, v in cell.items()) or "all"


def _percentiles(values: list[float]) -> dict[str, float] | None:
    if not values:
        return None
    return {f"p{q}": float(v) for q, v in zip(PERCENTILES, np.percentile(values, PERCENTILES))}


def _medians(outs: list[Outcome], metrics: list[str]) -> dict[str, float | None]:
    out: dict[str, float | None] = {}
    for name in metrics:
        values = [v for o in outs if (v := _number(o.metrics.get(name))) is not None]
        out[name] = float(np.median(values)) if values else None
    return out


def _rate(outs: list[Outcome]) -> dict[str, Any]:
    k, n = sum(o.success for o in outs), len(outs)
    flown = [o for o in outs if o.false_alarm is not None]
    alarms = sum(bool(o.false_alarm) for o in flown)
    return {"finished": n, "successes": k, "failed": sum(o.error is not None for o in outs),
            "success_rate": k / n if n else None, "ci95": list(wilson(k, n)),
            "false_alarms": alarms, "false_alarm_rate": alarms / len(flown) if flown else None,
            "false_alarm_ci95": list(wilson(alarms, len(flown))),
            "rotor_named": sum(bool(o.named_right) for o in outs),
            "fault_runs": sum(o.named_right is not None for o in outs)}  # fmt: skip


def survival(outs: list[Outcome]) -> dict[str, list[float]]:
    """Kaplan-Meier fraction of runs still flying against depth y.

    Returns
    -------
    dict
        ``depth_m`` [m] and ``fraction`` [-]: steps of the curve, starting at (0, 1).
    """
    flown = sorted((o.reach_m, o.metrics.get("end_reason") == "completed") for o in outs if o.reach_m is not None)
    depth, fraction, s, at_risk, i = [0.0], [1.0], 1.0, len(flown), 0
    while i < len(flown):
        d, ended, censored = flown[i][0], 0, 0
        while i < len(flown) and flown[i][0] == d:
            ended, censored, i = ended + (not flown[i][1]), censored + flown[i][1], i + 1
        if ended:
            s *= 1.0 - ended / at_risk
            depth.append(d)
            fraction.append(s)
        at_risk -= ended + censored
    return {"depth_m": depth, "fraction": fraction}


def summarize(runs: list[Run], results: dict[str, dict[str, Any]], metrics: list[str]) -> dict[str, Any]:
    """JSON-ready statistics of a campaign, overall and per cell.

    Parameters
    ----------
    runs
        The spec's runs (cells in their order).
    results
        Stored rows by run key (runs without one are pending).
    metrics
        Kept metrics whose per-cell medians to give.

    Returns
    -------
    dict
        ``runs``, ``outcome`` (the rule the runs are judged by), ``finished``, ``successes``, ``failed``, ``success_rate``, ``ci95``, ``cells`` (each
        with ``params``, ``runs``, the same rates, ``reach_percentiles`` {p5..p95} [m] and
        ``medians``), ``false_alarms``, ``false_alarm_rate`` and ``false_alarm_ci95`` (overall and per
        cell: runs whose detector named a rotor before any fault, among the runs that flew),
        ``rotor_named`` of ``fault_runs`` (runs with a rotor fault whose detector named that rotor at or
        after it, whatever became of the flight),
        ``survival``, ``failure_modes`` (cause: count) and ``fault_detection_time_s`` (fault to
        detection [s], detections at or after the fault only).
    """
    outs = outcomes(runs, results)
    cells: dict[str, dict[str, Any]] = {}
    for r in runs:
        cells.setdefault(canonical(r.cell), {"params": r.cell, "runs": 0})["runs"] += 1
    cell_outs: dict[str, list[Outcome]] = {k: [] for k in cells}
    for o in outs:
        cell_outs[canonical(o.cell)].append(o)
    for k, c in cells.items():
        os_ = cell_outs[k]
        reach = [v for o in os_ if (v := o.reach_m) is not None]
        c.update(_rate(os_), label=cell_label(c["params"]), reach_percentiles=_percentiles(reach),
                 medians=_medians(os_, metrics))  # fmt: skip
    detection = [o.detection_time_s for o in outs if o.detection_time_s is not None]
    return {
        "runs": len(runs),
        "outcome": runs[0].outcome if runs else "completed",
        **_rate(outs),
        "reach_percentiles": _percentiles([v for o in outs if (v := o.reach_m) is not None]),
        "cells": list(cells.values()),
        "survival": survival(outs),
        "failure_modes": dict(Counter(o.cause for o in outs if not o.success).most_common()),
        "fault_detection_time_s": detection,
    }

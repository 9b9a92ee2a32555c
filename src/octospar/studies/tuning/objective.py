"""What a trial flies and the number it scores (smaller is better).

Kinds, per flight, summed over the plant's 1 kHz samples where they are sums:

- ``eq7.6``: Eq. 7.6, Σ_i Σ_j (q_j − q_ref,j)² + Σ_k τ_k², with τ the commanded body torque [N·m]
  held between commands (the cascade's attitude-MPC torque, or the pose NMPC's B_τ f);
- ``eq7.12``: Eq. 7.12, Σ_i 5 e_x² + e_y² + 5 e_z² of the position against the flown reference [m²];
- ``peak``: max(peak |p − p_ref| / pos_scale_m, peak |q − q_ref| / q_scale), or over the
  disturbance's own pair of ``targets`` (our stabilisation targets);
- ``reach``: −distance flown into the blade [m].

A flight that ends early (collision, divergence) has its sums scaled to the full duration and makes
the trial infeasible under ``constraint: no_collision``, and so does a peak quaternion error above
``max_q_error`` (a reach bought by letting the vehicle tumble is no reach). A trial's value is mean + k·std over its
flights (every disturbance on every seed).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from octospar.model.codegen import compiled_count
from octospar.model.layout import STATE
from octospar.params import from_dict
from octospar.studies.flights import Flight, fly
from octospar.studies.tuning.spec import ObjectiveSpec

#: metrics each flight of a trial keeps
KEPT = ("end_reason", "distance_m", "peak_pos_error_m", "peak_q_error", "rms_pos_error_m", "sim_time_s",
        "wall_time_s")  # fmt: skip


@dataclass(frozen=True)
class Task:
    """One trial's work, picklable for a Dask worker: the full config dict, the objective and, for a part
    of a trial, the (seed, disturbance) flights it flies (None: all of the objective's)."""

    number: int
    config: dict[str, Any]
    objective: dict[str, Any]
    cases: tuple[tuple[int, float], ...] | None = None

    def flights(self) -> list[tuple[int, float]]:
        """The (seed, disturbance) pairs this task flies, seeds outermost."""
        if self.cases is not None:
            return list(self.cases)
        objective = ObjectiveSpec.model_validate(self.objective)
        return [(seed, d) for seed in objective.seeds for d in objective.disturbance]

    def parts(self) -> list[Task]:
        """One task per flight, so that workers share a trial; :func:`merge` of their results is
        :func:`evaluate` of the whole."""
        return [replace(self, cases=(case,)) for case in self.flights()]


def flight_value(flight: Flight, objective: ObjectiveSpec) -> float:
    """The objective of one flight (see the module docstring)."""
    m, r = flight.metrics, flight.result
    if objective.kind == "reach":
        return -float(m["distance_m"])
    if objective.kind == "peak":
        pos_target, q_target = objective.scales(flight.summary.disturbance)
        return max(m["peak_pos_error_m"] / pos_target, m["peak_q_error"] / q_target)
    if objective.kind == "eq7.6":
        q = r.x[:, STATE.slice("q")]
        total = float(np.sum((q - np.array([1.0, 0, 0, 0])) ** 2)) + float(np.sum(_torques(flight) ** 2))
    else:
        e = r.x[:, STATE.slice("p")] - r.extra["ref_p"]
        total = float(np.sum(5 * e[:, 0] ** 2 + e[:, 1] ** 2 + 5 * e[:, 2] ** 2))
    flown = float(r.t[-1])
    return total * objective.duration_s / flown if 0 < flown < objective.duration_s else total


def _torques(flight: Flight) -> np.ndarray:
    """The commanded body torque at each plant sample [N·m], (n, 3)."""
    t_cmd, cmd = flight.result.extra["est_t"], flight.result.extra["wrench_cmd"]
    tau = cmd[:, 3:6] if cmd.shape[1] == 6 else cmd @ flight.loop.vehicle.cam[3:6].T
    idx = np.clip(np.searchsorted(t_cmd, flight.result.t, side="right") - 1, 0, len(t_cmd) - 1)
    return tau[idx]


def evaluate(task: Task) -> dict[str, Any]:
    """Fly a trial's flights (or a part's) and score them.

    Returns
    -------
    dict
        ``value`` (mean + k std; NaN if a flight raised), ``feasible``, ``flights`` (seed,
        disturbance, value and :data:`KEPT` metrics of each), ``error`` (the first exception, one
        line, or None), ``wall_s`` [s] and ``compiled`` (libraries compiled for it: 0 for new weights).
    """
    from octospar.studies.campaign.runner import describe

    t0, compiled = time.perf_counter(), compiled_count()
    objective = ObjectiveSpec.model_validate(task.objective)
    flights: list[dict[str, Any]] = []
    error = None
    try:
        config = from_dict(task.config, source=f"trial {task.number}")
        for seed, disturbance in task.flights():
            f = fly(config, objective.scenario, disturbance=disturbance, geometry=objective.geometry, seed=seed,
                    duration_s=objective.duration_s)  # fmt: skip
            flights.append({"seed": seed, "disturbance": disturbance, "value": flight_value(f, objective),
                            **{k: f.metrics[k] for k in KEPT}})  # fmt: skip
    except Exception as exc:  # a trial that cannot fly fails with its reason; the study goes on
        error = describe(exc)
    return _scored(flights, objective, error, time.perf_counter() - t0, compiled_count() - compiled)


def merge(task: Task, results: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The result of ``task`` from those of its :meth:`Task.parts`, in order: what :func:`evaluate` of the
    whole gives (up to the first part that failed, as it stops there), with the parts' times summed."""
    flights: list[dict[str, Any]] = []
    wall, compiled, error = 0.0, 0, None
    for r in results:
        flights += r["flights"]
        wall, compiled = wall + (r.get("wall_s") or 0.0), compiled + (r.get("compiled") or 0)
        if r.get("error"):
            error = r["error"]
            break
    return _scored(flights, ObjectiveSpec.model_validate(task.objective), error, wall, compiled)


def _scored(flights: list[dict[str, Any]], objective: ObjectiveSpec, error: str | None, wall_s: float,
            compiled: int) -> dict[str, Any]:  # fmt: skip
    out: dict[str, Any] = {"flights": flights, "error": error, "wall_s": wall_s, "compiled": compiled}
    if error is not None:
        return {"value": math.nan, "feasible": False, **out}
    values = np.array([f["value"] for f in flights])
    value = float(values.mean() + objective.k * values.std())
    completed = all(f["end_reason"] == "completed" for f in flights)
    upright = objective.max_q_error is None or all(f["peak_q_error"] <= objective.max_q_error for f in flights)
    feasible = math.isfinite(value) and (completed or objective.constraint == "none") and upright
    return {"value": value, "feasible": feasible, **out}

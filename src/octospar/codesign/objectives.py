"""The objectives of a candidate, each from closed-loop flights or the thrust-stand data.

* reach: the depth reached in the worst case x10 in the spar, the median over the spec's seeds [m];
* survival: each rotor failing in turn in stabilisation x10 (``faults.kind: failure``), the largest
  ``peak_pos_error_after_fault_m`` over the rotors and seeds; a flight that collides, diverges or
  never sees its fault counts inf [m];
* hover power: the sum over the rotors of the mechanical power (torque x omega, linear between the
  rows of the rotor's thrust-stand log) at the least-norm hover forces [W];
* mission depth (with a ``mission`` section): the deepest of its depths to which every run of the
  inspection mission, and every run to each shallower depth, flies in, holds and comes back
  (``completed``), its peak attitude error within ``mission.max_attitude_deg`` where given; 0 when
  the shallowest fails [m]. Runs are the mission's (its scenario, limits and
  model mismatch: run k draws the k-th mismatch and flies ``mission.seed + k``), flown by the candidate
  with its own config and vehicle. A depth that the rotors cannot give, or that the vehicle cannot
  be planned through, fails without a flight. It is a search objective on few runs; whether a depth
  is safe at a stated probability is ``octospar safe-depth``'s question, on held-out seeds.

A candidate's flights are :func:`parts` (one dict per flight, picklable, so each is one Dask task)
flown by :func:`fly_part` and put together by :func:`combine`.
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from octospar.codesign.space import Candidate, rotor_set
from octospar.codesign.spec import CodesignSpec, geometry_path
from octospar.errors import InputError
from octospar.model.vehicle import VehicleModel
from octospar.params import from_dict, to_dict


def hover_power_W(candidate: Candidate) -> float:
    """Sum of the rotors' mechanical power at the least-norm hover forces pinv(V) [0, 0, m g, 0, 0, 0] [W]."""
    v = candidate.vehicle
    forces = v.pinv()[:, 2] * candidate.config.vehicle.hover_force_N
    return float(rotor_set(candidate.point.rotor)[0].power_W(forces).sum())


def mission_parts(spec: CodesignSpec, candidate: Candidate, base_dir: Path = Path(".")) -> list[dict[str, Any]]:
    """The mission flights of a candidate (none without a ``mission`` section): each depth times each run."""
    if spec.mission is None:
        return []
    from octospar.inspection.campaign import mission_runs, to_depth
    from octospar.inspection.fly import mission_config
    from octospar.inspection.spec import load_mission

    m = spec.mission
    path = base_dir / m.spec
    mission = load_mission(path).model_copy(update={"seed": m.seed})
    config = to_dict(mission_config(mission, path.parent, str(path), base=candidate.config))
    vehicle = candidate.vehicle.to_dict()
    out = []
    for depth in m.depths or sorted({s.depth_m for s in mission.stations}):
        for run in mission_runs(to_depth(mission, depth), config, m.runs):
            out.append({"kind": "mission", "seed": run.seed, "rotor": None, "depth_m": depth,
                        "mission": run.flight["mission"], "config": run.config, "vehicle": vehicle,
                        "max_attitude_deg": m.max_attitude_deg})  # fmt: skip
    return out


def _fly_mission(part: dict[str, Any]) -> dict[str, Any]:
    from octospar.inspection.fly import fly_inspection
    from octospar.inspection.spec import parse_mission

    t0 = time.perf_counter()
    attitude = error = None
    try:
        f = fly_inspection(parse_mission(part["mission"]), config=from_dict(part["config"], source="candidate"),
                           vehicle=VehicleModel.from_dict(part["vehicle"]), seed=part["seed"], with_coverage=False)  # fmt: skip
        status = str(f.metrics["status"])
        attitude, error = f.metrics.get("peak_attitude_error_deg"), f.metrics.get("peak_pos_error_m")
    except InputError as exc:  # the vehicle cannot be planned to this station (too narrow for it)
        status = f"not planned: {exc}"
    limit = part.get("max_attitude_deg")
    passed = status == "completed" and (limit is None or (attitude is not None and attitude <= limit))
    return {"kind": "mission", "rotor": None, "seed": part["seed"], "depth_m": part["depth_m"],
            "value": float(passed), "end_reason": status, "peak_attitude_error_deg": attitude,
            "peak_pos_error_m": error, "wall_s": time.perf_counter() - t0}  # fmt: skip


def mission_depth(results: list[dict[str, Any]]) -> float:
    """The deepest depth whose mission runs, and every shallower depth's, all passed; 0 if none [m]."""
    ok: dict[float, bool] = {}
    for r in results:
        if r["kind"] == "mission":
            ok[r["depth_m"]] = ok.get(r["depth_m"], True) and r["value"] == 1.0
    deepest = 0.0
    for depth in sorted(ok):
        if not ok[depth]:
            break
        deepest = depth
    return deepest


def parts(spec: CodesignSpec, candidate: Candidate, base_dir: Path = Path(".")) -> list[dict[str, Any]]:
    """The flights of a candidate: the reach seeds, then rotor 1..N for each survival seed, then the
    mission's (:func:`mission_parts`; geometry and mission files relative to ``base_dir``, the spec's folder)."""
    config, vehicle = to_dict(candidate.config), candidate.vehicle.to_dict()
    r, s = spec.reach, spec.survival
    reach_geometry, survival_geometry = geometry_path(r.geometry, base_dir), geometry_path(s.geometry, base_dir)
    out = [{"kind": "reach", "seed": seed, "rotor": None, "scenario": "worst-case", "duration_s": r.duration_s,
            "disturbance": r.disturbance, "geometry": reach_geometry, "config": config, "vehicle": vehicle}
           for seed in r.seeds]  # fmt: skip
    for seed in s.seeds:
        for rotor in range(1, candidate.vehicle.n_rotors + 1):
            out.append({"kind": "survival", "seed": seed, "rotor": rotor, "scenario": "stabilization",
                        "duration_s": s.duration_s, "disturbance": s.disturbance, "geometry": survival_geometry,
                        "fault_time_s": s.fault_time_s, "config": config, "vehicle": vehicle})  # fmt: skip
    return out + mission_parts(spec, candidate, base_dir)


def fly_part(part: dict[str, Any]) -> dict[str, Any]:
    """Fly one flight of :func:`parts`; returns its kind, rotor, seed, value, end reason and wall time.

    The value is ``distance_m`` for reach, ``peak_pos_error_after_fault_m`` (inf unless the flight
    completed with its fault) for survival, 1 for a mission that passed (completed, within the attitude
    limit) and 0 for any other (its status the end reason, with its peak attitude and position errors).
    """
    from octospar.studies.flights import fly

    if part["kind"] == "mission":
        return _fly_mission(part)
    cfg = from_dict(part["config"], source="candidate")
    if part["kind"] == "survival":
        cfg = dataclasses.replace(cfg, faults=dataclasses.replace(cfg.faults, rotor=part["rotor"], kind="failure",
                                                                  time_s=part["fault_time_s"]))  # fmt: skip
    vehicle = VehicleModel.from_dict(part["vehicle"])
    t0 = time.perf_counter()
    m = fly(cfg, part["scenario"], geometry=part["geometry"], disturbance=part["disturbance"],
            duration_s=part["duration_s"], seed=part["seed"], vehicle=vehicle).metrics  # fmt: skip
    if part["kind"] == "reach":
        value = float(m["distance_m"])
    else:
        err = m["peak_pos_error_after_fault_m"]
        value = float(err) if m["end_reason"] == "completed" and err is not None else math.inf
    return {"kind": part["kind"], "rotor": part["rotor"], "seed": part["seed"], "value": value,
            "end_reason": m["end_reason"], "wall_s": time.perf_counter() - t0}  # fmt: skip


def combine(results: list[dict[str, Any]]) -> dict[str, Any]:
    """The objectives from a candidate's flights: median reach, worst survival (and which rotor), the
    mission depth (None without mission flights)."""
    reach = [r["value"] for r in results if r["kind"] == "reach"]
    surv = [r for r in results if r["kind"] == "survival"]
    worst = max(surv, key=lambda r: r["value"]) if surv else None
    errors = [r["end_reason"] for r in results if r["kind"] == "error"]
    if errors:  # a flight that raised (or a worker that died): the trial fails
        return {"reach_m": math.nan, "survival_m": math.nan, "worst_rotor": None, "error": errors[0],
                "mission_depth_m": math.nan,
                "flights": len(results), "flight_wall_s": float(sum(r["wall_s"] for r in results))}  # fmt: skip
    return {"reach_m": float(np.median(reach)) if reach else math.nan,
            "survival_m": worst["value"] if worst else math.nan,
            "worst_rotor": worst["rotor"] if worst else None,
            "mission_depth_m": mission_depth(results) if any(r["kind"] == "mission" for r in results) else None,
            "flights": len(results), "flight_wall_s": float(sum(r["wall_s"] for r in results))}  # fmt: skip


def evaluate(spec: CodesignSpec, candidate: Candidate) -> dict[str, Any]:
    """All objectives of one candidate, its flights one after another in this process."""
    results = [fly_part(p) for p in parts(spec, candidate)]
    return {**combine(results), "hover_power_W": hover_power_W(candidate), "results": results}

"""The held-out evaluation of a co-design study: the front and the base flown again on reserved seeds.

The search chose its designs on seeds below 10,000, so its own numbers flatter the front. Here each
design of the front, and the base's (trial 0), flies the reach flight again on the given seeds and the
eight rotor-out flights on the first of them, all reserved for evaluation (10,000 and up: the seeds
come from the command, ``--evaluate SEEDS``, as ``tune --validate``'s do). It flies with
each of ``evaluation.hulls`` (the sphere of D_max, or the casings: :mod:`octospar.environment.hull`). A
design meets the issue's bar when every reach seed passes ``reach_target_m``, no rotor-out error exceeds
``survival_max_m``, and its hover power is at most ``power_ratio_max`` times the base's.

Each design's result is kept in ``evaluation/NNNN-HULL.json`` with its seeds: an evaluation run again
flies only what is missing. The table is ``evaluation.md``, the records ``evaluation.json``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from optuna.trial import FrozenTrial

from octospar.codesign.objectives import fly_part, hover_power_W, parts
from octospar.codesign.pareto import flown, front
from octospar.codesign.space import CONTINUOUS, Point, candidate, point_key
from octospar.codesign.spec import CodesignSpec
from octospar.codesign.study import base_config, open_study
from octospar.errors import InputError
from octospar.params.seeds import EVALUATION_SEED_MIN, is_reserved


def _designs(study) -> list[FrozenTrial]:
    """The base's trial first, then the front's, by number; a point asked again counts once (its first trial)."""
    base = [t for t in flown(study) if t.user_attrs.get("thesis")]
    out, seen = [], set()
    for t in base + [t for t in front(study) if not t.user_attrs.get("thesis")]:
        key = point_key(t.user_attrs.get("point"))
        if key not in seen:
            seen.add(key)
            out.append(t)
    return out


def _record(trial: FrozenTrial, hull: str, seeds: list[int], results: list[dict[str, Any]],
            power: float) -> dict[str, Any]:  # fmt: skip
    """A design's raw held-out numbers (:func:`_judge` adds the verdict)."""
    reach = [r["value"] for r in results if r["kind"] == "reach"]
    surv = [r for r in results if r["kind"] == "survival"]
    worst = max(surv, key=lambda r: r["value"]) if surv else None
    errors = [r["end_reason"] for r in results if r["kind"] == "error"]
    rec: dict[str, Any] = {
        "trial": trial.number, "hull": hull, "point": trial.user_attrs.get("point"), "seeds": seeds,
        "survival_seeds": seeds[:1], "reach_m": reach, "reach_min_m": min(reach, default=math.nan),
        "reach_median_m": float(np.median(reach)) if reach else math.nan,
        "survival_m": worst["value"] if worst else math.nan, "worst_rotor": worst["rotor"] if worst else None,
        "survival_ends": sorted({r["end_reason"] for r in surv}), "hover_power_W": power,
        "search_reach_m": trial.user_attrs.get("reach_m"), "search_survival_m": trial.user_attrs.get("survival_m"),
        "folder": trial.user_attrs.get("folder"), "error": errors[0] if errors else None,
    }  # fmt: skip
    return rec


def _judge(spec: CodesignSpec, rec: dict[str, Any], base_power: float) -> dict[str, Any]:
    """The record's power ratio, hover time and verdict by the spec's bar and battery now (a cached record's too)."""
    ev, power = spec.evaluation, rec["hover_power_W"]
    rec["power_ratio"], rec["hover_time_min"] = power / base_power, spec.battery.hover_minutes(power)
    rec["meets"] = bool(
        rec["error"] is None and rec["reach_min_m"] >= ev.reach_target_m
        and rec["survival_m"] <= ev.survival_max_m and rec["power_ratio"] <= ev.power_ratio_max
    )  # fmt: skip
    return rec


def evaluate_study(spec: CodesignSpec, folder: str | Path, seeds: Sequence[int], base_dir: Path = Path("."),
                   workers: int = 0, scheduler: str | None = None, source: str = "codesign spec") -> dict[str, Any]:  # fmt: skip
    """Fly the study's front and base again on the reserved seeds; write ``evaluation.md`` and ``.json``.

    Parameters
    ----------
    spec
        The study's spec (its ``evaluation``, ``battery`` and flights).
    folder
        The study folder (its ``study.sqlite3``).
    seeds
        The reach flights' seeds, all reserved for evaluation; the rotor-out flights fly the first.
    base_dir
        The spec's folder (for a base config or geometry file given relative to it).
    workers, scheduler
        As for the study: 0 or 1 in this process, more on a Dask LocalCluster, or a running scheduler.

    Returns
    -------
    dict
        ``designs`` (one record per design and hull), ``flights`` (flown now), ``meets`` (the trials
        that meet the bar, by hull) and the paths of the two files.
    """
    seeds = [int(x) for x in seeds]
    low = [x for x in seeds if not is_reserved(x)]
    if not seeds or low:
        raise InputError(f"seed {low[0] if low else 'none'} may have chosen something; evaluate on seeds >= "
                         f"{EVALUATION_SEED_MIN:,}", "evaluate")  # fmt: skip
    folder = Path(folder)
    study = open_study(spec, folder)
    base = base_config(spec, base_dir, source)
    ev = spec.evaluation
    held = spec.model_copy(update={"reach": spec.reach.model_copy(update={"seeds": seeds}), "mission": None,
                                   "survival": spec.survival.model_copy(update={"seeds": seeds[:1]})})  # fmt: skip
    cache = folder / "evaluation"
    cache.mkdir(exist_ok=True)
    todo: list[tuple[FrozenTrial, str, Any]] = []
    records: dict[tuple[int, str], dict[str, Any]] = {}
    designs = _designs(study)
    base_trial = designs[0] if designs and designs[0].user_attrs.get("thesis") else None
    base_power = float(base_trial.values[2]) if base_trial is not None else math.nan
    for hull in ev.hulls:
        hulled = dataclasses.replace(base, blade=dataclasses.replace(base.blade, hull=hull))
        for t in designs:
            path = cache / f"{t.number:04d}-{hull}.json"
            if path.is_file():
                old = json.loads(path.read_text(encoding="utf-8"))
                if old["seeds"] == seeds:
                    records[(t.number, hull)] = _judge(spec, old, base_power)
                    continue
            point = Point.from_dict(t.user_attrs["point"], hulled)
            todo.append((t, hull, candidate(point, hulled, spec.space.rotor_mass_kg)))
    flights = [[{**p, "trial": k} for p in parts(held, cand, base_dir)] for k, (_, _, cand) in enumerate(todo)]

    def done(k: int, results: list[dict[str, Any]]) -> None:  # kept at once: a killed evaluation loses no design
        t, name, cand = todo[k]
        rec = _record(t, name, seeds, results, hover_power_W(cand))
        (cache / f"{t.number:04d}-{name}.json").write_text(json.dumps(rec, indent=2, default=float), encoding="utf-8")
        records[(t.number, name)] = _judge(spec, rec, base_power)

    _fly(flights, workers, scheduler, done)
    ordered = [records[(t.number, h)] for h in ev.hulls for t in designs]
    md, js = folder / "evaluation.md", folder / "evaluation.json"
    js.write_text(json.dumps(ordered, indent=2, default=float), encoding="utf-8")
    md.write_text(_table(spec, seeds, ordered), encoding="utf-8")
    meets = {h: [r["trial"] for r in ordered if r["hull"] == h and r["meets"]] for h in ev.hulls}
    return {"designs": ordered, "flights": sum(map(len, flights)), "meets": meets, "evaluation_md": str(md),
            "evaluation_json": str(js)}  # fmt: skip


def _fly(flights: list[list[dict[str, Any]]], workers: int, scheduler: str | None,
         done: Callable[[int, list[dict[str, Any]]], None]) -> None:  # fmt: skip
    """Every design's flights, in this process or one Dask task per flight; ``done(k, results)`` as design k ends."""
    if not flights:
        return
    if workers <= 1 and scheduler is None:
        for k, design in enumerate(flights):
            done(k, [fly_part(p) for p in design])
        return
    from octospar.codesign.parallel import on_dask
    from octospar.studies.campaign.runner import dask_client

    queue = iter(flights)
    with dask_client(workers if scheduler is None else None, scheduler) as client:
        slots = workers if scheduler is None else max(1, len(client.scheduler_info().get("workers", {})))
        on_dask(client, len(flights), slots, lambda: next(queue), done)


def _table(spec: CodesignSpec, seeds: list[int], records: list[dict[str, Any]]) -> str:
    ev = spec.evaluation
    head = ["trial", *CONTINUOUS, "rotor", "hull", "reach min / median [m]", "search reach [m]",
            "rotor-out error [m] (rotor)", "hover power [W] (× base)", "hover time [min]", "meets"]  # fmt: skip
    lines = [f"# Held-out evaluation of {spec.name}", "",
             f"The front and the base's design (trial 0) flown again: the worst case ×{spec.reach.disturbance:g} "
             f"in {spec.reach.geometry} on seeds {', '.join(map(str, seeds))}, each rotor failing in "
             f"stabilisation ×{spec.survival.disturbance:g} on seed {seeds[0]}, "
             "all reserved for evaluation. **Meets**: every reach seed at or past "
             f"{ev.reach_target_m:g} m, every rotor-out error within {ev.survival_max_m:g} m and a hover power "
             f"at most {ev.power_ratio_max:g} × the base's. Hover time: {spec.battery.energy_Wh:g} Wh, "
             f"{spec.battery.usable_fraction:g} of it usable, drive efficiency {spec.battery.drive_efficiency:g}.",
             "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]  # fmt: skip
    for r in records:
        p = r["point"] or {}
        surv = "inf" if math.isinf(r["survival_m"]) else f"{r['survival_m']:.3f}"
        lines.append("| " + " | ".join([
            f"{r['trial']}{'*' if r['trial'] == 0 else ''}", *(f"{p.get(k, math.nan):.3f}" for k in CONTINUOUS),
            str(p.get("rotor", "")), r["hull"], f"{r['reach_min_m']:.2f} / {r['reach_median_m']:.2f}",
            f"{r['search_reach_m']:.2f}", f"{surv} ({r['worst_rotor']})",
            f"{r['hover_power_W']:.0f} ({r['power_ratio']:.2f})", f"{r['hover_time_min']:.1f}",
            "yes" if r["meets"] else "no"]) + " |")  # fmt: skip
    return "\n".join(lines) + "\n"

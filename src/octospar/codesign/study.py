"""The co-design study: Optuna multi-objective search over the space, screens first, flights on Dask.

The study process asks the sampler (NSGA-II, or multi-objective TPE) for a point, builds and screens
its candidate (:mod:`octospar.codesign.screens`); a screened-out point is told FAIL with its reason
(user attr ``screened``) and costs no flight. A candidate that passes has its flights (:func:`~octospar.
codesign.objectives.parts`) flown here, one after another, or as one Dask task each; when its last
flight is back its folder ``trials/NNNN/{vehicle.json,config.yaml,metrics.json}`` is written and the study
told (maximise reach, minimise the rotor-out error, minimise hover power). The storage is SQLite in the
run folder, opened with ``load_if_exists``: a killed study resumes, its interrupted trials failed and
their points queued again, no finished trial flown twice. Trial 0 is the base's own design (the thesis),
flown even where a screen fails (noted), so it always stands beside the front.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import optuna
from optuna.trial import FrozenTrial, TrialState

from octospar.codesign.objectives import combine, fly_part, hover_power_W, parts
from octospar.codesign.parallel import on_dask
from octospar.codesign.sampling import arms_free, directions_of, distributions, sampler_for, screened_values
from octospar.codesign.screens import screen_point
from octospar.codesign.space import Candidate, Point, in_mode, point_key, rotor_set, thesis_point
from octospar.codesign.spec import CodesignSpec, geometry_path
from octospar.errors import InputError
from octospar.params import Config, from_dict, to_yaml
from octospar.studies.campaign.runner import dask_client, describe
from octospar.studies.campaign.runs import base_layers, layered_config, merge
from octospar.studies.tuning.study import requeue_interrupted

STUDY_DB = "study.sqlite3"


@dataclass
class CodesignRun:
    """What one invocation did: the study, the trials it screened and flew, the flights, the wall time."""

    study: optuna.Study
    folder: Path
    screened: int = 0
    flown: int = 0
    flights: int = 0
    reused: int = 0  #: trials that asked a flown point again and took its numbers
    wall_time_s: float = 0.0
    notes: list[str] = field(default_factory=list)


def base_config(spec: CodesignSpec, base_dir: Path = Path("."), source: str = "codesign spec") -> Config:
    """The config every candidate starts from (the spec's ``base``)."""
    name, layers = base_layers(spec, base_dir, source)
    return from_dict(layered_config(name, layers, source), source=source)


def open_study(spec: CodesignSpec, folder: Path, parallel: bool = False) -> optuna.Study:
    """Create or load the study in ``folder/study.sqlite3``; interrupted trials are failed and queued again.

    Raises
    ------
    InputError
        The storage cannot be opened, or the study was started with another spec (the budget aside).
    """
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = f"sqlite:///{folder / STUDY_DB}"
    try:
        study = optuna.create_study(study_name=spec.name, storage=storage, sampler=sampler_for(spec, parallel),
                                    directions=directions_of(spec), load_if_exists=True)  # fmt: skip
    except Exception as exc:  # sqlalchemy and optuna raise their own types
        raise InputError(f"cannot open {storage} ({describe(exc)})", "out") from None
    free = {"trials", "battery", "evaluation"}  # what may change: the search does not depend on them
    fingerprint = spec.model_dump_json(exclude=free)
    started = study.user_attrs.get("spec")
    if started is None:
        study.set_user_attr("spec", fingerprint)
    elif started != fingerprint:
        defaults = json.loads(CodesignSpec(name=spec.name).model_dump_json(exclude=free))  # a field added since
        old, new = merge(defaults, json.loads(started)), json.loads(fingerprint)
        differ = [k for k in dict.fromkeys([*old, *new]) if old.get(k) != new.get(k)]
        if differ:
            raise InputError(f"{folder}: the study there was started with another spec ({', '.join(differ)} differ); use "
                             "the same spec (only trials, battery and evaluation may change) or another --out", "out")  # fmt: skip
    requeue_interrupted(study, _kept)
    return study


def _kept(attrs: dict[str, Any]) -> dict[str, Any]:
    return {"thesis": True} if attrs.get("thesis") else {}


def counted(trial: FrozenTrial) -> bool:
    """A trial that used up budget: finished, screened or failed, not interrupted by a killed study."""
    done = (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)
    return trial.state in done and not trial.user_attrs.get("interrupted")


#: what a flown trial keeps of its objectives (a twin asked again copies them)
_OBJECTIVE_ATTRS = ("reach_m", "survival_m", "hover_power_W", "hover_time_min", "mission_depth_m", "worst_rotor",
                    "flights", "flight_wall_s")  # fmt: skip


def _jsonable(values: dict[str, Any]) -> dict[str, Any]:
    return json.loads(json.dumps(values, default=float))


def _write_trial(folder: Path, trial: optuna.Trial, cand: Candidate, metrics: dict[str, Any]) -> Path:
    out = folder / "trials" / f"{trial.number:04d}"
    out.mkdir(parents=True, exist_ok=True)
    cand.vehicle.save(out / "vehicle.json")
    (out / "config.yaml").write_text(to_yaml(cand.config), encoding="utf-8")
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float), encoding="utf-8")
    return out


def run_codesign(spec: CodesignSpec, folder: str | Path, *, base_dir: Path = Path("."), trials: int | None = None,
                 workers: int = 0, scheduler: str | None = None, source: str = "codesign spec",
                 on_trial: Callable[[FrozenTrial], None] | None = None) -> CodesignRun:  # fmt: skip
    """Run (or resume) a study until ``trials`` (default the spec's) trials have finished in all.

    Parameters
    ----------
    workers
        0 or 1: the flights one after another in this process; more: at once on a Dask LocalCluster of
        that many workers, one task per flight.
    scheduler
        ``tcp://host:port`` of a running Dask scheduler to use instead of a local cluster.
    on_trial
        Called with each trial when it is finished (screened or flown).

    Raises
    ------
    InputError
        A bad base, the base's own design outside the space's spans, or the storage.
    """
    from octospar.codesign.pareto import write_pareto

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    base = base_config(spec, base_dir, source)
    dists = distributions(spec, base)
    thesis = thesis_point(base, spec.space.directions, arms_free(spec)).to_dict()
    outside = [k for k, d in dists.items() if not d._contains(d.to_internal_repr(thesis[k]))]
    if outside:
        raise InputError(f"{source}: space.{outside[0]}: must contain the base's own design "
                         f"({thesis[outside[0]]}), so that it is flown beside the front", "space")  # fmt: skip
    for name in spec.space.rotors:  # an unknown set or an unreadable log stops the study before it starts
        rotor_set(name)
    parallel = workers > 1 or scheduler is not None
    study = open_study(spec, folder, parallel)
    starts = []  # the spec's points in the study's mode (a point without a rotor takes the base's)
    for k, given in enumerate(spec.start):
        try:
            p = in_mode(Point.from_dict(given, base), spec.space.directions, base, arms_free(spec)).to_dict()
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"{source}: start.{k}: incomplete point ({exc})", "start") from None
        bad = [name for name, d in dists.items() if name not in p or not d._contains(d.to_internal_repr(p[name]))]
        if bad:
            raise InputError(f"{source}: start.{k}: {bad[0]} is missing or outside the space", "start")
        starts.append(p)
    if not study.trials:
        study.enqueue_trial(thesis, user_attrs={"thesis": True})
        for p in starts:
            study.enqueue_trial(p)
    run = CodesignRun(study, folder)
    todo = max(0, (trials or spec.trials) - sum(counted(t) for t in study.get_trials(deepcopy=False)))
    t0 = time.perf_counter()
    cands: dict[int, tuple[optuna.Trial, Candidate]] = {}
    twins = {point_key(t.user_attrs.get("point")): t for t in study.get_trials(
        deepcopy=False, states=(TrialState.COMPLETE,)) if not t.user_attrs.get("same_as")
        and "screened" not in t.user_attrs}  # fmt: skip

    def finished(trial: optuna.Trial) -> None:
        if on_trial is not None:
            on_trial(study.get_trials(deepcopy=False)[trial.number])

    def ask() -> list[dict[str, Any]] | None:
        """The next trial's flights, or None when it was screened out or a twin of a flown trial (and told)."""
        trial = study.ask(dists)
        point = Point.from_dict(trial.params, base)
        twin = twins.get(point_key(point.to_dict()))
        if twin is not None:  # asked again (NSGA-II does): the same flights give the same numbers, so reuse them
            for key in ("point", "means", "screen", "screen_failed", *_OBJECTIVE_ATTRS, "folder"):
                trial.set_user_attr(key, twin.user_attrs.get(key))
            trial.set_user_attr("same_as", twin.number)
            study.tell(trial, list(twin.values))
            run.reused += 1
            finished(trial)
            return None
        cand, scr = screen_point(point, base, spec.screens.condition_max, spec.screens.casing_clearance_m,
                                 geometry_path(spec.reach.geometry, base_dir), spec.space.rotor_mass_kg)  # fmt: skip
        trial.set_user_attr("point", point.to_dict())
        if point.c:  # the tables show a free point's means
            trial.set_user_attr("means", {"c_top": point.c_top, "c_bottom": point.c_bottom, "b_frac": point.b_frac})
        trial.set_user_attr("screen", _jsonable(scr.values))
        is_thesis = bool(trial.user_attrs.get("thesis"))
        if cand is None or (not scr.passed and not is_thesis):
            trial.set_user_attr("screened", scr.reason)
            if spec.screens.as_constraints:  # infeasible: the sampler learns the screens from it
                study.tell(trial, screened_values(spec))
            else:  # not PRUNED: Optuna 4.9's multi-objective TPE fails on those
                study.tell(trial, state=TrialState.FAIL)
            run.screened += 1
            finished(trial)
            return None
        if not scr.passed:
            trial.set_user_attr("screen_failed", scr.reason)  # the reference is flown all the same
        cands[trial.number] = (trial, cand)
        return [{**p, "trial": trial.number} for p in parts(spec, cand, base_dir)]

    def told(number: int, results: list[dict[str, Any]]) -> None:
        trial, cand = cands.pop(number)
        obj = combine(results)
        obj["hover_power_W"] = hover_power_W(cand)
        obj["hover_time_min"] = spec.battery.hover_minutes(obj["hover_power_W"])
        metrics = {"trial": number, "point": cand.point.to_dict(), **obj, "screen": trial.user_attrs["screen"],
                   "screen_failed": trial.user_attrs.get("screen_failed"), "flights_detail": results,
                   "mass_kg": cand.config.vehicle.mass_kg, "rod_length_m": cand.config.vehicle.rod_length_m,
                   "inertia_kg_m2": list(cand.config.vehicle.inertia_kg_m2), "K_F_N": cand.vehicle.K_F_N}  # fmt: skip
        out = _write_trial(folder, trial, cand, metrics)
        for key in _OBJECTIVE_ATTRS:
            trial.set_user_attr(key, obj[key])
        trial.set_user_attr("folder", str(out.relative_to(folder)))
        values = [obj["reach_m"], obj["survival_m"], obj["hover_power_W"]]
        if spec.mission is not None:
            values.append(obj["mission_depth_m"])
        if any(math.isnan(v) for v in values):
            study.tell(trial, state=TrialState.FAIL)
        else:
            study.tell(trial, values)
            twins[point_key(cand.point.to_dict())] = study.get_trials(deepcopy=False)[number]
        run.flown += 1
        run.flights += len(results)
        finished(trial)

    if todo and not parallel:
        for _ in range(todo):
            flights = ask()
            if flights is not None:
                told(flights[0]["trial"], [fly_part(p) for p in flights])
    elif todo:
        with dask_client(workers if scheduler is None else None, scheduler) as client:
            slots = workers if scheduler is None else max(1, len(client.scheduler_info().get("workers", {})))
            on_dask(client, todo, slots, ask, told)
    run.wall_time_s = time.perf_counter() - t0
    if todo:  # what each invocation cost, for pareto.md: flights, wall time, workers
        runs = list(study.user_attrs.get("runs", []))
        runs.append({"workers": workers, "scheduler": scheduler, "flown": run.flown, "screened": run.screened,
                     "flights": run.flights, "wall_time_s": run.wall_time_s})  # fmt: skip
        study.set_user_attr("runs", runs)
    write_pareto(study, folder)
    return run

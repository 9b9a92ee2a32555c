"""One ``octospar tune`` invocation: open or resume the study, fly its trials, pick and write the best config."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from optuna.trial import FrozenTrial, TrialState

from octospar.params import from_dict, to_yaml
from octospar.studies.tuning.objective import Task, evaluate
from octospar.studies.tuning.space import Param, apply, check_paths, space_for
from octospar.studies.tuning.spec import TuningSpec
from octospar.studies.tuning.study import (
    STUDY_DB,
    base_config,
    best_trial,
    open_study,
    run_study,
    sampler_for,
)
from octospar.studies.tuning.surrogate import fit_and_optimise


def default_storage(folder: Path) -> str:
    """The SQLite storage URL of a tuning folder."""
    return f"sqlite:///{(folder / STUDY_DB).resolve()}"


def tune(spec: TuningSpec, folder: Path, *, storage: str | None = None, resume: bool = False, workers: int = 1,
         scheduler: str | None = None, validate_seeds: list[int] | None = None, study_name: str | None = None,
         on_start: Callable[[int], None] | None = None,
         on_trial: Callable[[FrozenTrial, FrozenTrial | None], None] | None = None,
         source: str = "spec") -> dict[str, Any]:  # fmt: skip
    """Run a tuning study to its budget and write ``best.yaml`` into ``folder``.

    Parameters
    ----------
    storage
        Optuna storage URL (default: ``folder/study.sqlite3``).
    resume
        Continue the study in ``storage`` (its interrupted trials are flown again).
    workers, scheduler
        Trials in flight at once (1: in this process; more: a Dask LocalCluster), or a running
        Dask scheduler's address.
    validate_seeds
        Fly the best config's objective flights on these seeds too (held-out seeds).

    Returns
    -------
    dict
        JSON-ready summary: counts, best trial (params and config paths), surrogate, validation,
        storage, timings.

    Raises
    ------
    InputError
        Bad spec values, storage, scheduler or an existing study without ``resume``.
    """
    space = space_for(spec.controller, spec.parameters, source)  # bad input fails before any storage is made
    check_paths(base_config(spec, source)[0], space)
    storage = storage or default_storage(folder)
    surrogate = spec.mode == "surrogate"
    sampler = sampler_for(spec, parallel=workers > 1 or scheduler is not None, training=surrogate)
    study = open_study(spec, storage, resume=resume, sampler=sampler, study_name=study_name)
    budget = spec.training if surrogate else spec.trials
    run = run_study(spec, study, budget, workers=workers, scheduler=scheduler, on_start=on_start, on_trial=on_trial,
                    source=source)  # fmt: skip
    trials = study.get_trials(deepcopy=False)
    info: dict[str, Any] = {
        "name": study.study_name, "controller": spec.controller, "mode": spec.mode,
        "sampler": "thesis-random + eiplus on the GP" if surrogate else spec.sampler,
        "objective": spec.objective.model_dump(), "storage": storage, "folder": str(folder),
        "trials": len(trials), "complete": sum(t.state == TrialState.COMPLETE for t in trials),
        "failed": sum(t.state == TrialState.FAIL and not t.user_attrs.get("interrupted") for t in trials),
        "interrupted": sum(bool(t.user_attrs.get("interrupted")) for t in trials),
        "infeasible": sum(t.state == TrialState.COMPLETE and not t.user_attrs.get("feasible", True) for t in trials),
        "executed": run.executed, "wall_time_s": run.wall_time_s, "startup_s": run.startup_s,
        "trials_per_minute": run.trials_per_minute, "notes": run.notes,
        "values": [t.value if t.state == TrialState.COMPLETE and t.user_attrs.get("feasible", True) else None
                   for t in trials if not t.user_attrs.get("interrupted")],
        "compiled": [t.user_attrs.get("compiled") for t in trials if t.user_attrs.get("wall_s") is not None],
        "trial_wall_s": [t.user_attrs.get("wall_s") for t in trials if t.user_attrs.get("wall_s") is not None],
        "flight_wall_s": [sum(f["wall_time_s"] for f in t.user_attrs.get("flights") or []) for t in trials
                          if t.user_attrs.get("wall_s") is not None],
    }  # fmt: skip
    if info["complete"] and info["infeasible"] == info["complete"]:
        info["notes"].append("every trial was infeasible (see objective.constraint), so the sampler searched at random")
    params: dict[str, Any] | None = None
    if surrogate:
        sur = fit_and_optimise(spec, study, run.space)
        params = sur.params
        flown = evaluate(Task(-1, apply(run.base, run.space, params), spec.objective.model_dump()))
        info["surrogate"] = {**sur.__dict__, "threshold": sur.threshold if math.isfinite(sur.threshold) else None,
                             "flown": flown["value"], "flown_feasible": flown["feasible"]}  # fmt: skip
        info["best"] = _best(None, sur.predicted, params, run.space)
    else:
        bt = best_trial(study)
        if bt is not None:
            params = bt.params
            info["best"] = _best(bt.number, float(bt.value), params, run.space)  # type: ignore[arg-type]
    if params is not None:
        config = apply(run.base, run.space, params)
        path = folder / "best.yaml"
        header = (f"# octospar tune {spec.controller}: study {study.study_name!r}, {info['best']['value']:.6g} "
                  f"({spec.objective.kind}); every command takes it with --config\n")  # fmt: skip
        path.write_text(header + to_yaml(from_dict(config)), encoding="utf-8")
        info["best_config"] = str(path)
        if validate_seeds:
            objective = {**spec.objective.model_dump(), "seeds": list(validate_seeds)}
            result = evaluate(Task(-2, config, objective))
            info["validation"] = {"seeds": list(validate_seeds), **result}
    return info


def _best(number: int | None, value: float, params: dict[str, Any], space: list[Param]) -> dict[str, Any]:
    by_name = {p.name: p for p in space}
    return {"number": number, "value": value if math.isfinite(value) else None, "params": params,
            "config_values": {k: by_name[k].config_value(v) for k, v in params.items()},
            "paths": {k: by_name[k].path for k in params}}  # fmt: skip

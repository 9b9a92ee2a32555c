"""Tuning studies that last: Optuna storage, resume after a crash, trials flown here or on Dask workers.

The study process asks the sampler for each trial's parameters, hands the flights to a worker and
tells the study the result the moment it comes back, so the storage (SQLite in the run folder by
default) holds every finished trial. A study killed mid-trial leaves that trial RUNNING; ``resume``
marks it failed (``interrupted``) and queues its parameters again, so no finished trial is lost or
flown twice. A worker that dies is retried by Dask; after ``KilledWorker`` the trial fails with
the reason "worker died".
"""

from __future__ import annotations

import logging
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import optuna
from optuna.trial import FrozenTrial, TrialState

from octospar.errors import InputError
from octospar.params import from_dict, to_dict
from octospar.studies.campaign.runner import dask_client, describe
from octospar.studies.campaign.runs import base_layers, layered_config
from octospar.studies.tuning.eiplus import EIPlusSampler, ThesisRandomSampler
from octospar.studies.tuning.objective import Task, evaluate, merge
from octospar.studies.tuning.space import Param, apply, current_values, space_for
from octospar.studies.tuning.spec import TuningSpec

STUDY_DB = "study.sqlite3"
Evaluate = Callable[[Task], dict[str, Any]]


def base_config(spec: TuningSpec, source: str = "spec") -> tuple[dict[str, Any], list[str]]:
    """The full config dict every trial starts from, and notes on what was changed to fly the tuned block.

    A cascade block (``attitude``, ``position``) is tuned in the cascade: a base that flies the pose
    NMPC is switched to ``loop.controller: cascade`` (noted).
    """
    name, layers = base_layers(spec, Path("."), source)
    config = layered_config(name, layers, source)
    notes = []
    flies = config["loop"]["controller"]
    wanted = "pose" if spec.controller == "pose" else "cascade"
    if flies != wanted:
        config["loop"]["controller"] = wanted
        notes.append(f"the base flies loop.controller: {flies}; set to {wanted} to fly the tuned block")
    return to_dict(from_dict(config, source=source)), notes


def sampler_for(spec: TuningSpec, *, parallel: bool = False, training: bool = False) -> optuna.samplers.BaseSampler:
    """The spec's sampler; ``training``: the thesis's random draws (Eq. 7.4-7.5).

    Raises
    ------
    InputError
        ``gp`` without torch installed.
    """
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)  # constraints_func
    if training:
        return ThesisRandomSampler(spec.seed)
    if spec.sampler == "eiplus":
        return EIPlusSampler(spec.seed, spec.startup_trials, spec.exploration_ratio)
    if spec.sampler == "tpe":
        return optuna.samplers.TPESampler(seed=spec.seed, n_startup_trials=spec.startup_trials, constant_liar=parallel,
                                          constraints_func=feasibility)  # fmt: skip
    if spec.sampler == "random":
        return optuna.samplers.RandomSampler(seed=spec.seed)
    try:
        import torch  # noqa: F401
    except ImportError:
        raise InputError("sampler gp (optuna's GPSampler) needs torch: pip install 'octospar[torch]'",
                         "sampler") from None  # fmt: skip
    return optuna.samplers.GPSampler(seed=spec.seed, n_startup_trials=spec.startup_trials, constraints_func=feasibility)


def open_study(spec: TuningSpec, storage: str, *, resume: bool, sampler: optuna.samplers.BaseSampler,
               study_name: str | None = None) -> optuna.Study:  # fmt: skip
    """Create the study, or load it with ``resume``; interrupted trials are failed and queued again.

    Raises
    ------
    InputError
        The storage cannot be opened or written; the study exists without ``resume``; ``resume``
        with a different spec than the study was started with.
    """
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    name = study_name or spec.name
    fingerprint = spec.model_dump_json(exclude={"trials", "training", "iterations"})  # a budget may grow
    try:
        store = optuna.storages.RDBStorage(storage) if "://" in storage else optuna.storages.get_storage(storage)
        exists = name in {s.study_name for s in store.get_all_studies()}
        trials = optuna.load_study(study_name=name, storage=store).trials if exists else []
        n = sum(t.state != TrialState.WAITING for t in trials)
        if n and not resume:  # an empty study (one that stopped before its first trial) is simply taken up
            raise InputError(f"study {name!r} already exists in {storage} with {n} trials; pass --resume to "
                             "continue it, or choose another --out or --storage")  # fmt: skip
        study = optuna.create_study(study_name=name, storage=store, sampler=sampler, direction="minimize",
                                    load_if_exists=True)  # fmt: skip
    except InputError:
        raise
    except Exception as exc:  # sqlalchemy and optuna raise their own types for a bad or unwritable URL
        raise InputError(f"cannot open {storage} ({describe(exc)})", "storage") from None
    started = study.user_attrs.get("spec")
    if started is None:
        study.set_user_attr("spec", fingerprint)
    elif started != fingerprint:
        raise InputError(f"study {name!r} was started with another spec; resume it with the same settings "
                         "or choose another --out", "resume")  # fmt: skip
    requeue_interrupted(study)
    return study


def requeue_interrupted(study: optuna.Study, keep: Callable[[dict[str, Any]], dict[str, Any]] | None = None) -> None:
    """Fail the trials a killed study left RUNNING (user attr ``interrupted``) and queue their parameters
    again (``requeued_from``, and what ``keep`` returns of their user attrs)."""
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study._storage.set_trial_user_attr(t._trial_id, "interrupted", True)
        study._storage.set_trial_state_values(t._trial_id, TrialState.FAIL)
        if t.params:  # killed while flying; one killed while its parameters were drawn never flew
            kept = keep(t.user_attrs) if keep is not None else {}
            study.enqueue_trial(t.params, user_attrs={"requeued_from": t.number, **kept})


def counted(trial: FrozenTrial) -> bool:
    """A trial that used up budget: finished, and not interrupted by a killed study."""
    return trial.state in (TrialState.COMPLETE, TrialState.FAIL) and not trial.user_attrs.get("interrupted")


def best_trial(study: optuna.Study) -> FrozenTrial | None:
    """The feasible complete trial with the smallest value."""
    ok = [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
          if t.user_attrs.get("feasible", True) and t.value is not None and math.isfinite(t.value)]  # fmt: skip
    return min(ok, key=lambda t: t.value) if ok else None  # type: ignore[arg-type, return-value]


@dataclass
class StudyRun:
    """What one invocation did to a study."""

    study: optuna.Study
    space: list[Param]
    base: dict[str, Any]
    executed: int
    wall_time_s: float
    startup_s: float
    notes: list[str] = field(default_factory=list)

    @property
    def trials_per_minute(self) -> float | None:
        """Trials finished by this invocation per minute of its wall time [1/min]."""
        return 60.0 * self.executed / self.wall_time_s if self.executed and self.wall_time_s > 0 else None


def feasibility(trial: FrozenTrial) -> list[float]:
    """Optuna's constraint values of a trial: [0] feasible, [1] not (for TPE, GPSampler and the plots)."""
    return [0.0 if trial.user_attrs.get("feasible", True) else 1.0]


def _tell(study: optuna.Study, trial: optuna.Trial, result: dict[str, Any]) -> None:
    for key in ("feasible", "flights", "error", "wall_s", "compiled"):
        trial.set_user_attr(key, result.get(key))
    # what Optuna's constrained samplers record, so its plots grey out infeasible trials for every sampler
    study._storage.set_trial_system_attr(trial._trial_id, "constraints", [0.0 if result.get("feasible") else 1.0])
    value = result.get("value")
    if result.get("error") or value is None or not math.isfinite(value):
        study.tell(trial, state=TrialState.FAIL)
    else:
        study.tell(trial, value)


def run_study(spec: TuningSpec, study: optuna.Study, budget: int, *, workers: int = 1, scheduler: str | None = None,
              on_start: Callable[[int], None] | None = None,
              on_trial: Callable[[FrozenTrial, FrozenTrial | None], None] | None = None,
              evaluate_fn: Evaluate = evaluate, source: str = "spec") -> StudyRun:  # fmt: skip
    """Fly trials until ``budget`` of them have finished (earlier invocations count).

    Parameters
    ----------
    workers
        1 flies the trials in this process; more, on a Dask LocalCluster of that many workers, one task
        per flight (with one more queued, so a worker that finishes starts the next flight at once).
    scheduler
        ``tcp://host:port`` of a running Dask scheduler to use instead of a local cluster.
    on_start, on_trial
        Called with the number of trials to fly, and after each with the trial and the best so far.
    evaluate_fn
        Flies a :class:`Task` (:func:`evaluate`); for tests.
    """
    space = space_for(spec.controller, spec.parameters, source)
    base, notes = base_config(spec, source)
    distributions = {p.name: p.distribution() for p in space}
    if spec.start_from_base and not study.trials and spec.mode == "closed-loop":
        start = current_values(base, space)
        if start is not None:  # the first trial flies the base as it is: the study can only improve on it
            study.enqueue_trial(start, user_attrs={"base": True})
        else:
            notes.append("the base's own values lie outside the spans, so no trial flies them")
    todo = max(0, budget - sum(counted(t) for t in study.get_trials(deepcopy=False)))
    if on_start is not None:
        on_start(todo)
    objective = spec.objective.model_dump()

    def ask() -> tuple[optuna.Trial, Task]:
        trial = study.ask(distributions)
        config = apply(base, space, trial.params)
        return trial, Task(trial.number, config, objective)

    def told(trial: optuna.Trial, result: dict[str, Any]) -> None:
        _tell(study, trial, result)
        if on_trial is not None:
            on_trial(study.get_trials(deepcopy=False)[trial.number], best_trial(study))

    t0, startup, done = time.perf_counter(), 0.0, 0
    if todo and workers <= 1 and scheduler is None:
        for _ in range(todo):
            trial, task = ask()
            told(trial, evaluate_fn(task))
            done += 1
    elif todo:
        with dask_client(workers, scheduler) as client:
            startup = time.perf_counter() - t0
            done = _on_dask(client, todo, max(workers, 1) if scheduler is None else _n_workers(client), ask, told,
                            evaluate_fn)  # fmt: skip
    return StudyRun(study, space, base, done, time.perf_counter() - t0, startup, notes)


def _n_workers(client: Any) -> int:
    return max(1, len(client.scheduler_info().get("workers", {})))


def _on_dask(client: Any, todo: int, slots: int, ask: Callable[[], tuple[optuna.Trial, Task]],
             told: Callable[[optuna.Trial, dict[str, Any]], None], evaluate_fn: Evaluate) -> int:  # fmt: skip
    """Fly ``todo`` trials, each as one task per flight, keeping one flight queued beyond ``slots``
    busy workers: a trial's seeds fly side by side, so few trials are pending when the sampler is
    asked, and the study does not end waiting on one worker's last whole trial."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    logging.getLogger("distributed").setLevel(logging.ERROR)
    running: dict[str, tuple[int, int]] = {}  # future -> (trial number, part)
    trials: dict[int, tuple[optuna.Trial, Task, list[dict[str, Any] | None]]] = {}
    queue = as_completed()
    asked = done = pending = 0

    def top_up() -> None:
        nonlocal asked, pending
        while asked < todo and pending <= slots:
            trial, task = ask()
            parts = task.parts()
            trials[trial.number] = (trial, task, [None] * len(parts))
            for i, part in enumerate(parts):  # Dask starts them in the order submitted
                future = client.submit(evaluate_fn, part, pure=False)
                running[future.key] = (trial.number, i)
                queue.add(future)
            asked, pending = asked + 1, pending + len(parts)

    top_up()
    for future in queue:
        number, i = running.pop(future.key)
        try:
            result = future.result()
        except Exception as exc:  # KilledWorker: the worker died (after Dask's retries)
            error = "worker died" if isinstance(exc, KilledWorker) else describe(exc)
            result = {"value": math.nan, "feasible": False, "error": error, "flights": []}
        future.release()
        pending -= 1
        trial, task, results = trials[number]
        results[i] = result
        if all(r is not None for r in results):
            del trials[number]
            told(trial, merge(task, [r for r in results if r is not None]))
            done += 1
        top_up()
    return done

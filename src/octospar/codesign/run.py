"""A co-design study from a spec file or mapping to its summary (what the API and the command return)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from octospar.codesign.evaluate import evaluate_study
from octospar.codesign.pareto import flown, front
from octospar.codesign.spec import CodesignSpec, load_codesign, parse_codesign
from octospar.codesign.study import CodesignRun, counted, run_codesign


def _row(t: Any) -> dict[str, Any]:
    reach, surv, power, *mission = t.values
    return {"trial": t.number, "point": t.user_attrs.get("point"), "reach_m": reach, "survival_m": surv,
            "hover_power_W": power, "mission_depth_m": mission[0] if mission else None, "sum_abs_V": t.user_attrs.get("screen", {}).get("sum_abs_V"),
            "screen_failed": t.user_attrs.get("screen_failed"), "folder": t.user_attrs.get("folder")}  # fmt: skip


def summary(spec: CodesignSpec, run: CodesignRun) -> dict[str, Any]:
    """JSON-ready counts, the front, the base's design (trial 0) and this invocation's flights and wall time."""
    trials = run.study.get_trials(deepcopy=False)
    base = [_row(t) for t in flown(run.study) if t.user_attrs.get("thesis")]
    return {"name": spec.name, "folder": str(run.folder), "trials": sum(map(counted, trials)),
            "flown": len(flown(run.study)), "screened": sum(bool(t.user_attrs.get("screened")) for t in trials),
            "this_run": {"flown": run.flown, "screened": run.screened, "reused": run.reused}, "flights": run.flights,
            "wall_time_s": run.wall_time_s, "front": [_row(t) for t in front(run.study)],
            "base": base[0] if base else None, "pareto_md": str(run.folder / "pareto.md"),
            "pareto_png": str(run.folder / "pareto.png") if (run.folder / "pareto.png").is_file() else None}  # fmt: skip


def codesign(spec: str | Path | dict[str, Any], folder: str | Path | None = None, *, trials: int | None = None,
             workers: int = 0, scheduler: str | None = None,
             evaluate: Sequence[int] | None = None) -> dict[str, Any]:  # fmt: skip
    """Run or resume a co-design study (see :func:`octospar.codesign.study.run_codesign`); its :func:`summary`.

    Parameters
    ----------
    spec
        A co-design spec (YAML file, or mapping; a file's ``base.config`` is relative to it).
    folder
        The study folder (default ``runs/codesign-NAME``); the storage there is resumed.
    trials
        Trials in all, earlier invocations' included (default: the spec's).
    workers
        Flights at once: 0 or 1 one after another in this process, more on a Dask LocalCluster.
    scheduler
        A running Dask scheduler's address, instead of a local cluster.
    evaluate
        Seeds reserved for evaluation: then fly the front and the base again on them
        (:func:`~octospar.codesign.evaluate.evaluate_study`); its summary under ``evaluation``.
    """
    is_map = isinstance(spec, dict)
    s = parse_codesign(spec) if is_map else load_codesign(Path(spec))  # type: ignore[arg-type]
    base_dir, source = (Path("."), "codesign spec") if is_map else (Path(spec).parent, str(spec))  # type: ignore[arg-type]
    where = Path(folder) if folder is not None else Path("runs") / f"codesign-{s.name}"
    run = run_codesign(s, where, base_dir=base_dir, trials=trials, workers=workers, scheduler=scheduler,
                       source=source)  # fmt: skip
    out = summary(s, run)
    if evaluate is not None:
        ev = evaluate_study(s, where, evaluate, base_dir=base_dir, workers=workers, scheduler=scheduler, source=source)
        out["evaluation"] = {k: ev[k] for k in ("flights", "meets", "evaluation_md", "evaluation_json")}
    return out

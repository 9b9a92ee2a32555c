"""Samplers side by side: the same spec and budget, each sampler repeated with its own seed, in one storage."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from octospar.studies.tuning.run import tune
from octospar.studies.tuning.spec import TuningSpec


def compare(spec: TuningSpec, folder: Path, samplers: list[str], repeats: int, *, storage: str | None = None,
            resume: bool = False, workers: int = 1, scheduler: str | None = None,
            on_study: Callable[[str], None] | None = None, source: str = "spec") -> dict[str, Any]:  # fmt: skip
    """Run ``spec`` once per sampler and repeat (sampler seed = spec seed + repeat), closed loop.

    Returns
    -------
    dict
        ``studies`` (each study's summary), ``curves`` (sampler -> best value so far against trial,
        one list per repeat) and ``final`` (sampler -> best value of each repeat).
    """
    studies: list[dict[str, Any]] = []
    curves: dict[str, list[list[float | None]]] = {}
    final: dict[str, list[float | None]] = {}
    for sampler in samplers:
        curves[sampler], final[sampler] = [], []
        for r in range(repeats):
            s = spec.model_copy(update={"sampler": sampler, "seed": spec.seed + r, "mode": "closed-loop"})
            name = f"{spec.name}-{sampler}-{r}"
            if on_study is not None:
                on_study(name)
            sub = folder / name
            sub.mkdir(parents=True, exist_ok=True)
            info = tune(s, sub, storage=storage, resume=resume, workers=workers, scheduler=scheduler,
                        study_name=name, source=source)  # fmt: skip
            studies.append(info)
            curves[sampler].append(info["values"])
            final[sampler].append(info["best"]["value"] if info.get("best") else None)
    return {"studies": studies, "curves": curves, "final": final}

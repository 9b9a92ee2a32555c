"""``octospar tune attitude|position|pose``: Bayesian tuning of an MPC, resumable, here or on Dask."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import typer

from octospar.cli.app import (
    PRESET_NAMES,
    JsonOpt,
    PresetName,
    app,
    choice,
    console,
    emit,
    finite,
    parse_seeds,
    preset_option,
)
from octospar.errors import InputError
from octospar.params.environment import GEOMETRY_HELP

#: the choices of a tuning spec (:class:`octospar.studies.tuning.TuningSpec`; a test checks that they agree)
CONTROLLERS = ("attitude", "position", "pose")
Controller = Literal["attitude", "position", "pose"]
MODES = ("closed-loop", "surrogate")
Mode = Literal["closed-loop", "surrogate"]
SAMPLERS = ("eiplus", "tpe", "random", "gp")
Sampler = Literal["eiplus", "tpe", "random", "gp"]
OBJECTIVES = ("eq7.6", "eq7.12", "peak", "reach")
Objective = Literal["eq7.6", "eq7.12", "peak", "reach"]


@app.command()
def tune(
    controller: Annotated[
        Controller,
        typer.Argument(metavar="CONTROLLER", parser=choice(CONTROLLERS, "controller"), help="The MPC to tune."),
    ],
    spec: Annotated[
        Path | None, typer.Option("--spec", metavar="FILE", help="Tuning spec (YAML): base, objective, parameters.")
    ] = None,
    mode: Annotated[
        Mode | None,
        typer.Option(
            "--mode",
            parser=choice(MODES, "mode"),
            help="Fly every trial, or the thesis's surrogate (default: the spec's, closed-loop).",
        ),
    ] = None,
    sampler: Annotated[
        Sampler | None,
        typer.Option(
            "--sampler", parser=choice(SAMPLERS, "sampler"), help="Default the spec's, eiplus; gp needs torch."
        ),
    ] = None,
    trials: Annotated[
        int | None, typer.Option("--trials", metavar="N", min=1, help="Closed loop: trials to fly.")
    ] = None,
    training: Annotated[
        int | None, typer.Option("--training", metavar="N", min=2, help="Surrogate: training flights.")
    ] = None,
    objective: Annotated[
        Objective | None,
        typer.Option(
            "--objective",
            parser=choice(OBJECTIVES, "objective"),
            help="What a trial scores (default: the spec's, eq7.6).",
        ),
    ] = None,
    geometry: Annotated[str | None, typer.Option("--geometry", help=GEOMETRY_HELP)] = None,
    seeds: Annotated[
        str | None, typer.Option("--seeds", metavar="SEEDS", help="Flight seeds of every trial, e.g. 0,1,2.")
    ] = None,
    validate: Annotated[
        str | None,
        typer.Option(
            "--validate", metavar="SEEDS", help="Fly the best config on these held-out seeds, e.g. 10000,10001."
        ),
    ] = None,
    preset: Annotated[
        PresetName | None,
        preset_option(f"Base preset: {', '.join(PRESET_NAMES)} (default: the spec's, octospar)."),
    ] = None,
    config: Annotated[
        Path | None, typer.Option("--config", metavar="FILE", help="Base config file (YAML), over --preset.")
    ] = None,
    seed: Annotated[int | None, typer.Option("--seed", metavar="N", min=0, help="Seed of the sampler.")] = None,
    out: Annotated[
        Path | None, typer.Option("--out", metavar="DIR", help="Tuning folder (default runs/tune-NAME).")
    ] = None,
    storage: Annotated[
        str | None, typer.Option("--storage", metavar="URL", help="Optuna storage URL (default: SQLite in --out).")
    ] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue the study after an interrupt or crash.")] = False,
    workers: Annotated[
        int,
        typer.Option(
            "--workers",
            metavar="N",
            min=0,
            help="Flights at once, each in a Dask worker process when "
            "more than 1; 1: one after another in this process.",
        ),
    ] = 1,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", metavar="URL", help="Use a running Dask scheduler (tcp://HOST:PORT).")
    ] = None,
    compare: Annotated[
        str | None,
        typer.Option(
            "--compare",
            metavar="SAMPLERS",
            help=f"Samplers to run side by side with the same budget, e.g. eiplus,tpe,random ({', '.join(SAMPLERS)}).",
        ),
    ] = None,
    repeats: Annotated[
        int, typer.Option("--repeats", metavar="N", min=1, help="With --compare: studies per sampler.")
    ] = 3,
    json_out: JsonOpt = False,
) -> None:
    """Tune an MPC's weights (and horizons) by Bayesian optimisation; writes best.yaml, plots and a report."""
    from octospar.studies.tuning import load_tuning_spec

    overrides: dict[str, Any] = {"controller": controller}
    for key, value in (("mode", mode), ("sampler", sampler), ("trials", trials), ("training", training),
                       ("seed", seed), ("objective.kind", objective), ("objective.geometry", geometry)):  # fmt: skip
        if value is not None:
            overrides[key] = value
    if seeds is not None:
        overrides["objective.seeds"] = parse_seeds(seeds, "--seeds")
    if preset is not None:
        overrides["base.preset"] = preset
    if config is not None:
        overrides["base.config"] = str(config)
    workers = max(workers, 1)  # 0, as for campaign, is "none beside this process"
    s = load_tuning_spec(spec, overrides)
    samplers = _samplers(compare) if compare is not None else None  # bad input writes no folder
    folder = out if out is not None else Path("runs") / f"tune-{s.name}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "spec.yaml").write_text(_spec_yaml(s), encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{folder}: cannot write the tuning folder ({exc.strerror or exc})", "out") from None
    source = str(spec) if spec is not None else "spec"
    if samplers is not None:
        _compare(s, folder, samplers, repeats, storage, resume, workers, scheduler, source, json_out)
        return
    info = _run(s, folder, storage, resume, workers, scheduler, parse_seeds(validate, "--validate"), source, json_out)
    if json_out:
        emit(info)
        return
    best = info.get("best")
    console.print(f"{info['name']}: {info['complete']} complete, {info['failed']} failed, "
                  f"{info['infeasible']} infeasible; this run flew {info['executed']} in {info['wall_time_s']:.1f} s")  # fmt: skip
    for note in info["notes"]:
        console.print(f"note: {note}")
    if best is not None:
        console.print(
            f"best value {best['value']:.6g}: " + ", ".join(f"{k} = {v:.4g}" for k, v in best["params"].items())
        )
        console.print(f"config: {info['best_config']}; report: {info['report']}")


def _spec_yaml(spec: Any) -> str:
    import yaml

    return yaml.safe_dump(spec.model_dump(mode="json", by_alias=True), sort_keys=False)


def _run(s, folder: Path, storage, resume, workers, scheduler, validate, source: str, quiet: bool) -> dict[str, Any]:
    import optuna

    from octospar.report.tuning import write_plots, write_tuning_report
    from octospar.studies.tuning import tune
    from octospar.studies.tuning.run import default_storage

    if quiet:
        info = tune(s, folder, storage=storage, resume=resume, workers=workers, scheduler=scheduler,
                    validate_seeds=validate, source=source)  # fmt: skip
    else:
        info = _with_bar(s, folder, storage, resume, workers, scheduler, validate, source)
    study = optuna.load_study(study_name=info["name"], storage=storage or default_storage(folder))
    info["plots"], info["skipped_plots"] = write_plots(study, folder)
    info["report"] = str(write_tuning_report(folder, info))
    return info


def _with_bar(s, folder: Path, storage, resume, workers, scheduler, validate, source: str) -> dict[str, Any]:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from octospar.studies.tuning import tune

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True) as bar:
        task = bar.add_task(f"tune {s.controller}", total=None)

        def on_trial(trial, best) -> None:
            shown = "-" if best is None else f"{best.value:.5g} (trial {best.number})"
            bar.update(task, advance=1, description=f"tune {s.controller}: best {shown}")

        return tune(s, folder, storage=storage, resume=resume, workers=workers, scheduler=scheduler,
                    validate_seeds=validate, source=source, on_start=lambda n: bar.update(task, total=n),
                    on_trial=on_trial)  # fmt: skip


def _samplers(text: str) -> list[str]:
    """The samplers of ``--compare`` (raises InputError naming the bad one)."""
    samplers = [x for x in text.replace(",", " ").split() if x]
    if not samplers:
        raise InputError(f"--compare: no sampler in {text!r}; choose from {', '.join(SAMPLERS)}")
    try:
        return [choice(SAMPLERS, "sampler")(x) for x in samplers]
    except ValueError as exc:
        raise InputError(f"--compare: {exc}") from None


def _compare(s, folder: Path, samplers: list[str], repeats: int, storage, resume, workers, scheduler, source: str,
             quiet: bool) -> None:  # fmt: skip
    import json

    from octospar.report.tuning import best_so_far, comparison_figure
    from octospar.studies.tuning import compare

    result = compare(s, folder, samplers, repeats, storage=storage, resume=resume, workers=workers, scheduler=scheduler,
                     on_study=None if quiet else lambda name: console.print(f"study {name}"), source=source)  # fmt: skip
    curves = {k: [best_so_far(v) for v in runs] for k, runs in result["curves"].items()}
    figure = comparison_figure(curves, folder / "compare.png", f"best value so far ({s.objective.kind})")
    summary = {"samplers": samplers, "repeats": repeats, "trials": s.trials, "final": result["final"],
               "curves": curves, "figure": str(folder / figure)}  # fmt: skip
    (folder / "compare.json").write_text(json.dumps(finite(summary), indent=2, default=float, allow_nan=False),
                                         encoding="utf-8")  # fmt: skip
    if quiet:
        emit(summary)
        return
    for k, v in result["final"].items():
        console.print(f"{k}: best of each repeat " + ", ".join("-" if x is None else f"{x:.5g}" for x in v))
    console.print(f"figure: {folder / figure}")

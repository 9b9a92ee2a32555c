"""``octospar campaign SPEC.yaml``: a Monte Carlo campaign on Dask, resumable, with its statistics and report."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from octospar.cli.app import JsonOpt, app, console, emit
from octospar.errors import InputError


@app.command()
def campaign(
    spec: Annotated[
        Path,
        typer.Argument(
            metavar="SPEC",
            help="Campaign spec (YAML): its `base` is the config (a preset or a file, "
            "so there is no --config), then flight, axes, samples, metrics.",
        ),
    ],
    out: Annotated[
        Path | None,
        typer.Option("--out", metavar="DIR", help="Campaign folder (default runs/campaign-NAME; a re-run resumes)."),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            metavar="N",
            min=0,
            help="Flights at once, each in a Dask worker process when "
            "more than 1; 1: one after another in this process (default: one per CPU).",
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", metavar="URL", help="Use a running Dask scheduler (tcp://HOST:PORT)."),
    ] = None,
    max_runs: Annotated[
        int | None, typer.Option("--max-runs", metavar="N", min=1, help="Fly at most N of the runs to do.")
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Fly every run of a campaign spec (skipping those already in the folder) and write its statistics."""
    from octospar.report.campaign import write_campaign_report
    from octospar.studies.campaign import expand, load_spec, run_campaign, summarize

    if workers is not None and workers <= 1:
        workers = 0  # the library's "no worker processes": one flight after another, here
    s = load_spec(spec)
    runs = expand(s, spec.parent, str(spec))
    folder = out if out is not None else Path("runs") / f"campaign-{s.name}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "spec.yaml").write_text(spec.read_text(encoding="utf-8"), encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{folder}: cannot write the campaign folder ({exc.strerror or exc})", "out") from None
    if json_out:
        result = run_campaign(runs, folder, metrics=s.metrics, workers=workers, scheduler=scheduler, max_runs=max_runs)
    else:
        result = _with_bar(runs, folder, s.metrics, workers, scheduler, max_runs)
    summary = summarize(runs, result.results, s.metrics)
    report = write_campaign_report(folder, s.name, summary)
    info = {"name": s.name, "folder": str(folder), "report": str(report), "skipped": result.skipped,
            "executed": result.executed, "pending": len(runs) - summary["finished"],
            "runs_per_minute": result.runs_per_minute, "wall_time_s": result.wall_time_s,
            "startup_s": result.startup_s}  # fmt: skip
    if json_out:
        emit({**summary, **info})
        return
    _print(summary, info)


def _with_bar(runs, folder: Path, metrics: list[str], workers, scheduler, max_runs):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from octospar.studies.campaign import run_campaign

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True) as bar:
        task = bar.add_task("campaign", total=None)
        failed = 0

        def on_result(row: dict[str, Any]) -> None:
            nonlocal failed
            failed += not row["success"]
            bar.update(task, advance=1, description=f"campaign ({failed} unsuccessful)")

        return run_campaign(runs, folder, metrics=metrics, workers=workers, scheduler=scheduler, max_runs=max_runs,
                            on_start=lambda n: bar.update(task, total=n), on_result=on_result)  # fmt: skip


def _print(summary: dict[str, Any], info: dict[str, Any]) -> None:
    from rich.table import Table

    rate = summary["success_rate"]
    lo, hi = summary["ci95"]
    shown = "-" if rate is None else f"{rate:.1%} (95 % CI {lo:.1%} to {hi:.1%})"
    console.print(f"{info['name']}: {summary['finished']}/{summary['runs']} runs done ({info['skipped']} already, "
                  f"{info['executed']} now, {summary['failed']} failed); success {shown}")  # fmt: skip
    table = Table("cell", "runs", "done", "success", "95 % CI", "reach p50 [m]")
    for c in summary["cells"]:
        r, (lo, hi), p = c["success_rate"], c["ci95"], c["reach_percentiles"]
        table.add_row(c["label"], str(c["runs"]), str(c["finished"]), "-" if r is None else f"{r:.1%}",
                      f"{lo:.2f}-{hi:.2f}", "-" if p is None else f"{p['p50']:.2f}")  # fmt: skip
    console.print(table)
    for cause, n in summary["failure_modes"].items():
        console.print(f"unsuccessful: {n} x {cause}")
    if info["runs_per_minute"] is None:
        console.print(f"nothing left to fly; report: {info['report']}")
    else:
        console.print(f"{info['wall_time_s']:.1f} s, {info['runs_per_minute']:.1f} runs/min; report: {info['report']}")

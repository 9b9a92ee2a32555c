"""``octospar inspect SPEC`` (fly a mission, or a campaign of it) and ``octospar safe-depth SPEC``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from octospar.cli.app import JsonOpt, app, console, emit
from octospar.cli.flight_cmds import with_progress
from octospar.errors import InputError

SpecArg = Annotated[Path, typer.Argument(metavar="SPEC", help="Mission spec (YAML): stations, limits, the way back.")]
WorkersOpt = Annotated[
    int | None,
    typer.Option(
        "--workers",
        metavar="N",
        min=0,
        help="Flights at once, each in a Dask worker process when more than 1; 0 or 1: one after another in "
        "this process (default: one per CPU).",
    ),
]


def _out(out: Path | None, default: str) -> Path:
    folder = out if out is not None else Path("runs") / default
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{folder}: cannot write the folder ({exc.strerror or exc})", "out") from None
    return folder


@app.command()
def inspect(
    spec: SpecArg,
    out: Annotated[
        Path | None, typer.Option("--out", metavar="DIR", help="Folder (default runs/inspect-NAME).")
    ] = None,
    runs: Annotated[
        int | None,
        typer.Option(
            "--runs",
            metavar="N",
            min=1,
            help="Fly it N times (seeds spec.seed + k, its mismatch drawn): "
            "a campaign, resumable, with the completion rate's Wilson interval.",
        ),
    ] = None,
    workers: WorkersOpt = None,
    seed: Annotated[int | None, typer.Option("--seed", metavar="N", min=0, help="The single flight's seed.")] = None,
    no_replay: Annotated[bool, typer.Option("--no-replay", help="Do not write replay.html.")] = False,
    json_out: JsonOpt = False,
) -> None:
    """Fly an inspection mission: in to each station, hold and look, back out; metrics per leg."""
    from octospar.inspection import load_mission

    s = load_mission(spec)
    folder = _out(out, f"inspect-{s.name}")
    if runs is not None:
        _campaign(s, spec, folder, runs, 0 if workers is not None and workers <= 1 else workers, json_out)
        return
    from octospar.inspection.fly import fly_inspection, mission_config

    cfg = mission_config(s, spec.parent, str(spec))
    try:
        flight = with_progress(lambda p: fly_inspection(s, config=cfg, seed=seed, progress=p), "mission", json_out)
    except InputError as exc:
        raise InputError(f"{spec}: {exc}") from None
    m = flight.metrics
    if m["status"] == "unattainable":
        raise InputError(f"{spec}: limits: the rotors cannot give what the reference asks at t = {m['unattainable_at_s']:.1f} s "
                         f"(short by {-m['rotor_margin_N']:.2f} N on a rotor); lower the speed, the acceleration or "
                         "the depth")  # fmt: skip
    flight.save(folder)
    replay = None
    if not no_replay:
        from octospar.report.replay import write_replay

        replay = str(write_replay(folder, folder / "replay.html"))
    if json_out:
        emit({**m, "legs": flight.legs, "folder": str(folder), "replay": replay})
        return
    _print_legs(flight.legs)
    cov = "-" if m["coverage_fraction"] is None else f"{m['coverage_fraction']:.1%}"
    console.print(f"{s.name}: {m['status']}; deepest {m['deepest_m']:.2f} m, min clearance {m['min_clearance_m']:.3f} m, "
                  f"peak error {m['peak_pos_error_m']:.3f} m, {m['time_s']:.1f} s, {m['energy_J'] / 1e3:.1f} kJ, "
                  f"coverage {cov}; {m['realtime_factor']:.1f}x real time; folder {folder}")  # fmt: skip


def _print_legs(legs: list[dict[str, Any]]) -> None:
    from rich.table import Table

    table = Table("leg", "time [s]", "min clearance [m]", "peak error [m]", "peak attitude error [deg]", "energy [kJ]")
    fmt = lambda v, f: "-" if v is None else format(v, f)  # noqa: E731
    for leg in legs:
        table.add_row(leg["name"], f"{leg['time_s']:.1f}", fmt(leg["min_clearance_m"], ".3f"),
                      fmt(leg["peak_pos_error_m"], ".3f"), fmt(leg["peak_attitude_error_deg"], ".1f"),
                      f"{leg['energy_J'] / 1e3:.2f}")  # fmt: skip
    console.print(table)


def _campaign(s, spec: Path, folder: Path, runs: int, workers: int | None, json_out: bool) -> None:
    from octospar.inspection.campaign import mission_runs, run_missions
    from octospar.inspection.fly import mission_config
    from octospar.params import to_dict
    from octospar.studies.campaign import summarize

    todo = mission_runs(s, to_dict(mission_config(s, spec.parent, str(spec))), runs)
    result = run_missions(todo, folder, workers=workers)
    summary = summarize(todo, result.results, ["min_clearance_m", "peak_pos_error_m"])
    done = [row for row in result.results.values() if row["metrics"] and row["success"]]
    worst = min((row["metrics"]["min_clearance_m"] for row in done), default=None)
    info = {"name": s.name, "folder": str(folder), "runs": summary["runs"], "finished": summary["finished"],
            "completed": sum(row["success"] for row in result.results.values()), "ci95": summary["ci95"],
            "min_clearance_completed_m": worst, "clearance_m": s.clearance_m,
            "failure_modes": summary["failure_modes"], "runs_per_minute": result.runs_per_minute}  # fmt: skip
    if json_out:
        emit(info)
        return
    lo, hi = info["ci95"]
    shown = "-" if worst is None else f"{worst:.3f} m (margin {s.clearance_m:g} m)"
    console.print(f"{s.name}: {info['completed']}/{info['finished']} completed (Wilson 95 % {lo:.3f}-{hi:.3f}); "
                  f"smallest clearance in a completed run {shown}; folder {folder}")  # fmt: skip
    for cause, n in info["failure_modes"].items():
        console.print(f"unsuccessful: {n} x {cause}")


@app.command("safe-depth")
def safe_depth(
    spec: SpecArg,
    probability: Annotated[
        float, typer.Option("--probability", metavar="P", min=0.5, max=0.999, help="Success probability asked.")
    ] = 0.95,
    runs: Annotated[
        int | None,
        typer.Option("--runs", metavar="N", min=1, help="Runs per depth (default: the fewest that can show P)."),
    ] = None,
    every: Annotated[bool, typer.Option("--every", help="Fly every station depth instead of bisecting.")] = False,
    out: Annotated[
        Path | None,
        typer.Option("--out", metavar="DIR", help="Folder (default runs/safe-depth-NAME; a re-run resumes)."),
    ] = None,
    workers: WorkersOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """The deepest station reached and returned from with a Wilson lower bound >= P (the stations are the candidates)."""
    from octospar.inspection import load_mission
    from octospar.inspection.safe_depth import find_safe_depth

    s = load_mission(spec)
    folder = _out(out, f"safe-depth-{s.name}")
    if workers is not None and workers <= 1:
        workers = 0
    try:
        result = find_safe_depth(s, folder, probability=probability, runs=runs, workers=workers, every=every,
                                 base_dir=spec.parent)  # fmt: skip
    except InputError as exc:
        raise InputError(f"{spec}: {exc}") from None
    if json_out:
        emit({**result.to_dict(), "folder": str(folder)})
        return
    from rich.table import Table

    table = Table("depth [m]", "completed", "Wilson 95 %", "safe", "failures")
    for d in result.depths:
        table.add_row(f"{d.depth_m:g}", f"{d.successes}/{d.runs}", f"{d.lower:.3f}-{d.upper:.3f}",
                      "yes" if d.safe else "no", ", ".join(f"{n} x {k}" for k, n in d.failures.items()))  # fmt: skip
    console.print(table)
    shown = "none of the stations" if result.safe_depth_m is None else f"{result.safe_depth_m:g} m"
    console.print(f"safe depth at p = {probability:g}: {shown} ({result.flights} flights now, "
                  f"{result.wall_time_s:.0f} s); plot {folder / 'safe-depth.png'}")  # fmt: skip

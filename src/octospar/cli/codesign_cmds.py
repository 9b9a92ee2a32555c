"""``octospar codesign SPEC``: choose the vehicle's size, rotor directions and rotor by closed-loop flights."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from octospar.cli.app import JsonOpt, app, console, emit, parse_seeds
from octospar.errors import InputError


@app.command()
def codesign(
    spec: Annotated[Path, typer.Argument(metavar="SPEC", help="Co-design spec (YAML): space, flights, screens.")],
    out: Annotated[
        Path | None, typer.Option("--out", metavar="DIR", help="Study folder (default runs/codesign-NAME).")
    ] = None,
    trials: Annotated[
        int | None, typer.Option("--trials", metavar="N", min=1, help="Trials in all (default: the spec's).")
    ] = None,
    workers: Annotated[
        int,
        typer.Option(
            "--workers",
            metavar="N",
            min=0,
            help="Flights at once, each in a Dask worker process when more than 1; 0 or 1: one after another "
            "in this process.",
        ),
    ] = 0,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", metavar="URL", help="Use a running Dask scheduler (tcp://HOST:PORT).")
    ] = None,
    evaluate: Annotated[
        str | None,
        typer.Option(
            "--evaluate",
            metavar="SEEDS",
            help="Then fly the front and the base on these held-out seeds, "
            "e.g. 10000,10001,10002,10003,10004 (the rotor-out flights on the first).",
        ),
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Search the design space (screens first, then flights); resumes the study in --out; writes pareto.md/png."""
    from octospar.api import codesign as run
    from octospar.codesign import load_codesign

    s = load_codesign(spec)
    folder = out if out is not None else Path("runs") / f"codesign-{s.name}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{folder}: cannot write the folder ({exc.strerror or exc})", "out") from None
    seeds = parse_seeds(evaluate, "--evaluate")
    info = run(spec, folder, trials=trials, workers=workers, scheduler=scheduler, evaluate=seeds)
    if json_out:
        emit(info)
        return
    console.print(f"{info['name']}: {info['trials']} trials ({info['flown']} flown, {info['screened']} screened "
                  f"out); this run flew {info['flights']} flights in {info['wall_time_s']:.1f} s")  # fmt: skip
    for row in info["front"]:
        console.print(f"  trial {row['trial']}: reach {row['reach_m']:.2f} m, rotor-out {row['survival_m']:.3f} m, "
                      f"hover {row['hover_power_W']:.0f} W"
                      + ("" if row["mission_depth_m"] is None else f", mission {row['mission_depth_m']:.0f} m")
                      + f"  {row['folder']}")  # fmt: skip
    console.print(f"table: {info['pareto_md']}")
    if seeds is not None:
        ev = info["evaluation"]
        for hull, trials_ok in ev["meets"].items():
            what = ", ".join(map(str, trials_ok)) if trials_ok else "none"
            console.print(f"held out ({hull}): meets the bar: {what}; {ev['flights']} flights now")
        console.print(f"evaluation: {ev['evaluation_md']}")

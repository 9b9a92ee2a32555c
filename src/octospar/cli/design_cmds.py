"""Commands of the design pipeline: config, design, feasibility, rotors, sizing, mission, bench."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from octospar.cli.app import ConfigOpt, JsonOpt, PlotsOpt, app, config_app, emit
from octospar.cli.app import console as _console
from octospar.errors import InputError
from octospar.params import from_dict, json_schema, load_config, preset, to_dict, to_yaml


@config_app.command("show")
def config_show(
    name: Annotated[str, typer.Argument(help="Preset name: thesis, consistent or matched.")] = "thesis",
    config: ConfigOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Print a preset (or a config file merged over it) as YAML (or JSON)."""
    cfg = load_config(config, preset_name=name) if config else preset(name)
    if json_out:
        emit(to_dict(cfg))
    else:
        sys.stdout.write(to_yaml(cfg))


@config_app.command("schema")
def config_schema(config: ConfigOpt = None, json_out: JsonOpt = True) -> None:
    """Print the JSON Schema of config files (always JSON)."""
    if config:
        load_config(config)
    emit(json_schema())


@app.command()
def design(
    config: ConfigOpt = None,
    levels: Annotated[int | None, typer.Option(help="Grid levels per coefficient (overrides the config).")] = None,
    refine: Annotated[bool | None, typer.Option("--refine/--no-refine", help="Continuous refinement.")] = None,
    json_out: JsonOpt = False,
    plots: PlotsOpt = None,
    out: Annotated[Path | None, typer.Option("--out", help="Save the vehicle as JSON (for `fly --vehicle`).")] = None,
) -> None:
    """Rotor orientation design: grid search over the pairwise directions (§2.3)."""
    from octospar.cli.tables import show_design
    from octospar.report.serialize import design_dict
    from octospar.studies.design_pipeline import run_design

    cfg = load_config(config)
    changes = {k: v for k, v in (("levels", levels), ("refine", refine)) if v is not None}
    if changes:
        cfg = from_dict({**to_dict(cfg), "design": {**to_dict(cfg)["design"], **changes}}, source="options")
    run = run_design(cfg)
    if plots:
        from octospar.report import figures

        figures.thrust_vectors(run.grid.directions, cfg.vehicle.positions(normalised=True), plots)
    if out is not None:
        from octospar.design import vehicle_of

        vehicle_of(cfg).save(out)
    if json_out:
        emit({"design": design_dict(run.grid, run.refinement), **({"vehicle": str(out)} if out else {})})
    else:
        show_design(_console, run)
        if out is not None:
            _console.print(f"vehicle written to {out}")


@app.command()
def feasibility(config: ConfigOpt = None, json_out: JsonOpt = False, plots: PlotsOpt = None) -> None:
    """Actuation across blade roll angles (Table B.3)."""
    from octospar.cli.tables import show_feasibility
    from octospar.report.serialize import feasibility_list
    from octospar.studies.design_pipeline import run_feasibility

    cfg = load_config(config)
    rows = run_feasibility(cfg, _grid(cfg))
    if plots:
        from octospar.report import figures

        figures.feasibility_plot(rows, plots)
    if json_out:
        emit({"feasibility": feasibility_list(rows)})
    else:
        show_feasibility(_console, rows)


def _grid(cfg):
    """The grid design alone (the later steps need only it)."""
    from octospar.design import search

    return search(cfg.vehicle, cfg.rotor, cfg.design)


@app.command()
def rotors(
    config: ConfigOpt = None,
    data: Annotated[
        list[Path] | None, typer.Option("--data", help="Thrust-stand CSV log (RCbenchmark/Tyto); repeatable.")
    ] = None,
    shipped: Annotated[bool, typer.Option("--shipped/--no-shipped", help="Include the thesis's five sets.")] = True,
    json_out: JsonOpt = False,
    plots: PlotsOpt = None,
) -> None:
    """Fit thrust-stand data and choose the motor/propeller (§2.3.3, Table 2.3)."""
    from octospar.cli.tables import show_rotors
    from octospar.report.serialize import rotors_dict
    from octospar.studies.design_pipeline import run_rotors

    cfg = load_config(config)
    candidates, ranking = run_rotors(cfg, _grid(cfg), [str(p) for p in data or []], include_shipped=shipped)
    if plots:
        from octospar.report import figures

        figures.force_fits(candidates, plots)
        figures.coefficient_fits(next(c for c in candidates if c.id == ranking.chosen), plots)
    if json_out:
        emit({"rotors": rotors_dict(candidates, ranking)})
    else:
        show_rotors(_console, candidates, ranking)


@app.command()
def sizing(config: ConfigOpt = None, json_out: JsonOpt = False) -> None:
    """Size estimate, mass budget and cuboid inertia (§2.4-2.5)."""
    from octospar.cli.tables import show_sizing
    from octospar.report.serialize import sizing_dict
    from octospar.studies.design_pipeline import run_sizing

    result = run_sizing(load_config(config))
    if json_out:
        emit({"sizing": sizing_dict(result)})
    else:
        show_sizing(_console, result)


@app.command()
def mission(
    config: ConfigOpt = None,
    out: Annotated[Path, typer.Option("--out", help="Folder that receives the new run folder.")] = Path("runs"),
    flights: Annotated[bool, typer.Option("--flights/--no-flights", help="Fly the six thesis flights.")] = True,
    flight_duration: Annotated[float, typer.Option("--flight-duration", help="Length of each flight [s].")] = 60.0,
    compare: Annotated[
        str, typer.Option("--compare", help="Also fly these presets, comma-separated ('none': do not).")
    ] = "matched,octospar",
    spar: Annotated[
        str, typer.Option("--spar", help="Fly these presets in the spar geometry too ('none': do not).")
    ] = "matched,octospar",
    json_out: JsonOpt = False,
) -> None:
    """Run the pipeline end to end and write a run folder with a Markdown summary and figures."""
    from octospar.report.mission import run_mission

    cfg = load_config(config)
    if flight_duration <= 0:
        raise InputError(f"--flight-duration: must be > 0 s (got {flight_duration:g})")
    names = lambda text: [] if text == "none" else [n.strip() for n in text.split(",") if n.strip()]  # noqa: E731
    others = [(n, preset(n), "thesis") for n in names(compare)] + [(n, preset(n), "spar") for n in names(spar)]
    kwargs: dict[str, Any] = dict(flights=flights, flight_duration_s=flight_duration, compare=others,
                                  preset_name=str(config) if config else "thesis")  # fmt: skip
    if json_out or not flights:
        folder = run_mission(cfg, out, **kwargs)
    else:
        from rich.progress import Progress

        with Progress(console=_console, transient=True) as bar:
            task = bar.add_task("thesis flights", total=1.0)
            folder = run_mission(cfg, out, progress=lambda f: bar.update(task, completed=f), **kwargs)
    if json_out:
        emit({"run_folder": str(folder)})
    else:
        _console.print(f"mission written to {folder}/summary.md")


@app.command()
def bench(
    config: Annotated[
        Path | None,
        typer.Option("--config", help="Time this config file instead of the presets (design, plant, filters, flight)."),
    ] = None,
    quick: Annotated[bool, typer.Option("--quick", help="One repeat per case; skip the slowest case.")] = False,
    json_out: JsonOpt = True,
) -> None:
    """Benchmarks, printed as JSON (medians; nothing is asserted)."""
    from octospar.studies import bench as _bench

    if config:
        load_config(config)  # a bad file is one line and status 2 before any case starts
    emit(_bench.run(quick=quick, config=config))

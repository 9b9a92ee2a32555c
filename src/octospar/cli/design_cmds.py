"""Commands of the design pipeline: config, design, feasibility, rotors, sizing, mission, bench."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from octospar.cli.app import (
    PRESET_NAMES,
    ConfigOpt,
    JsonOpt,
    PlotsOpt,
    PresetName,
    PresetOpt,
    app,
    choice,
    config_app,
    config_for,
    emit,
    out_file,
    preset_option,
    with_options,
)
from octospar.cli.app import console as _console
from octospar.errors import InputError
from octospar.params import json_schema, preset, to_dict, to_yaml
from octospar.params.config import DEFAULT_PRESET


@config_app.command("show")
def config_show(
    name: Annotated[
        PresetName | None,
        typer.Argument(
            metavar="NAME",
            parser=choice(PRESET_NAMES, "preset"),
            help=f"The preset: {', '.join(PRESET_NAMES)} "
            f"(default {DEFAULT_PRESET}; with --config, the file's own `preset:`, which must not name "
            "another).",
            show_default=False,
        ),
    ] = None,
    config: ConfigOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Print a preset (or a config file merged over it) as YAML (or JSON)."""
    try:
        cfg = config_for(config, name)
    except InputError as exc:
        if exc.field != "preset":
            raise
        raise InputError(f"config show {exc.detail}") from None  # NAME is no --preset
    if json_out:
        emit(to_dict(cfg))
    else:
        sys.stdout.write(to_yaml(cfg))


@config_app.command("schema")
def config_schema(
    config: Annotated[
        Path | None, typer.Option("--config", metavar="FILE", help="Check this config file first (exit 2 if bad).")
    ] = None,
    preset_name: PresetOpt = None,
    json_out: Annotated[
        bool, typer.Option("--json", help="Accepted as everywhere: the schema is always JSON.")
    ] = False,
) -> None:
    """Print the JSON Schema of config files (always JSON)."""
    if config:
        config_for(config, preset_name)
    emit(json_schema())


@app.command()
def design(
    config: ConfigOpt = None,
    preset_name: PresetOpt = None,
    levels: Annotated[
        int | None, typer.Option("--levels", metavar="N", help="Grid levels per coefficient (overrides the config).")
    ] = None,
    refine: Annotated[bool | None, typer.Option("--refine/--no-refine", help="Continuous refinement.")] = None,
    json_out: JsonOpt = False,
    plots: PlotsOpt = None,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="DIR",
            help="Save the vehicle into DIR/vehicle.json (for `fly --vehicle`); "
            "a path ending in .json is the file itself.",
        ),
    ] = None,
) -> None:
    """Rotor orientation design: grid search over the pairwise directions (§2.3)."""
    from octospar.cli.tables import show_design
    from octospar.report.serialize import design_dict
    from octospar.studies.design_pipeline import run_design

    cfg = with_options(config_for(config, preset_name), "design", {"--levels": ("levels", levels),
                                                                   "--refine": ("refine", refine)})  # fmt: skip
    path = out_file(out, "vehicle.json")
    run = run_design(cfg)
    if plots:
        from octospar.report import figures

        figures.thrust_vectors(run.grid.directions, cfg.vehicle.positions(normalised=True), plots)
    if path is not None:
        from octospar.design import vehicle_of

        vehicle_of(cfg).save(path)
    if json_out:
        emit({"design": design_dict(run.grid, run.refinement), **({"vehicle": str(path)} if path else {})})
    else:
        show_design(_console, run)
        if path is not None:
            _console.print(f"vehicle written to {path}")


@app.command()
def feasibility(
    config: ConfigOpt = None, preset_name: PresetOpt = None, json_out: JsonOpt = False, plots: PlotsOpt = None
) -> None:
    """Actuation across blade roll angles (Table B.3)."""
    from octospar.cli.tables import show_feasibility
    from octospar.report.serialize import feasibility_list
    from octospar.studies.design_pipeline import run_feasibility

    cfg = config_for(config, preset_name)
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
    preset_name: PresetOpt = None,
    data: Annotated[
        list[Path] | None,
        typer.Option("--data", metavar="FILE", help="Thrust-stand CSV log (RCbenchmark/Tyto); repeatable."),
    ] = None,
    shipped: Annotated[bool, typer.Option("--shipped/--no-shipped", help="Include the thesis's five sets.")] = True,
    json_out: JsonOpt = False,
    plots: PlotsOpt = None,
) -> None:
    """Fit thrust-stand data and choose the motor/propeller (§2.3.3, Table 2.3)."""
    from octospar.cli.tables import show_rotors
    from octospar.report.serialize import rotors_dict
    from octospar.studies.design_pipeline import run_rotors

    cfg = config_for(config, preset_name)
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
def sizing(config: ConfigOpt = None, preset_name: PresetOpt = None, json_out: JsonOpt = False) -> None:
    """Size estimate, mass budget and cuboid inertia (§2.4-2.5); tables only (no figures)."""
    from octospar.cli.tables import show_sizing
    from octospar.report.serialize import sizing_dict
    from octospar.studies.design_pipeline import run_sizing

    result = run_sizing(config_for(config, preset_name))
    if json_out:
        emit({"sizing": sizing_dict(result)})
    else:
        show_sizing(_console, result)


@app.command()
def mission(
    config: ConfigOpt = None,
    preset_name: PresetOpt = None,
    out: Annotated[
        Path,
        typer.Option("--out", metavar="DIR", help="Folder in which the new run folder DIR/<time>-mission is made."),
    ] = Path("runs"),
    flights: Annotated[bool, typer.Option("--flights/--no-flights", help="Fly the six thesis flights.")] = True,
    flight_duration: Annotated[
        float, typer.Option("--flight-duration", metavar="SECONDS", help="Length of each flight [s].")
    ] = 60.0,
    compare: Annotated[
        str,
        typer.Option(
            "--compare",
            metavar="PRESETS",
            help="Also fly these presets in the thesis's tube, comma-separated "
            "('none': do not; the mission's own preset is flown first, not twice).",
        ),
    ] = "thesis,matched,octospar",
    spar: Annotated[
        str,
        typer.Option("--spar", metavar="PRESETS", help="Fly these presets in the spar too ('none': do not)."),
    ] = "matched,octospar",
    json_out: JsonOpt = False,
) -> None:
    """Run the pipeline end to end and write a run folder with a Markdown summary and figures."""
    from octospar.report.mission import run_mission

    cfg = config_for(config, preset_name)
    if flight_duration <= 0:
        raise InputError(f"--flight-duration: must be > 0 s (got {flight_duration:g})")
    label = str(config) if config else preset_name or DEFAULT_PRESET
    tube = [n for n in _presets(compare, "--compare") if n != label]
    others = [(n, preset(n), "thesis") for n in tube] + [(n, preset(n), "spar") for n in _presets(spar, "--spar")]
    kwargs: dict[str, Any] = dict(flights=flights, flight_duration_s=flight_duration, compare=others,
                                  preset_name=label)  # fmt: skip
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


def _presets(text: str, option: str) -> list[str]:
    """The preset names of a comma-separated option ('none': no names)."""
    if text.strip() == "none":
        return []
    names = [n.strip() for n in text.split(",") if n.strip()]
    parse = choice(PRESET_NAMES, "preset")
    try:
        return [parse(n) for n in names]
    except ValueError as exc:
        raise InputError(f"{option}: {exc}") from None


@app.command()
def bench(
    config: Annotated[
        Path | None,
        typer.Option(
            "--config",
            metavar="FILE",
            help="Time this config file instead of the presets (design, plant, filters, flight).",
        ),
    ] = None,
    preset_name: Annotated[
        PresetName | None,
        preset_option(
            f"Time this preset ({', '.join(PRESET_NAMES)}) "
            "as --config does a file (with --config: the file's base; its own `preset:` must not name another)."
        ),
    ] = None,
    quick: Annotated[bool, typer.Option("--quick", help="One repeat per case; skip the slowest case.")] = False,
    json_out: Annotated[
        bool, typer.Option("--json", help="Accepted as everywhere: the benchmarks are always printed as JSON.")
    ] = False,
) -> None:
    """Benchmarks, printed as JSON (medians; nothing is asserted)."""
    from octospar.studies import bench as _bench

    if config is None and preset_name is None:
        emit(_bench.run(quick=quick))
        return
    cfg = config_for(config, preset_name)  # a bad file is one line and status 2 before any case starts
    if preset_name is None:
        emit(_bench.run(quick=quick, config=config))
        return
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:  # the cases read a file: the whole config, as validated here
        path = Path(tmp) / "config.yaml"
        path.write_text(to_yaml(cfg), encoding="utf-8")
        result = _bench.run(quick=quick, config=path)
    emit({**result, "config": str(config.resolve()) if config else None, "preset": preset_name})

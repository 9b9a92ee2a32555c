"""Commands that ship a controller: export-c."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from octospar.cli.app import ConfigOpt, JsonOpt, VehicleOpt, app, console, emit, vehicle_for
from octospar.errors import InputError
from octospar.params import load_config


@app.command("export-c")
def export_c(
    out: Annotated[Path, typer.Option("--out", help="Folder to write the C sources, Makefile and example into.")],
    controller: Annotated[str, typer.Option("--controller", help="attitude, position or pose")] = "attitude",
    config: ConfigOpt = None,
    preset: Annotated[
        str, typer.Option("--preset", help="Base preset (a config file's own `preset:` wins).")
    ] = "octospar",
    vehicle: VehicleOpt = None,
    build: Annotated[bool, typer.Option("--build/--no-build", help="Run `make` in the folder.")] = True,
    json_out: JsonOpt = False,
) -> None:
    """Write an MPC's step as standalone C (OCP solve with its QP solver), with a header, Makefile and example."""
    from octospar.export import CONTROLLERS
    from octospar.export import export_c as write

    if controller not in CONTROLLERS:  # before designing the vehicle
        raise InputError(f"must be one of {', '.join(CONTROLLERS)} (got {controller!r})", "controller")
    cfg = load_config(config, preset_name=preset)
    try:
        result = write(controller, cfg, out, vehicle=vehicle_for(vehicle, cfg), build=build)
    except RuntimeError as exc:  # the system compiler failed: its log is in the message
        raise InputError(
            f"{out}: `make` failed ({str(exc).splitlines()[-1][:200]}); run `make -C {out}` to see why"
        ) from None
    if json_out:
        emit(result.to_dict())
        return
    built = f"built {result.library.name} and {result.example.name}" if result.library else "not built (no make or cc)"
    console.print(f"{controller} controller written to {result.dir}: {built}; API in {result.header.name}")

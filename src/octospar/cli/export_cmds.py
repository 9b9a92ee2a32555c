"""Commands that ship a controller: export-c."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import typer

from octospar.cli.app import (
    ConfigOpt,
    JsonOpt,
    PresetOpt,
    VehicleOpt,
    app,
    choice,
    config_for,
    console,
    emit,
    vehicle_for,
)
from octospar.errors import InputError

#: the MPCs that can be exported (:data:`octospar.export.CONTROLLERS`)
CONTROLLERS = ("attitude", "position", "pose")


@app.command("export-c")
def export_c(
    out: Annotated[
        Path,
        typer.Option("--out", metavar="DIR", help="Folder to write the C sources, Makefile and example into."),
    ],
    controller: Annotated[
        Literal["attitude", "position", "pose"],
        typer.Option("--controller", parser=choice(CONTROLLERS, "controller"), help="The MPC to export."),
    ] = "attitude",
    config: ConfigOpt = None,
    preset: PresetOpt = None,
    vehicle: VehicleOpt = None,
    build: Annotated[bool, typer.Option("--build/--no-build", help="Run `make` in the folder.")] = True,
    json_out: JsonOpt = False,
) -> None:
    """Write an MPC's step as standalone C (OCP solve with its QP solver), with a header, Makefile and example."""
    from octospar.export import export_c as write

    cfg = config_for(config, preset)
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

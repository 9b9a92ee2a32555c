"""The ``octospar`` Typer application and what its commands share."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    help="Design, simulate, estimate, control and tune an over-actuated 8-rotor UAV for blade inspection.",
)
config_app = typer.Typer(no_args_is_help=True, help="Show presets and the config-file schema.")
app.add_typer(config_app, name="config")

ConfigOpt = Annotated[Path | None, typer.Option("--config", help="YAML config file (overrides a preset).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print machine-readable JSON instead of tables.")]
PlotsOpt = Annotated[Path | None, typer.Option("--plots", help="Write figures into this folder.")]
VehicleOpt = Annotated[
    Path | None, typer.Option("--vehicle", help="Vehicle JSON file (from `octospar design --out`); default: design it.")
]


def vehicle_for(path: Path | None, config):
    """The vehicle of a file, or the one the design stage finds for ``config``."""
    from octospar.design import vehicle_of
    from octospar.model.vehicle import VehicleModel

    return VehicleModel.load(path) if path is not None else vehicle_of(config)


# Piped output gets a fixed width so tables do not wrap at 80 columns.
# Markup is off: unit brackets such as "[m]" must print as they are.
console = Console(markup=False) if sys.stdout.isatty() else Console(width=132, markup=False)


def finite(obj):
    """``obj`` with every NaN or infinite float replaced by None (JSON has neither)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    return obj


def emit(obj) -> None:
    """Print ``obj`` as JSON on stdout (NaN and infinities as null)."""
    sys.stdout.write(json.dumps(finite(obj), indent=2, default=float, allow_nan=False) + "\n")

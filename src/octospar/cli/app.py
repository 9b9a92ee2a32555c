"""The ``octospar`` Typer application and what its commands share."""

from __future__ import annotations

import difflib
import json
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

import typer
from rich.console import Console

from octospar.errors import InputError
from octospar.params.config import DEFAULT_PRESET

app = typer.Typer(
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)
config_app = typer.Typer(no_args_is_help=True, help="Show presets and the config-file schema.")
app.add_typer(config_app, name="config")


def _version(value: bool) -> None:
    if value:
        from octospar import __version__

        sys.stdout.write(f"octospar {__version__}\n")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", is_eager=True, callback=_version, help="Print the version and exit.")
    ] = False,
) -> None:
    """Design, simulate, estimate, control and tune an over-actuated 8-rotor UAV for blade inspection.

    Every command that takes --config also takes --preset (default octospar); -h shows a command's options.
    """


def choice(values: Sequence[str], what: str, aliases: dict[str, str] | None = None) -> Callable[[str], str]:
    """A parser for a fixed-choice option: a value or an alias of one; anything else is an error that
    suggests the nearest value and lists them (``--case: unknown case 'rol' (did you mean 'roll'?); ...``)."""
    aliases = aliases or {}

    def parse(text: str) -> str:
        value = aliases.get(str(text), str(text))
        if value in values:
            return value
        close = difflib.get_close_matches(str(text), [*values, *aliases], n=1, cutoff=0.6)
        near = f" (did you mean {aliases.get(close[0], close[0])!r}?)" if close else ""
        raise ValueError(f"unknown {what} {text!r}{near}; choose one of: {', '.join(values)}")

    return parse


def multiplier(text: str) -> float:
    """A torque-variance multiplier: ``10``, or ``x10`` / ``×10`` as the thesis writes it (Table 7.7)."""
    word = str(text).strip()
    try:
        value = float(word[1:] if word[:1] in ("x", "X", "×") else word)
    except ValueError:
        raise ValueError(f"expected a number such as 10 or x10 (got {text!r})") from None
    if not math.isfinite(value):
        raise ValueError(f"must be a finite number (got {text!r})")
    return value


#: the presets (:data:`octospar.params.config.PRESETS`; a test checks that the two agree)
PRESET_NAMES = ("thesis", "table", "consistent", "matched", "octospar")
PresetName = Literal["thesis", "table", "consistent", "matched", "octospar"]

ConfigOpt = Annotated[
    Path | None,
    typer.Option("--config", metavar="FILE", help="YAML config file; its sections override the preset."),
]


def preset_option(help: str) -> Any:
    """The ``--preset NAME`` option (its choices checked, "did you mean") with a command's own help."""
    return typer.Option("--preset", metavar="NAME", parser=choice(PRESET_NAMES, "preset"), help=help)


PresetOpt = Annotated[
    PresetName | None,
    preset_option(
        f"Base preset: {', '.join(PRESET_NAMES)} (default {DEFAULT_PRESET}); a --config file's own `preset:` "
        "must not name another."
    ),
]


def parse_seeds(text: str | None, option: str) -> list[int] | None:
    """Seeds such as ``0,1,2`` or ``0 1 2`` from an option's text (None stays None).

    Raises
    ------
    InputError
        Not integers, or a negative one, naming ``option``.
    """
    if text is None:
        return None
    try:
        seeds = [int(s) for s in text.replace(",", " ").split()]
    except ValueError:
        raise InputError(f"{option}: expected seeds such as 0,1,2 (got {text!r})") from None
    if not seeds or min(seeds) < 0:
        raise InputError(f"{option}: expected integers >= 0 such as 0,1,2 (got {text!r})")
    return seeds


JsonOpt = Annotated[bool, typer.Option("--json", help="Print machine-readable JSON instead of tables.")]
PlotsOpt = Annotated[Path | None, typer.Option("--plots", metavar="DIR", help="Write figures into this folder.")]
VehicleOpt = Annotated[
    Path | None,
    typer.Option(
        "--vehicle", metavar="FILE", help="Vehicle JSON file (from `octospar design --out`); default: design it."
    ),
]
SeedOpt = Annotated[
    int, typer.Option("--seed", min=0, metavar="N", help="Seed of every random draw (sensor noise, random torques).")
]


def config_for(path: Path | None, preset_name: str | None):
    """The config of ``--config`` over ``--preset`` (default octospar); the two must not disagree."""
    from octospar.params import load_config

    return load_config(path, preset_name=preset_name or DEFAULT_PRESET, agree=preset_name is not None)


def with_options(cfg, section: str, options: dict[str, tuple[str, Any]]):
    """``cfg`` with fields of ``section`` set by command-line options, ``{"--levels": ("levels", value)}``
    (None: not given); a bad value is one line that names the option as typed, not the config field."""
    from octospar.params import from_dict, to_dict

    given = {option: (field, value) for option, (field, value) in options.items() if value is not None}
    if not given:
        return cfg
    base = to_dict(cfg)
    for option, (field, value) in given.items():
        try:
            from_dict({**base, section: {**base[section], field: value}}, source=option)
        except InputError as exc:
            text = str(exc).removeprefix(f"{option}: ")
            raise InputError(f"{option}: {text.removeprefix(f'{section}.{field}: ')}") from None
    changes = {field: value for field, value in given.values()}
    return from_dict({**base, section: {**base[section], **changes}}, source="options")


def out_file(out: Path | None, name: str) -> Path | None:
    """Where a command that writes one file writes it: ``--out DIR`` gives ``DIR/name``; a path that ends in
    ``name``'s suffix (``vehicle.json``, ``r.html``) is the file itself, as it was before ``--out`` was a folder."""
    if out is None:
        return None
    suffix = Path(name).suffix
    path = out if out.suffix.lower() in ({".yaml", ".yml"} if suffix == ".yaml" else {suffix}) else out / name
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{path.parent}: cannot make the folder ({exc.strerror or exc})", "out") from None
    return path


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

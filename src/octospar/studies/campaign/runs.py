"""A spec's runs: the grid axes' product times ``samples`` draws of the random axes, each with its key.

A *cell* is one combination of the grid axes other than ``seed`` (seeds are replicates). Each
random axis draws from its own numpy Generator, seeded by the spec's ``seed`` and the axis name,
in sample order; draw ``s`` is shared by every cell (common random numbers), so adding a grid
value or samples leaves the existing runs, and their keys, as they were (a new axis changes every
run's config, and so every key). Without a
``seed`` axis a run's flight seed comes from the spec's seed and its sample index.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from octospar.errors import InputError
from octospar.params.config import PRESETS, from_dict, to_dict
from octospar.studies.campaign.outcome import fault_of
from octospar.studies.campaign.spec import CampaignSpec, Draw, FlightSpec, geometry_layer, read_yaml

#: axes that are not config paths: the flight's seed, its parameters and the base preset
SPECIAL = ("seed", "scenario", "disturbance", "geometry", "preset")


@dataclass(frozen=True)
class Run:
    """One flight of a campaign, with everything that determines it.

    Attributes
    ----------
    key
        Hash of the canonical JSON of ``config``, ``flight`` and ``seed``.
    cell
        The grid values (without ``seed``) of the run's cell.
    draws
        The random axes' values of this run.
    flight
        ``scenario``, ``disturbance`` [-], ``geometry``, ``duration_s`` [s].
    config
        The full config dict (base, overrides and axis values applied; validated).
    outcome
        What the run must do to succeed (:mod:`~octospar.studies.campaign.outcome`); not part of the key.
    """

    index: int
    key: str
    cell: dict[str, Any]
    draws: dict[str, Any]
    seed: int
    flight: dict[str, Any]
    config: dict[str, Any]
    outcome: str = "completed"


def canonical(obj: Any) -> str:
    """Canonical JSON (sorted keys, no spaces) of ``obj``."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=float)


def run_key(config: dict[str, Any], flight: dict[str, Any], seed: int) -> str:
    """The key of a run: 20 hex digits of the SHA-256 of its canonical JSON."""
    return hashlib.sha256(canonical({"config": config, "flight": flight, "seed": seed}).encode()).hexdigest()[:20]


def nested(path: str, value: Any) -> dict[str, Any]:
    """``{"a": {"b": value}}`` of the dotted path ``a.b``."""
    out: Any = value
    for part in reversed(path.split(".")):
        out = {part: out}
    return out


def merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``override`` merged in, section by section."""
    out = dict(base)
    for key, value in override.items():
        out[key] = merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def sample(draw: Draw, rng: np.random.Generator) -> Any:
    """One value of a random axis from ``rng``: a number, or a list of ``draw.size``."""
    shape = draw.size or 1
    if draw.uniform is not None:
        v = [float(x) for x in rng.uniform(*draw.uniform, size=shape)]
    elif draw.normal is not None:
        v = [float(x) for x in rng.normal(*draw.normal, size=shape)]
    else:
        assert draw.choice is not None
        v = [draw.choice[int(i)] for i in rng.integers(len(draw.choice), size=shape)]
    return v if draw.size else v[0]


def draws(spec: CampaignSpec, name: str, draw: Draw) -> list[Any]:
    """The ``spec.samples`` values of a random axis, reproducible from ``spec.seed`` and its name."""
    rng = np.random.default_rng([spec.seed, zlib.crc32(name.encode())])
    return [sample(draw, rng) for _ in range(spec.samples)]


def _axes(spec: CampaignSpec, source: str) -> tuple[dict[str, list[Any]], dict[str, list[Any]]]:
    grid: dict[str, list[Any]] = {}
    random: dict[str, list[Any]] = {}
    for name, value in spec.axes.items():
        where = f"{source}: axes.{name}"
        if isinstance(value, list):
            if not value:
                raise InputError(f"{where}: empty grid (give at least one value)")
            grid[name] = value
        elif isinstance(value, dict):
            try:
                draw = Draw.model_validate(value)
            except ValidationError as exc:
                err = exc.errors()[0]
                field = "".join(f"{p}: " for p in err["loc"])
                raise InputError(f"{where}: {field}{err['msg'].removeprefix('Value error, ')}") from None
            if name == "seed":
                raise InputError(f"{where}: the seed axis must be a list of seeds")
            random[name] = draws(spec, name, draw)
        else:
            raise InputError(f"{where}: expected a list (a grid) or a distribution such as {{uniform: [lo, hi]}}")
    seeds = grid.get("seed", [])
    if any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in seeds):
        raise InputError(f"{source}: axes.seed: seeds must be integers >= 0 (got {seeds})")
    if "seed" in grid and not random and spec.samples > 1:
        raise InputError(f"{source}: samples: {spec.samples} draws without a random axis repeat the same runs")
    return grid, random


def base_layers(spec: Any, base_dir: Path, source: str) -> tuple[str, list[tuple[str, dict[str, Any]]]]:
    """The preset name and the labelled override layers of a spec's ``base`` (a campaign's or a tuning's)."""
    name, layers = spec.base.preset, []
    if spec.base.config is not None:
        path = base_dir / spec.base.config
        data = read_yaml(path, "base config")
        data = {} if data is None else data
        if not isinstance(data, dict):
            raise InputError(f"{source}: base.config: {path} is not a mapping of sections")
        data = dict(data)
        name = str(data.pop("preset", name or "octospar"))
        layers.append((f"{source}: base.config ({path})", data))
    for path_, value in spec.base.overrides.items():
        layers.append((f"{source}: base.set.{path_}", nested(path_, value)))
    return name or "octospar", layers


def layered_config(preset_name: str, layers: list[tuple[str, dict[str, Any]]], source: str) -> dict[str, Any]:
    """The validated full config dict; an invalid one names the first layer (axis) that breaks it."""
    if preset_name not in PRESETS:
        raise InputError(f"{source}: preset: unknown preset {preset_name!r}; choose one of: {', '.join(PRESETS)}")
    merged: dict[str, Any] = {}
    for _, layer in layers:
        merged = merge(merged, layer)
    try:
        return to_dict(from_dict({**merged, "preset": preset_name}))
    except InputError:
        merged = {}
        for label, layer in layers:
            merged = merge(merged, layer)
            try:
                from_dict({**merged, "preset": preset_name}, source=label)
            except InputError as exc:
                raise InputError(str(exc).replace(": (top level)", "")) from None
        raise


def _resolve(spec: CampaignSpec, values: dict[str, Any], preset_name: str, layers: list[tuple[str, dict[str, Any]]],
             source: str, base_dir: Path = Path(".")) -> tuple[dict[str, Any], dict[str, Any]]:  # fmt: skip
    """The flight parameters and the full config of one combination of axis values (a geometry file's
    geometry carried in the config, so the run's key is its content's)."""
    flight, layers = spec.flight.model_dump(), list(layers)
    for axis, value in values.items():
        if axis == "preset":
            preset_name = str(value)
        elif axis in SPECIAL:
            flight[axis] = value
        else:
            layers.append((f"{source}: axes.{axis}", nested(axis, value)))
    try:
        flight = FlightSpec.model_validate(flight).model_dump()
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = err["msg"].removeprefix("Value error, ")
        raise InputError(f"{source}: axes.{err['loc'][0]}: {msg} (got {err['input']!r})") from None
    flight, own = geometry_layer(flight, base_dir)
    if own is not None:
        layers.append((f"{source}: geometry {values.get('geometry', spec.flight.geometry)}", own))
    return flight, layered_config(preset_name, layers, f"{source}: axes.preset" if "preset" in values else source)


def expand(spec: CampaignSpec, base_dir: Path = Path("."), source: str = "spec") -> list[Run]:
    """The runs of a spec, in order: cells (grid product in the spec's order), seeds, samples.

    Parameters
    ----------
    base_dir
        Folder that ``base.config`` is relative to (the spec file's).
    source
        Name used in error messages (the spec file).

    Raises
    ------
    InputError
        An empty grid, a bad distribution, an unknown config path or a value out of range, each
        naming its axis; a missing base config file; runs with a rotor fault and no ``outcome``.
    """
    grid, random = _axes(spec, source)
    base_preset, layers = base_layers(spec, base_dir, source)
    cell_axes = [a for a in grid if a != "seed"]
    runs: list[Run] = []
    seen: dict[str, int] = {}
    for combo in itertools.product(*(grid[a] for a in cell_axes)):
        cell = dict(zip(cell_axes, combo))
        for seed_value in grid.get("seed", [None]):
            for s in range(spec.samples):
                drawn = {a: v[s] for a, v in random.items()}
                if seed_value is None:
                    seed = int(np.random.SeedSequence([spec.seed, s]).generate_state(1)[0] >> 1)
                else:
                    seed = int(seed_value)
                flight, config = _resolve(spec, {**cell, **drawn}, base_preset, layers, source, base_dir)
                run = Run(len(runs), run_key(config, flight, seed), cell, drawn, seed, flight, config,
                          spec.outcome or "completed")  # fmt: skip
                if run.key in seen:
                    raise InputError(f"{source}: axes: runs {seen[run.key]} and {run.index} are the same flight "
                                     f"({canonical({**cell, **drawn, 'seed': seed})})")  # fmt: skip
                seen[run.key] = run.index
                runs.append(run)
    if spec.outcome is None and any(fault_of(r.config)[0] is not None for r in runs):
        raise InputError(f"{source}: outcome: the runs inject a rotor fault; state what they test: "
                         "named (completed and the failed rotor named) or completed")  # fmt: skip
    return runs

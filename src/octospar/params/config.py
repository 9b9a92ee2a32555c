"""Named presets and YAML config files.

A config file is a mapping of sections (``vehicle``, ``rotor``, ``design``, ...) whose keys
override a base preset; ``preset: NAME`` at the top selects the base (default ``octospar``, the
library's and every command's default, :data:`DEFAULT_PRESET`).
Files are read with ``yaml.safe_load`` and validated once, here; every error names the
field (or line) and ends up as one line on the terminal.
"""

from __future__ import annotations

import difflib
import functools
import math
from pathlib import Path
from typing import Any

import yaml
from pydantic import TypeAdapter, ValidationError
from pydantic_core import ErrorDetails

from octospar.errors import InputError, read_input
from octospar.params.design import SizingSettings
from octospar.params.settings import Config, Vehicle

_ADAPTER = TypeAdapter(Config)


def _thesis() -> Config:
    """The thesis as flown (App. G): Table 7.3/7.6 settings with App. G.1's attitude weights as its code
    applies them (67.473 on the rates, 55,620 on the quaternion, R 1,219.3, R_d 99,642; E26), its
    +-15 N m torque bounds (E15) and App. G.2's predicted rotor model with T in milliseconds (E28). The
    thesis has no drop-out mode: its estimators hold the last measurements (``loop.dropout_mode: hold``)."""
    import dataclasses

    from octospar.params.control import AttitudeMPCSettings

    base = Config()
    return dataclasses.replace(
        base,
        attitude_mpc=AttitudeMPCSettings(Q_w=67.473, Q_q=55620.0, R=1219.3, R_d=99642.0, torque_bound_Nm=15.0),
        position_mpc=dataclasses.replace(base.position_mpc, rotor_model_time_unit="ms"),
        loop=dataclasses.replace(base.loop, dropout_mode="hold"),
    )


def _consistent() -> Config:
    """The thesis as flown, but with the mass that Table 2.5's components actually sum to (E5)."""
    import dataclasses

    budget = sum(c.listed_mass_kg or c.units * c.unit_mass_kg for c in SizingSettings().components)
    return dataclasses.replace(_thesis(), vehicle=Vehicle(mass_kg=round(budget, 6)))


def _matched() -> Config:
    """Thesis values, with both filters' covariances matched to the sensor noise (Table 3.5).

    UKF: R = the measured variances, Q = what the measured velocity and rates put into one
    step (sigma_v^2 T^2, sigma_w^2 T^2 / 4); it passes the NIS test, which Table 5.2 cannot.
    AKF: N = the measured variances of z' and z, M small on z', z and 1e-3 N^2 on the force; it
    settles on a force step within 1 s, where Table 5.3's tuning needs about 3 s.
    Attitude MPC (E26): App. G.6.2's weights put Table 7.3's 10^4.83 on the quaternions and a
    rate weight inside its search span [1, 100]; 10^1.75 holds the stabilisation flights, where
    Table 7.3 read literally (10^4.75 on the rates) lets the attitude drift.
    """
    from octospar.params.control import AttitudeMPCSettings
    from octospar.params.estimation import AKFSettings, UKFSettings

    return Config(
        ukf=UKFSettings(Q_T=1e-7, Q_R=1e-8, R_T=4e-4, R_R=4e-4),
        akf=AKFSettings(M=(1e-4, 1e-6, 1e-3), N=(1e-3, 4e-4)),
        attitude_mpc=AttitudeMPCSettings(Q_q=10**4.83, Q_w=10**1.75),
    )


def _tenth(v: tuple[float, float, float]) -> tuple[float, float, float]:
    return (v[0] / 10, v[1] / 10, v[2] / 10)


def _octospar() -> Config:
    """The best configuration we have: the full-pose NMPC on the rotor forces (``pose_mpc``) with the
    constrained allocator's sign-keeping bounds and the full-axis wrench observer, flying the
    geometry's own centre line. Set ``loop.controller: cascade`` for the best cascade: ``matched``,
    flying that centre line with the trajectory's velocity, inputs penalised against their
    feed-forward and predicted exactly for held
    inputs, the planned force held in the inertial frame, the constrained allocator (no rotor reversal)
    and MPC bounds from its attainable set, the full-axis wrench observer (its force estimate feeds the
    position MPC; the torque estimate of the 100 Hz random torques only adds noise to the attitude MPC,
    measured, so it is not fed there), the AKF on the full rotated force if chosen, and firmer attitude
    weights (10^5.5 on q, 10^2.5 on w) and a tenth of Table 7.6's R and R_d (the penalty is now on the
    deviation from the feed-forward); weights chosen by hand on a few flights, pending tuning."""
    import dataclasses

    from octospar.params.control import LoopSettings, ReferenceSettings

    base = _matched()
    return dataclasses.replace(
        base,
        attitude_mpc=dataclasses.replace(base.attitude_mpc, Q_q=10**5.5, Q_w=10**2.5, use_disturbance_estimate=False),
        reference=ReferenceSettings(follow="centre_line", velocity="trajectory"),
        position_mpc=dataclasses.replace(
            base.position_mpc,
            input_penalty="feedforward",
            integrator="zoh",
            hold="world",
            R=_tenth(base.position_mpc.R),
            R_d=_tenth(base.position_mpc.R_d),
        ),
        loop=LoopSettings(
            controller="pose", allocator="constrained", bounds="attainable", disturbance_estimator="wrench"
        ),
        akf=dataclasses.replace(base.akf, variant="full") if base.akf.variant != "full" else base.akf,
    )


#: the preset of ``preset()``, of a config file or mapping without ``preset:``, and of every command
DEFAULT_PRESET = "octospar"

PRESETS: dict[str, Any] = {
    "thesis": _thesis,
    "table": Config,
    "consistent": _consistent,
    "matched": _matched,
    "octospar": _octospar,
}


def preset(name: str = DEFAULT_PRESET) -> Config:
    """Return a named preset.

    Parameters
    ----------
    name
        ``octospar`` (the default: the best we have), ``thesis`` (as flown, App. G: E15, E26, E28),
        ``table`` (Tables 7.3/7.6 read literally, with E15's bounds: octospar's wave-1 ``thesis``),
        ``consistent`` (``thesis`` with the mass of the component budget, E5) or ``matched`` (``table``
        with filters matched to the sensor noise and the attitude weights as App. G.6.2 applies them,
        E22/E23/E26).

    Raises
    ------
    InputError
        An unknown name: the message suggests the nearest preset and lists them all.
    """
    try:
        return PRESETS[name]()
    except KeyError:
        raise InputError(unknown_preset(name)) from None


def did_you_mean(word: str, known: Any) -> str:
    """``" (did you mean 'x'?)"`` for the entry of ``known`` nearest to ``word`` (difflib), or ``""``."""
    close = difflib.get_close_matches(str(word), [str(k) for k in known], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def unknown_preset(name: str) -> str:
    """The message for an unknown preset name: the nearest one, and the list."""
    return f"unknown preset {name!r}{did_you_mean(name, PRESETS)}; choose one of: {', '.join(PRESETS)}"


def to_dict(config: Config) -> dict[str, Any]:
    """Plain nested dict (lists, not tuples) of a config, ready for YAML or JSON."""
    return _ADAPTER.dump_python(config, mode="json")


def to_yaml(config: Config) -> str:
    """The config as a YAML document that :func:`load_config` reads back to an equal config."""
    return yaml.safe_dump(to_dict(config), sort_keys=False)


def json_schema() -> dict[str, Any]:
    """JSON Schema of a config file, with its optional ``preset:`` key (one of :data:`PRESETS`)."""
    schema = _ADAPTER.json_schema()
    preset_key = {"enum": list(PRESETS), "default": DEFAULT_PRESET, "type": "string",
                  "description": "the preset that the file's sections override"}  # fmt: skip
    schema["properties"] = {"preset": preset_key, **schema["properties"]}
    return schema


def _merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


@functools.cache
def _keys() -> dict[str, Any]:
    return {"preset": None, **to_dict(Config())}


def _known_keys(loc: tuple[int | str, ...]) -> list[str]:
    """The keys a config allows beside ``loc``'s last part (a section's fields), or [] if not known."""
    node: Any = _keys()
    for part in loc[:-1]:
        if isinstance(node, list) and node:
            node = node[part] if isinstance(part, int) and part < len(node) else node[0]
        elif isinstance(node, dict):
            node = node.get(str(part))
        else:
            return []
    return list(node) if isinstance(node, dict) else []


def _describe(err: ErrorDetails) -> str:
    field = ".".join(str(p) for p in err["loc"]) or "(top level)"
    if err["type"] in ("unexpected_keyword_argument", "extra_forbidden"):
        key = err["loc"][-1] if err["loc"] else ""
        return f"{field}: unknown key{did_you_mean(str(key), _known_keys(tuple(err['loc'])))}"
    value = err.get("input")
    shown = "" if isinstance(value, (dict, list)) else f" (got {value!r})"
    msg = err["msg"].removeprefix("Value error, ")
    if not err["loc"]:  # a check across fields: its message names them
        return msg
    return f"{field}: {msg}{shown}"


def from_dict(data: dict[str, Any], *, source: str = "config") -> Config:
    """Validate a nested mapping over its base preset.

    Parameters
    ----------
    data
        Sections to override; an optional ``preset`` key names the base (default ``octospar``).
    source
        Name used in error messages (usually the file path).

    Raises
    ------
    InputError
        One line naming the first invalid field.
    """
    if not isinstance(data, dict):
        raise InputError(f"{source}: expected a mapping of sections, got {type(data).__name__}")
    data = dict(data)
    name = str(data.pop("preset", DEFAULT_PRESET))
    if name not in PRESETS:
        raise InputError(f"{source}: preset: {unknown_preset(name)}")
    base = preset(name)
    merged = _merge(to_dict(base), data)
    try:
        return _ADAPTER.validate_python(merged)
    except ValidationError as exc:
        raise InputError(describe_validation_error(exc, source)) from None


def describe_validation_error(exc: ValidationError, source: str) -> str:
    """One line for a pydantic error: the source, the first bad field and what is wrong."""
    errors = exc.errors()
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return f"{source}: {_describe(errors[0])}{more}"


def load_config(path: str | Path | None, *, preset_name: str = DEFAULT_PRESET, agree: bool = False) -> Config:
    """Load and validate a YAML config file; ``None`` gives the preset unchanged.

    Parameters
    ----------
    preset_name
        The base of a file without ``preset:`` (a file's own ``preset:`` wins).
    agree
        The file's own ``preset:``, if it has one, must be ``preset_name`` (the command line's
        ``--preset`` and the file must not disagree silently).

    Raises
    ------
    InputError
        File missing, not valid YAML (with its line), a field out of range, or (``agree``) another preset.
    """
    if path is None:
        return preset(preset_name)
    text = read_input(path, "config")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise InputError(f"{path}:{where}: {problem}") from None
    data = {} if data is None else data
    if isinstance(data, dict):
        named = data.setdefault("preset", preset_name)
        if agree and named != preset_name:
            raise InputError(f"{preset_name!r} asked for, but {path} says `preset: {named}`; drop one, or make them "
                             "the same", "preset")  # fmt: skip
    reject_nan(data, str(path))
    return from_dict(data, source=str(path))


def reject_nan(node: Any, source: str, where: str = "", *, brackets: bool = False) -> None:
    """Raise :class:`InputError` naming the first NaN or infinite float in a YAML document.

    pydantic rejects NaN floats, but YAML ".nan" inside a list of floats deserves the same words.
    ``brackets`` names list items ``a[1]`` (spec files) rather than ``a.1`` (config paths).
    """
    if isinstance(node, dict):
        for k, v in node.items():
            reject_nan(v, source, f"{where}.{k}" if where else str(k), brackets=brackets)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            reject_nan(v, source, f"{where}[{i}]" if brackets else f"{where}.{i}", brackets=brackets)
    elif isinstance(node, float) and not math.isfinite(node):
        raise InputError(f"{source}: {where}: must be a finite number (got {node})")

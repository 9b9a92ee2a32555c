"""The campaign spec: a YAML file validated strictly (unknown keys are errors, each naming its field).

::

    name: rotor-failure
    base: {preset: octospar, set: {faults.rotor: 1}}     # or {config: file.yaml} (relative to the spec)
    flight: {scenario: stabilization, disturbance: 10, geometry: thesis, duration_s: 20}  # or a geometry file
    axes:
      faults.rotor: [1, 2, 3]                            # a grid
      seed: [0, 1]                                       # replicates
      truth.rotor_gain: {uniform: [0.95, 1.05], size: 8} # a random draw per run
    samples: 50
    seed: 7
    metrics: [peak_pos_error_m]
    outcome: named                                       # completed and the right rotor named
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, model_validator

from octospar.errors import InputError, read_input
from octospar.params.config import describe_validation_error, reject_nan
from octospar.params.environment import GEOMETRIES
from octospar.studies.campaign.outcome import OutcomeRule
from octospar.studies.flights import SCENARIOS

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False, populate_by_name=True)


def _known_scenario(value: str) -> str:
    if value not in SCENARIOS:
        raise ValueError(f"unknown scenario {value!r}; choose one of: {', '.join(SCENARIOS)}")
    return value


#: the name of a §7.4 scenario (``stabilization``, ``normal``, ``worst-case``), checked
ScenarioName = Annotated[str, AfterValidator(_known_scenario)]


def _known_geometry(value: str) -> str:
    if value not in GEOMETRIES and Path(value).suffix.lower() not in (".yaml", ".yml"):
        raise ValueError(f"must be one of {', '.join(GEOMETRIES)} or a geometry file (.yaml) (got {value!r})")
    return value


#: a built-in geometry's name or a geometry file (``.yaml``, relative to the spec), checked
GeometryName = Annotated[str, AfterValidator(_known_geometry)]


def geometry_layer(flight: dict[str, Any], base_dir: Path) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """A flight whose ``geometry`` is a file (relative to ``base_dir``): named by the file's geometry, and the
    config layer that carries it (``blade``); a built-in's flight as it is, and None.

    Raises
    ------
    InputError
        The geometry file is missing or invalid (naming its field).
    """
    geometry = flight.get("geometry")
    if geometry is None or geometry in GEOMETRIES:
        return flight, None
    import dataclasses

    from octospar.environment.geometry_file import load_geometry_file

    path = Path(geometry) if Path(geometry).is_absolute() else base_dir / geometry
    own = load_geometry_file(path)
    blade = {"geometry": own.name, "shape": own.shape, "sections": [dataclasses.asdict(x) for x in own.sections or ()],
             "motion": None if own.motion is None else dataclasses.asdict(own.motion)}  # fmt: skip
    return {**flight, "geometry": own.name}, {"blade": blade}


class BaseSpec(BaseModel):
    """The config every run starts from: a preset or a config file, and dotted-path overrides."""

    model_config = _STRICT
    preset: str | None = None
    config: str | None = None
    overrides: Annotated[dict[str, Any], Field(alias="set")] = {}


class FlightSpec(BaseModel):
    """The flight every run flies (the special axes ``scenario``, ``disturbance``, ``geometry`` vary it)."""

    model_config = _STRICT
    scenario: ScenarioName = "stabilization"
    disturbance: Annotated[float, Field(ge=0, le=1e4, description="torque variance multiplier [-]")] = 10.0
    geometry: GeometryName | None = None
    duration_s: Annotated[float, Field(gt=0, le=3600, description="flight time [s]")] = 20.0


class Draw(BaseModel):
    """A random axis: exactly one of ``uniform: [lo, hi]``, ``normal: [mean, std]``, ``choice: [...]``."""

    model_config = _STRICT
    uniform: tuple[float, float] | None = None
    normal: tuple[float, float] | None = None
    choice: Annotated[list[Any] | None, Field(min_length=1)] = None
    size: Annotated[int | None, Field(ge=1, le=1000, description="a vector of this many independent draws")] = None

    @model_validator(mode="after")
    def _one_distribution(self) -> Draw:
        given = [k for k in ("uniform", "normal", "choice") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of uniform: [lo, hi], normal: [mean, std], choice: [values]")
        if self.uniform is not None and self.uniform[0] > self.uniform[1]:
            raise ValueError(f"uniform: lo must not exceed hi (got {list(self.uniform)})")
        if self.normal is not None and self.normal[1] < 0:
            raise ValueError(f"normal: std must be >= 0 (got {self.normal[1]:g})")
        return self

    @property
    def kind(self) -> str:
        """``uniform``, ``normal`` or ``choice``."""
        return next(k for k in ("uniform", "normal", "choice") if getattr(self, k) is not None)


class CampaignSpec(BaseModel):
    """A Monte Carlo campaign: base config, flight, grid and random axes, draws, kept metrics."""

    model_config = _STRICT
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", max_length=80)]
    base: BaseSpec = BaseSpec()
    flight: FlightSpec = FlightSpec()
    axes: dict[str, Any] = {}
    samples: Annotated[int, Field(ge=1, le=100_000, description="random draws per cell")] = 1
    seed: Annotated[int, Field(ge=0, description="seed of the draws' numpy Generator")] = 0
    metrics: list[str] = []
    outcome: Annotated[
        OutcomeRule | None,
        Field(
            description="what a run must do to succeed: complete its flight, or (runs with a rotor fault) "
            "complete and name the failed rotor; required when the runs inject faults"
        ),
    ] = None


def parse_spec(data: Any, source: str = "spec") -> CampaignSpec:
    """Validate a spec mapping.

    Parameters
    ----------
    data
        The mapping read from the YAML file.
    source
        Name used in error messages (usually the file path).

    Raises
    ------
    InputError
        One line naming the first invalid field.
    """
    if not isinstance(data, dict):
        raise InputError(f"{source}: expected a mapping (name, base, flight, axes, ...), got {type(data).__name__}")
    try:
        return CampaignSpec.model_validate(data)
    except ValidationError as exc:
        raise InputError(describe_validation_error(exc, source)) from None


def read_yaml(path: Path, what: str) -> Any:
    """The YAML document of a file; unreadable or malformed files are an :class:`InputError` (with the line)."""
    text = read_input(path, what)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}:" if mark is not None else ""
        raise InputError(f"{path}:{where} {getattr(exc, 'problem', None) or 'invalid YAML'}") from None


def load_spec(path: Path) -> CampaignSpec:
    """Read and validate a campaign spec file.

    Raises
    ------
    InputError
        Missing file, malformed YAML (with its line) or an invalid field (named).
    """
    data = read_yaml(path, "campaign spec")
    reject_nan(data, str(path), brackets=True)
    return parse_spec(data, str(path))

"""The inspection mission spec: a YAML file validated like a config (unknown keys are errors).

::

    name: spar-four-stations
    base: {preset: octospar}              # or {config: file.yaml}, and set: {dotted.path: value}
    geometry: spar                        # a built-in or a geometry file (relative to the spec)
    scenario: normal                      # the blade's motion: stabilization, normal or worst-case
    disturbance: 10                       # random torques, times Table 3.3's variances
    stations:                             # depths along the centre line, in order
      - {depth_m: 10, hold_s: 2}
      - {depth_m: 20, hold_s: 2, look: [1, 0, 0]}   # turn the camera to +x while holding
    limits: {speed_m_s: 1.0, acceleration_m_s2: 1.0}
    clearance_m: 0.02                     # the planned path keeps this much from walls and obstacles
    return: direct                        # or revisit: hold at the stations again on the way out
    obstacles:                            # added to the geometry's own
      - {kind: cylinder, name: cable, start_m: [-0.445, 25, -0.2], end_m: [0, 25, -0.2], radius_m: 0.05}
    camera: {direction: [0, 1, 0], fov_deg: 90, range_m: 1.5}
    seed: 20000                           # run k of a campaign (inspect --runs, safe-depth) flies seed + k
    mismatch:                             # a campaign's model mismatch, drawn per run
      truth.mass_scale: {uniform: [0.9, 1.1]}

A station's ``look`` is the direction (world axes, x across, y the depth, z up) the camera should
point while the vehicle holds there; the vehicle turns by the smallest rotation that takes the
mounted camera's direction to it, and back before it leaves.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from octospar.errors import InputError
from octospar.params.config import describe_validation_error, reject_nan
from octospar.params.environment import Obstacle
from octospar.studies.campaign.spec import BaseSpec, Draw, GeometryName, ScenarioName, read_yaml

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False, populate_by_name=True)
Direction = tuple[float, float, float]


def _unit(v: Direction | None, name: str) -> None:
    if v is not None and sum(c * c for c in v) < 1e-12:
        raise ValueError(f"{name}: must not be the zero vector")


class Station(BaseModel):
    """Where the vehicle stops and looks: a depth along the centre line, how long, and where to look."""

    model_config = _STRICT
    depth_m: Annotated[float, Field(gt=0, le=1000, description="depth y along the centre line [m]")]
    hold_s: Annotated[float, Field(ge=0, le=3600, description="time held at the station [s]")] = 2.0
    look: Annotated[Direction | None, Field(description="camera direction while held (world axes) [-]")] = None

    @model_validator(mode="after")
    def _look(self) -> Station:
        _unit(self.look, "look")
        return self


class Limits(BaseModel):
    """What the reference may ask of the vehicle along the centre line."""

    model_config = _STRICT
    speed_m_s: Annotated[float, Field(gt=0, le=10, description="peak speed along the depth [m/s]")] = 1.0
    acceleration_m_s2: Annotated[float, Field(gt=0, le=50, description="peak acceleration along the depth [m/s^2]")] = (
        1.0
    )
    turn_s: Annotated[float, Field(gt=0, le=60, description="time to turn the camera to a look and back [s]")] = 1.5
    tilt_deg: Annotated[
        float,
        Field(
            ge=0,
            le=90,
            description="how far the rotor check may tilt the vehicle toward the force it needs [deg] "
            "(0: on its reference attitude)",
        ),
    ] = 0.0


class Camera(BaseModel):
    """The inspection camera: a cone of ``fov_deg`` about ``direction`` (body axes), seeing up to ``range_m``."""

    model_config = _STRICT
    direction: Annotated[Direction, Field(description="optical axis in body axes (level: x across, y ahead, z up)")] = (
        0.0, 1.0, 0.0)  # fmt: skip
    fov_deg: Annotated[float, Field(gt=0, lt=180, description="full cone angle of the field of view [deg]")] = 90.0
    range_m: Annotated[
        float, Field(gt=0, le=100, description="farthest distance at which the wall is resolved [m]")
    ] = 1.5

    @model_validator(mode="after")
    def _axis(self) -> Camera:
        _unit(self.direction, "direction")
        return self


class MissionSpec(BaseModel):
    """An inspection mission: where to fly in, hold and look, the limits, and the way back."""

    model_config = _STRICT
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", max_length=80)] = "mission"
    base: BaseSpec = BaseSpec()
    geometry: GeometryName | None = None
    scenario: ScenarioName = "normal"
    disturbance: Annotated[float, Field(ge=0, le=1e4, description="torque variance multiplier [-]")] = 10.0
    stations: Annotated[list[Station], Field(min_length=1, max_length=100)]
    limits: Limits = Limits()
    clearance_m: Annotated[float, Field(ge=0, le=1, description="clearance kept by the planned path [m]")] = 0.02
    way_back: Annotated[Literal["direct", "revisit"], Field(alias="return", description="the way back out")] = "direct"
    start_s: Annotated[float, Field(ge=0, le=60, description="hover before setting off [s]")] = 1.0
    hover_s: Annotated[float, Field(ge=0.5, le=60, description="hover back at the start before it counts [s]")] = 3.0
    home_tolerance_m: Annotated[
        float, Field(gt=0, le=1, description="'back at the start': within this over the last second [m]")
    ] = 0.1
    hover_speed_m_s: Annotated[
        float, Field(gt=0, le=1, description="'hovers': the last second's mean speed below this [m/s]")
    ] = 0.1
    obstacles: tuple[Obstacle, ...] = ()
    camera: Camera = Camera()
    seed: Annotated[int, Field(ge=0, description="the flight's seed; run k of a campaign flies seed + k")] = 0
    vehicle: Annotated[
        str | None,
        Field(
            description="a vehicle file (octospar design --out, a co-design trial) beside the spec; null: the "
            "config's designed vehicle"
        ),
    ] = None
    mismatch: Annotated[
        dict[str, Draw], Field(description="config paths drawn at random per run of a campaign (truth.mass_scale: ...)")
    ] = {}

    @model_validator(mode="after")
    def _order(self) -> MissionSpec:
        depths = [s.depth_m for s in self.stations]
        for i in range(1, len(depths)):
            if depths[i] == depths[i - 1]:
                raise ValueError(f"stations.{i}.depth_m: the same depth as the station before ({depths[i]:g} m)")
        return self


def parse_mission(data: Any, source: str = "mission") -> MissionSpec:
    """Validate a mission mapping.

    Raises
    ------
    InputError
        One line naming the first invalid field.
    """
    if not isinstance(data, dict):
        raise InputError(f"{source}: expected a mapping (stations, limits, ...), got {type(data).__name__}")
    reject_nan(data, source)
    try:
        return MissionSpec.model_validate(data)
    except ValidationError as exc:
        raise InputError(describe_validation_error(exc, source)) from None


def load_mission(path: str | Path) -> MissionSpec:
    """Read and validate a mission spec file.

    Raises
    ------
    InputError
        Missing file, malformed YAML (with its line) or an invalid field (named).
    """
    spec = parse_mission(read_yaml(Path(path), "mission spec"), str(path))
    if spec.vehicle is not None and not Path(spec.vehicle).is_absolute():  # beside the spec, wherever it is flown
        spec = spec.model_copy(update={"vehicle": str((Path(path).parent / spec.vehicle).resolve())})
    return spec

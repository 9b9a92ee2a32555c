"""The co-design spec: a YAML file validated like a config (unknown keys are errors).

::

    name: spar
    base: {preset: octospar}          # or {config: file.yaml}, and set: {dotted.path: value}
    space:                            # [low, high] of each continuous parameter; the rotors to choose from
      D_max_m: [0.36, 0.50]
      c_top: [0.0, 0.6]
      c_bottom: [0.0, 0.6]
      b_frac: [0.0, 1.0]
      rotors: [HQ Prop 5045, HQ Prop 5050, Gemfan 5050BN]
    reach: {seeds: [1, 2, 3], duration_s: 60, disturbance: 10, geometry: spar}
    survival: {seeds: [1], duration_s: 15, fault_time_s: 5, disturbance: 10, geometry: thesis}
    screens: {condition_max: 7.5, casing_clearance_m: 0.0}
    mission: {spec: ../missions/m.yaml, seed: 1, runs: 2, depths: [34, 38, 42]}   # optional 4th objective
    sampler: tpe                      # multi-objective TPE (the default), or nsga2
    trials: 50
    seed: 0

Every flight seed chooses a design, so none may be reserved for evaluation (>= 10,000).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from octospar.errors import InputError
from octospar.params.config import describe_validation_error, reject_nan
from octospar.params.seeds import reserved_message
from octospar.studies.campaign.spec import BaseSpec, GeometryName, read_yaml

#: the base's rotor (its config section is kept as it is)
BASE_ROTOR = "HQ Prop 5045"
_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False, populate_by_name=True)
Span = tuple[float, float]
Seeds = Annotated[list[Annotated[int, Field(ge=0)]], Field(min_length=1, max_length=100)]


def _span(value: Span, lo: float, hi: float) -> Span:
    if not lo <= value[0] <= value[1] <= hi:
        raise ValueError(f"must be [low, high] with {lo:g} <= low <= high <= {hi:g} (got {list(value)})")
    return value


def _no_reserved(seeds: list[int]) -> list[int]:
    message = reserved_message(seeds)
    if message is not None:
        raise ValueError(message)
    return seeds


class Space(BaseModel):
    """The design space: spans of the continuous parameters (see :mod:`octospar.codesign.space`) and the rotors."""

    model_config = _STRICT
    D_max_m: Span = (0.36, 0.50)
    c_top: Span = (0.0, 0.6)
    c_bottom: Span = (0.0, 0.6)
    b_frac: Span = (0.0, 1.0)
    rotors: Annotated[list[str], Field(min_length=1, max_length=20)] = ["HQ Prop 5045"]
    rotor_mass_kg: Annotated[
        dict[str, Annotated[float, Field(gt=0, le=5)]],
        Field(description="one motor and propeller's mass by rotor [kg]; one not given weighs what the base's does"),
    ] = {}
    D_max_step_m: Annotated[
        float, Field(ge=0, le=0.5, description="D_max's grid [m] (0: continuous); every size compiles its own solver")
    ] = 0.01
    directions: Annotated[
        Literal["family", "pairs", "rotors"],
        Field(description="family: c_top, c_bottom, b_frac shared; pairs: a c and b per pair; rotors: per rotor"),
    ] = "family"
    arm_frac: Annotated[
        Span,
        Field(description="with pairs or rotors: each unit's distance from the centre as a share of its arm [-]"),
    ] = (1.0, 1.0)

    @model_validator(mode="after")
    def _masses(self) -> Space:
        masses = self.rotor_mass_kg
        if masses and BASE_ROTOR not in masses:
            raise ValueError(f"rotor_mass_kg: give the base's rotor ({BASE_ROTOR}) too: the others weigh against it")
        unknown = [k for k in masses if k not in self.rotors and k != BASE_ROTOR]
        if unknown:
            raise ValueError(f"rotor_mass_kg: {unknown[0]!r} is not among the rotors")
        return self

    @model_validator(mode="after")
    def _arms(self) -> Space:
        lo, hi = self.arm_frac
        if not 0.2 <= lo <= hi <= 1.0 or (lo == hi and lo != 1.0):
            raise ValueError(f"arm_frac: must be [low, high] with 0.2 <= low < high <= 1, or [1, 1] (got {[lo, hi]})")
        if lo < hi and self.directions == "family":
            raise ValueError("arm_frac: the arms move per pair or per rotor: set directions: pairs or rotors")
        return self

    @field_validator("D_max_m")
    @classmethod
    def _d(cls, v: Span) -> Span:
        return _span(v, 0.05, 2.0)

    @field_validator("c_top", "c_bottom")
    @classmethod
    def _c(cls, v: Span) -> Span:
        return _span(v, 0.0, 0.99)

    @field_validator("b_frac")
    @classmethod
    def _b(cls, v: Span) -> Span:
        return _span(v, 0.0, 1.0)


class Reach(BaseModel):
    """The reach flight: the worst case in the spar, its depth the median over the seeds."""

    model_config = _STRICT
    seeds: Seeds = [1, 2, 3]
    duration_s: Annotated[float, Field(gt=0, le=600, description="flight time [s]")] = 60.0
    disturbance: Annotated[float, Field(ge=0, le=1e4, description="torque variance multiplier [-]")] = 10.0
    geometry: GeometryName = "spar"

    @field_validator("seeds")
    @classmethod
    def _seeds(cls, v: list[int]) -> list[int]:
        return _no_reserved(v)


class Survival(BaseModel):
    """The rotor-out flights: stabilisation, each rotor failing in turn at ``fault_time_s``."""

    model_config = _STRICT
    seeds: Seeds = [1]
    duration_s: Annotated[float, Field(gt=0, le=600, description="flight time [s]")] = 15.0
    fault_time_s: Annotated[float, Field(ge=0, le=600, description="when the rotor fails [s]")] = 5.0
    disturbance: Annotated[float, Field(ge=0, le=1e4, description="torque variance multiplier [-]")] = 10.0
    geometry: GeometryName = "thesis"

    @field_validator("seeds")
    @classmethod
    def _seeds(cls, v: list[int]) -> list[int]:
        return _no_reserved(v)

    @model_validator(mode="after")
    def _fault_in_flight(self) -> Survival:
        if self.fault_time_s >= self.duration_s:
            raise ValueError(f"fault_time_s: must be before the flight ends at {self.duration_s:g} s "
                             f"(got {self.fault_time_s:g})")  # fmt: skip
        return self


class Screens(BaseModel):
    """Thresholds of the cheap screens (:mod:`octospar.codesign.screens`)."""

    model_config = _STRICT
    condition_max: Annotated[float, Field(gt=1, le=1e6, description="largest cond(V) of the normalised CAM")] = 7.5
    casing_clearance_m: Annotated[
        float, Field(ge=-0.2, le=0.1, description="least casing-casing gap [m]; negative: a common chord allowed")
    ] = 0.0
    as_constraints: Annotated[
        bool,
        Field(
            description="tell a screened trial as infeasible (a violated constraint), not failed, so the "
            "sampler learns where the screens are"
        ),  # fmt: skip
    ] = False


class Battery(BaseModel):
    """The battery a hover flight time is given for: usable energy times the drive's efficiency over the
    hover power. The defaults are assumptions, not the thesis's: Table 2.5 gives the battery only as
    196 g, about a 4S 1500 mAh LiPo (22.2 Wh); an efficiency of 1 makes the time an upper bound."""

    model_config = _STRICT
    energy_Wh: Annotated[float, Field(gt=0, le=1e4, description="nominal energy [Wh]")] = 22.2
    usable_fraction: Annotated[float, Field(gt=0, le=1, description="share of it flown before landing [-]")] = 0.8
    drive_efficiency: Annotated[
        float, Field(gt=0, le=1, description="mechanical over electrical power of motor and ESC [-]")
    ] = 1.0

    def hover_minutes(self, power_W: float) -> float:
        """Hover time on this battery at a mechanical hover power [W] [min]."""
        return self.energy_Wh * self.usable_fraction * self.drive_efficiency * 60.0 / power_W


class Mission(BaseModel):
    """The mission objective: the deepest of ``depths`` to which (and to every shallower one) each of ``runs``
    inspection missions flies in, holds and comes back (:mod:`octospar.codesign.objectives`), within
    ``max_attitude_deg`` of its reference attitude where given (the camera's pointing). The mission
    spec gives the scenario, the stations' hold, the limits and the model mismatch; the candidate replaces its
    ``base`` and ``vehicle``, and ``seed`` here replaces its seed (run k flies seed + k)."""

    model_config = _STRICT
    spec: Annotated[str, Field(min_length=1, description="a mission spec file, relative to this spec")]
    seed: Annotated[int, Field(ge=0, description="run k flies seed + k; a search seed")] = 1
    runs: Annotated[int, Field(ge=1, le=50, description="missions per depth")] = 2
    depths: Annotated[
        list[Annotated[float, Field(gt=0, le=200)]],
        Field(min_length=1, max_length=20, description="station depths [m]; empty: the mission's own"),
    ] = []
    max_attitude_deg: Annotated[
        float | None,
        Field(gt=0, le=180, description="a run passes only if its peak attitude error stays within this [deg]"),
    ] = None

    @model_validator(mode="after")
    def _search_seeds(self) -> Mission:
        _no_reserved(list(range(self.seed, self.seed + self.runs)))
        return self


class Evaluation(BaseModel):
    """The bar of the held-out evaluation (``octospar codesign SPEC --evaluate SEEDS``) and the hulls it
    flies; its seeds come from the command, never from a spec, which only chooses."""

    model_config = _STRICT
    hulls: Annotated[list[Literal["sphere", "casings"]], Field(min_length=1, max_length=2)] = ["sphere"]
    reach_target_m: Annotated[float, Field(gt=0, le=100, description="depth every reach seed must pass [m]")] = 44.0
    survival_max_m: Annotated[float, Field(gt=0, le=10, description="largest error after any rotor-out [m]")] = 0.15
    power_ratio_max: Annotated[float, Field(gt=0, le=10, description="hover power over the base's, at most")] = 1.2


class CodesignSpec(BaseModel):
    """A co-design study: the base config, the space, the flights, the screens, the sampler and the budget."""

    model_config = _STRICT
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", max_length=80)] = "codesign"
    base: BaseSpec = BaseSpec()
    space: Space = Space()
    reach: Reach = Reach()
    survival: Survival = Survival()
    screens: Screens = Screens()
    battery: Battery = Battery()
    evaluation: Evaluation = Evaluation()
    mission: Mission | None = None
    start: Annotated[
        list[dict[str, float | str]],
        Field(max_length=200, description="points flown first, after the base's (family or per-unit parameters)"),
    ] = []
    sampler: Literal["nsga2", "tpe"] = "tpe"  # the better front on 3 of 3 seeds (docs/codesign.md)
    population: Annotated[int, Field(ge=2, le=1000, description="NSGA-II population size")] = 20
    trials: Annotated[int, Field(ge=1, le=100_000, description="trials in all, the thesis's trial 0 among them")] = 50
    seed: Annotated[int, Field(ge=0, description="the sampler's seed")] = 0

    @field_validator("start")
    @classmethod
    def _start_keys(cls, points: list[dict[str, float | str]]) -> list[dict[str, float | str]]:
        for k, p in enumerate(points):
            unknown = [key for key in p if not re.fullmatch(r"D_max_m|c_top|c_bottom|b_frac|rotor|[cbr]_[1-9]\d*", key)]
            if unknown:
                raise ValueError(f"start.{k}: unknown parameter {unknown[0]!r}")
        return points


def geometry_path(name: str, base_dir: Path) -> str:
    """A flight's ``geometry``: a built-in's name as it is, a geometry file relative to the spec's folder."""
    return str(base_dir / name) if name.lower().endswith((".yaml", ".yml")) else name


def parse_codesign(data: Any, source: str = "codesign spec") -> CodesignSpec:
    """Validate a co-design mapping.

    Raises
    ------
    InputError
        One line naming the first invalid field.
    """
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(f"{source}: expected a mapping (space, reach, survival, ...), got {type(data).__name__}")
    reject_nan(data, source)
    try:
        return CodesignSpec.model_validate(data)
    except ValidationError as exc:
        raise InputError(describe_validation_error(exc, source)) from None


def load_codesign(path: str | Path) -> CodesignSpec:
    """Read and validate a co-design spec file.

    Raises
    ------
    InputError
        Missing file, malformed YAML (with its line) or an invalid field (named).
    """
    data = read_yaml(Path(path), "codesign spec")
    space = data.get("space") if isinstance(data, dict) else None

    def beside(name: Any) -> Any:  # one's own log: a path beside the spec, made absolute
        is_log = isinstance(name, str) and name.lower().endswith(".csv")
        return str((Path(path).parent / name).resolve()) if is_log else name

    if isinstance(space, dict):
        if isinstance(space.get("rotors"), list):
            space["rotors"] = [beside(r) for r in space["rotors"]]
        if isinstance(space.get("rotor_mass_kg"), dict):
            space["rotor_mass_kg"] = {beside(k): v for k, v in space["rotor_mass_kg"].items()}
    mission = data.get("mission") if isinstance(data, dict) else None
    if isinstance(mission, dict) and isinstance(mission.get("spec"), str):
        mission["spec"] = str((Path(path).parent / mission["spec"]).resolve())
    return parse_codesign(data, str(path))

"""The tuning spec: what to tune, against which flights and objective, and how to search (strict YAML).

::

    name: attitude-x10
    controller: attitude                  # attitude | position | pose
    base: {preset: octospar}              # or {config: best.yaml}; dotted overrides in set:
    objective:
      kind: eq7.6                         # eq7.6 | eq7.12 | peak | reach
      scenario: stabilization
      disturbance: [10]                   # torque multipliers; every one is flown on every seed
      duration_s: 10
      seeds: [0, 1, 2]
      k: 0                                # robust objective: mean + k std over the flights
      constraint: no_collision            # or none
    parameters: {Q_w: {low: 1, high: 10}, N_c: null}
    mode: closed-loop                     # or surrogate (the thesis's method)
    sampler: eiplus                       # eiplus | tpe | random | gp (torch extra)
    trials: 30
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from octospar.errors import InputError
from octospar.params.config import describe_validation_error, reject_nan
from octospar.params.seeds import reserved_message
from octospar.studies.campaign.spec import BaseSpec, GeometryName, ScenarioName, read_yaml

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False)
Kind = Literal["eq7.6", "eq7.12", "peak", "reach"]
PosFloat = Annotated[float, Field(gt=0)]

#: each controller's default objective: Eq. 7.6 as §7.2 flew it, Eq. 7.12 as §7.3 did
DEFAULT_KIND = {"attitude": "eq7.6", "position": "eq7.12", "pose": "eq7.12"}
#: the flight each objective flies unless the spec says otherwise
KIND_DEFAULTS: dict[str, dict[str, Any]] = {
    "eq7.6": {"scenario": "stabilization", "duration_s": 10.0},
    "eq7.12": {"scenario": "worst-case", "duration_s": 25.0},
    "peak": {"scenario": "stabilization", "duration_s": 20.0},
    "reach": {"scenario": "worst-case", "duration_s": 60.0, "geometry": "spar", "constraint": "none"},
}


class ObjectiveSpec(BaseModel):
    """The flights a trial flies and the number they give (smaller is better)."""

    model_config = _STRICT
    kind: Kind = "eq7.6"
    scenario: ScenarioName = "stabilization"
    disturbance: Annotated[list[Annotated[float, Field(ge=0, le=1e4)]], Field(min_length=1)] = [10.0]
    geometry: GeometryName | None = None
    duration_s: Annotated[float, Field(gt=0, le=3600, description="flight time [s]")] = 10.0
    seeds: Annotated[list[Annotated[int, Field(ge=0)]], Field(min_length=1)] = [0]
    k: Annotated[float, Field(ge=0, le=100, description="robust objective: mean + k std over the flights")] = 0.0
    constraint: Literal["no_collision", "none"] = "no_collision"
    max_q_error: Annotated[
        float | None, Field(gt=0, le=2, description="infeasible if a flight's peak quaternion error exceeds this [-]")
    ] = None
    pos_scale_m: Annotated[float, Field(gt=0, description="peak: position error that counts as 1 [m]")] = 0.05
    q_scale: Annotated[float, Field(gt=0, description="peak: quaternion error that counts as 1 [-]")] = 0.10
    targets: Annotated[
        list[tuple[PosFloat, PosFloat]] | None,
        Field(description="peak: [position m, quaternion] that count as 1, one pair per disturbance (else the scales)"),
    ] = None

    @model_validator(mode="after")
    def _targets_per_disturbance(self) -> ObjectiveSpec:
        if self.targets is not None and len(self.targets) != len(self.disturbance):
            raise ValueError(f"targets: give one [position, quaternion] pair per disturbance ({len(self.disturbance)})")
        return self

    def scales(self, disturbance: float) -> tuple[float, float]:
        """The (position [m], quaternion [-]) errors that count as 1 in ``peak`` for a disturbance."""
        if self.targets is None:
            return self.pos_scale_m, self.q_scale
        return self.targets[self.disturbance.index(disturbance)]

    @field_validator("disturbance", mode="before")
    @classmethod
    def _listed(cls, value: Any) -> Any:
        return [value] if isinstance(value, (int, float)) and not isinstance(value, bool) else value


class TuningSpec(BaseModel):
    """A tuning study: controller, base config, objective, parameter span overrides and search settings."""

    model_config = _STRICT
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", max_length=80)] = "tune"
    controller: Literal["attitude", "position", "pose"] = "attitude"
    base: BaseSpec = BaseSpec(preset="octospar")
    objective: ObjectiveSpec = ObjectiveSpec()
    parameters: dict[str, Any] = {}
    mode: Literal["closed-loop", "surrogate"] = "closed-loop"
    sampler: Literal["eiplus", "tpe", "random", "gp"] = "eiplus"
    trials: Annotated[int, Field(ge=1, le=100_000, description="closed loop: flown trials")] = 30
    training: Annotated[int, Field(ge=2, le=100_000, description="surrogate: random training flights")] = 100
    iterations: Annotated[int, Field(ge=1, le=10_000, description="surrogate: BO steps on the GP")] = 30
    startup_trials: Annotated[int, Field(ge=1, le=1000, description="random trials before the GP proposes")] = 5
    exploration_ratio: Annotated[float, Field(gt=0, le=10, description="EI-plus t_sigma")] = 0.5
    outlier_threshold: Annotated[
        float | None, Field(gt=0, description="surrogate: drop training values above this (null: Tukey fence)")
    ] = None
    seed: Annotated[int, Field(ge=0, description="seed of the sampler's Generator")] = 0
    start_from_base: Annotated[
        bool, Field(description="closed loop: the first trial flies the base config's own values (if in the spans)")
    ] = True

    @model_validator(mode="after")
    def _tune_on_unreserved_seeds(self) -> TuningSpec:
        # the study's own flights choose; the validation flights (``tune --validate``) may fly reserved seeds
        reserved = reserved_message(self.objective.seeds)
        if reserved is not None:
            raise ValueError(f"objective.seeds: {reserved}")
        return self


def parse_tuning_spec(data: Any, source: str = "spec") -> TuningSpec:
    """Validate a spec mapping; a missing objective takes the controller's default (Eq. 7.6 or 7.12).

    Raises
    ------
    InputError
        One line naming the first invalid field.
    """
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(f"{source}: expected a mapping (controller, objective, parameters, ...), got "
                         f"{type(data).__name__}")  # fmt: skip
    reject_nan(data, source, brackets=True)
    data = dict(data)
    given = data.get("objective") or {}
    if isinstance(given, dict):
        kind = given.get("kind", DEFAULT_KIND.get(str(data.get("controller", "attitude")), "eq7.6"))
        data["objective"] = {**KIND_DEFAULTS.get(str(kind), {}), **given, "kind": kind}
    try:
        return TuningSpec.model_validate(data)
    except ValidationError as exc:
        raise InputError(describe_validation_error(exc, source)) from None


def load_tuning_spec(path: Path | None, overrides: dict[str, Any] | None = None) -> TuningSpec:
    """Read a spec file (or start from the defaults) and apply the command line's overrides.

    Parameters
    ----------
    overrides
        Top-level keys (``controller``, ``mode``, ...) and ``objective.<field>`` and ``base.<field>`` keys
        that replace the file's (a ``base.config`` given here is relative to the working folder).

    Raises
    ------
    InputError
        Missing file, malformed YAML (with its line) or an invalid field (named).
    """
    data = {} if path is None else read_yaml(path, "tuning spec")
    data = {} if data is None else data
    source = "spec" if path is None else str(path)
    if not isinstance(data, dict):
        return parse_tuning_spec(data, source)
    data = dict(data)
    base = data.get("base")
    if path is not None and isinstance(base, dict) and isinstance(base.get("config"), str):
        if not Path(base["config"]).is_absolute():  # the file's own base config is relative to the file
            data["base"] = {**base, "config": str(path.parent / base["config"])}
    objective = data.get("objective")
    if path is not None and isinstance(objective, dict) and isinstance(objective.get("geometry"), str):
        g = objective["geometry"]  # a geometry file too
        if Path(g).suffix.lower() in (".yaml", ".yml") and not Path(g).is_absolute():
            data["objective"] = {**objective, "geometry": str(path.parent / g)}
    for key, value in (overrides or {}).items():
        section, _, field = key.partition(".")
        if field and section in ("objective", "base"):
            data[section] = {**(data.get(section) or {}), field: value}
        else:
            data[key] = value
    spec = parse_tuning_spec(data, source)
    return spec

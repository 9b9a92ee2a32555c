"""Settings of the design tools: orientation search, feasibility, rotor choice, sizing (§2)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, field_validator, model_validator
from pydantic.dataclasses import dataclass

from octospar.params._types import STRICT, NonNeg, Pos


@dataclass(frozen=True, config=STRICT)
class DesignSettings:
    """Grid search over the pairwise rotor directions (§2.3, Table 2.2, App. G.3)."""

    levels: Annotated[int, Field(ge=2, le=21, description="grid levels per coefficient; levels**8 candidates")] = 5
    condition_max: Annotated[float, Field(gt=1, description="keep V only if cond(V) < this (Eq. 2.14)")] = 7.5
    min_abs_vx: Annotated[float, Field(ge=0, le=1, description="keep V only if min |V_x| > this (E2)")] = 0.1
    min_abs_vy: Annotated[float, Field(ge=0, le=1, description="keep V only if min |V_y| > this (Eq. 2.16)")] = 0.0
    min_abs_vz: Annotated[float, Field(ge=0, le=1, description="keep V only if min |V_z| > this (Eq. 2.17)")] = 0.0
    hover_setpoint_frac: Annotated[
        float, Field(ge=0, le=1, description="hover set-point as a fraction of K_F (E2: K_F/2)")
    ] = 0.5
    hover_margin_N: Annotated[
        float, Field(gt=0, description="keep V only if |set-point - |f_hover,i|| < this for all rotors [N] (E2)")
    ] = 2.5
    pair_signs: Annotated[
        tuple[tuple[int, int], ...],
        Field(description="per rotor pair, the signs of (c, b); a alternates within the pair (Table 2.2)"),
    ] = ((1, 1), (-1, 1), (-1, -1), (1, -1))
    prefilter: Annotated[
        bool, Field(description="drop directions that violate the per-rotor row bounds before the product")
    ] = True
    chunk_size: Annotated[int, Field(ge=1000, le=10_000_000, description="candidates evaluated per chunk")] = 250_000
    refine: Annotated[bool, Field(description="run a continuous refinement (COBYLA) from the best grid point")] = True
    refine_min_abs_row: Annotated[
        float,
        Field(ge=0, le=1, description="floor on min |V_x|, |V_y|, |V_z| in the refinement ('non-zero' made concrete)"),
    ] = 0.1

    @field_validator("pair_signs")
    @classmethod
    def _check_pairs(cls, value: tuple[tuple[int, int], ...]) -> tuple[tuple[int, int], ...]:
        if not value or any(s not in (-1, 1) for pair in value for s in pair):
            raise ValueError("each pair needs two signs, each +1 or -1")
        return value


@dataclass(frozen=True, config=STRICT)
class FeasibilitySettings:
    """Blade roll angles over which the CAM is evaluated (Eq. 2.20-2.23, Table B.3)."""

    angle_min_deg: Annotated[float, Field(ge=-180, le=180)] = -90.0
    angle_max_deg: Annotated[float, Field(ge=-180, le=180)] = 90.0
    angle_step_deg: Annotated[float, Field(gt=0, le=360)] = 10.0

    @model_validator(mode="after")
    def _check_range(self) -> FeasibilitySettings:
        if self.angle_max_deg < self.angle_min_deg:
            raise ValueError("angle_max_deg must not be below angle_min_deg")
        return self


@dataclass(frozen=True, config=STRICT)
class RankingWeights:
    """Weights of the four criteria of §2.3.3 in the rank-sum (Borda) choice of a rotor."""

    motor_efficiency: NonNeg = 1.0
    total_efficiency: NonNeg = 1.0
    max_force: NonNeg = 1.0
    max_torque: NonNeg = 1.0


@dataclass(frozen=True, config=STRICT)
class RotorSelection:
    """Settings for choosing the motor/propeller from thrust-stand data (§2.3.3)."""

    hover_force_N: Annotated[
        float | None, Field(gt=0, description="mean rotor force in hover [N]; null: m*g / v_z(0 deg) (Eq. 2.24)")
    ] = None
    weights: RankingWeights = RankingWeights()


@dataclass(frozen=True, config=STRICT)
class Component:
    """One line of the mass budget (Table 2.5)."""

    name: str
    units: Annotated[int, Field(ge=1)]
    unit_mass_kg: Annotated[float, Field(gt=0)]
    listed_mass_kg: Annotated[float | None, Field(gt=0, description="summed weight as printed, if any [kg]")] = None


THESIS_COMPONENTS = (
    Component("Motor", 8, 0.0455, 0.36),
    Component("Propeller", 8, 0.0105, 0.084),
    Component("ESC", 8, 0.002, 0.016),
    Component("Battery", 1, 0.196, 0.196),
    Component("Frame", 1, 0.152, 0.152),
    Component("Wiring", 1, 0.02, 0.02),
    Component("Others", 1, 0.02, 0.02),
    Component("Depth camera", 1, 0.0756, 0.0756),
    Component("Tracking camera", 1, 0.055, 0.055),
    Component("RGB camera and LED light source", 1, 0.04, 0.04),
)


@dataclass(frozen=True, config=STRICT)
class SizingSettings:
    """Dimensions for the size estimate (§2.4, Eq. 2.27, Table 2.4) and the mass budget (Table 2.5)."""

    D_max_m: Annotated[float, Field(gt=0, le=10, description="largest vehicle diameter D_max [m]")] = 0.5
    D_rotor_m: Annotated[float, Field(gt=0, le=5, description="propeller diameter D_rotor [m] (5 in)")] = 0.127
    L_slack_m: Annotated[float, Field(ge=0, le=1, description="gap between propeller tip and ring L_slack [m]")] = 0.01
    L_cube_m: Annotated[float, Field(gt=0, le=5, description="side of the central case L_cube [m]")] = 0.06
    inspection_depth_m: Annotated[
        float, Field(gt=0, description="blade depth the vehicle must reach [m] (2/3 of the blade, §2.4)")
    ] = 40.29
    cuboid_m: Annotated[
        tuple[Pos, Pos, Pos] | None,
        Field(description="cuboid sides (A, B, C) for the inertia (Eq. 3.40) [m]; null: 2 L_rod/sqrt(3) each"),
    ] = None
    components: tuple[Component, ...] = THESIS_COMPONENTS

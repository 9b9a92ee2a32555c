"""Settings of the world: blade, ground/ceiling effect, random torques, sensors, integration (§3)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field
from pydantic.dataclasses import dataclass

from octospar.params._types import STRICT, NonNeg, Pos


@dataclass(frozen=True, config=STRICT)
class Blade:
    """The blade interior the vehicle flies in (§1.2, §2.2, Eq. 3.41-3.42, Tables B.1-B.2, E10)."""

    geometry: Annotated[
        Literal["thesis", "spar"],
        Field(description="thesis: linear walls in z, point vehicle; spar: square box spar of Table B.2"),
    ] = "thesis"
    length_m: Annotated[float, Field(gt=0, le=300, description="blade length L [m] (NREL 5-MW)")] = 61.5
    deflection_x_m: Annotated[float, Field(ge=-50, le=50, description="tip deflection out of plane x_def [m]")] = 6.0
    deflection_z_m: Annotated[float, Field(ge=-50, le=50, description="tip deflection in plane z_def [m]")] = -0.8
    frequency_hz: Annotated[float, Field(ge=0, le=100, description="oscillation frequency [Hz]")] = 0.699
    trajectory: Annotated[
        Literal["code", "equation"],
        Field(description="code: App. G.2 (half amplitude, x leads by pi/2, E10); equation: Eq. 2.1-2.2"),
    ] = "code"
    phase_time_s: Annotated[float, Field(ge=0, description="time at which the oscillation phase is zero [s]")] = 1.0
    wall_offset_m: Annotated[float, Field(gt=0, le=10, description="thesis walls z = +-(offset - slope*y) [m]")] = 0.615
    wall_slope: Annotated[float, Field(ge=0, le=1, description="thesis wall slope [m/m] (Eq. 3.41-3.42)")] = 0.012
    vehicle_radius_m: Annotated[float, Field(ge=0, le=5, description="vehicle radius in the spar, D_max/2 [m]")] = 0.25


@dataclass(frozen=True, config=STRICT)
class GroundEffect:
    """Ground and ceiling effect (§3.5.1, Table 3.2, App. G.4), from the centre or from every rotor disc."""

    enabled: bool = True
    model: Annotated[
        Literal["auto", "centre", "rotors"],
        Field(
            description="centre: global-z thrust from the vehicle's centre (the thesis's); rotors: each disc "
            "against each wall; auto: rotors in the spar, centre in the thesis's tube (a point vehicle)"
        ),
    ] = "auto"
    rotor_radius_m: Annotated[float, Field(gt=0, le=1, description="propeller radius R [m]")] = 0.0635
    rho: Annotated[float, Field(ge=0, le=10, description="tuning parameter rho [-]")] = 1.0
    a1: Annotated[float, Field(gt=0, le=10, description="ceiling tuning parameter a_1 [-]")] = 0.9
    a2: Annotated[float, Field(ge=0, le=10, description="ceiling tuning parameter a_2 [m]")] = 0.5
    active_radii: Annotated[float, Field(gt=0, le=100, description="effect is on within this many R of a wall")] = 5.0
    max_factor: Annotated[
        float | None,
        Field(gt=1, description="cap on T_out/T_in; null: none, as in the thesis (Eq. 3.46 has a pole at R/4)"),
    ] = None


@dataclass(frozen=True, config=STRICT)
class Disturbance:
    """Random body torques (§3.5.2, Table 3.3, E14), held between draws."""

    multiplier: Annotated[float, Field(ge=0, le=1e4, description="scales the variances (0: no torques)")] = 1.0
    torque_variance_Nm2: Annotated[
        tuple[NonNeg, NonNeg, NonNeg], Field(description="roll, pitch, yaw torque variances [N^2 m^2] (Table 3.3)")
    ] = (1.87e-5, 1.18e-4, 4.28e-5)
    hold_rate_hz: Annotated[float, Field(gt=0, le=1e4, description="rate of new torque draws [Hz]")] = 100.0


@dataclass(frozen=True, config=STRICT)
class Sensors:
    """White-noise measurements (§3.6, Table 3.5)."""

    rate_hz: Annotated[float, Field(gt=0, le=1e4, description="sample rate of all measurements [Hz]")] = 100.0
    var_position_m2: NonNeg = 4e-4
    var_velocity_m2_s2: NonNeg = 1e-3
    var_acceleration_m2_s4: NonNeg = 1e-2
    var_rate_rad2_s2: NonNeg = 4e-4
    var_quaternion: NonNeg = 4e-4
    dropout: Annotated[
        tuple[NonNeg, Pos] | None, Field(description="(start, duration) [s] with no measurement delivered")
    ] = None
    dropout_period_s: Annotated[
        float | None,
        Field(gt=0, le=3600, description="repeated drop-outs: one every this long, the first at t = period [s]"),
    ] = None
    dropout_length_s: Annotated[float, Field(gt=0, le=3600, description="length of each repeated drop-out [s]")] = 0.5
    dropout_channels: Annotated[
        Literal["all", "position"],
        Field(
            description="what a drop-out takes: every sensor, or the external position and velocity fix "
            "(the IMU's acceleration, rates and attitude still arrive)"
        ),
    ] = "all"
    outlier_probability: Annotated[
        float, Field(ge=0, le=1, description="chance that a sample carries a spike (outlier) [-]")
    ] = 0.0
    outlier_sigma: Annotated[
        float, Field(ge=0, le=1e4, description="size of a spike, in standard deviations of each entry's noise [-]")
    ] = 20.0
    position_bias_m: Annotated[tuple[float, float, float], Field(description="constant position bias [m]")] = (0, 0, 0)
    position_drift_m_s: Annotated[
        tuple[float, float, float], Field(description="position bias growing from t = 0 at this rate [m/s]")
    ] = (0, 0, 0)


@dataclass(frozen=True, config=STRICT)
class Simulation:
    """Integration of the plant."""

    dt_s: Annotated[float, Field(gt=0, le=0.01, description="fixed integration step [s] (RK4)")] = 0.001
    compiled: Annotated[
        bool, Field(description="compile the plant's, the MPCs' and the filters' functions to C (gcc) when available")
    ] = True
    ideal_rotors: Annotated[bool, Field(description="rotor forces follow their commands at once")] = False
    collisions: Annotated[bool, Field(description="end the flight when the vehicle touches a wall")] = True


@dataclass(frozen=True, config=STRICT)
class Truth:
    """The plant's own parameters where they differ from what the estimators and controllers believe.

    Every ``null`` takes the believed value (``vehicle`` / ``rotor``); the plant alone sees these,
    so a flight with them is a model-mismatch flight.
    """

    mass_kg: Annotated[float | None, Field(gt=0, le=100, description="true mass [kg]")] = None
    inertia_kg_m2: Annotated[tuple[Pos, Pos, Pos] | None, Field(description="true principal inertia [kg m^2]")] = None
    drag_N_s_m: Annotated[float | None, Field(ge=0, le=100, description="true translational drag [N s/m]")] = None
    time_constant_s: Annotated[float | None, Field(gt=0, le=10, description="true rotor time constant [s]")] = None
    dead_time_s: Annotated[float | None, Field(ge=0, le=1, description="true rotor dead time [s]")] = None
    mass_scale: Annotated[
        float | None, Field(gt=0, le=10, description="true mass over believed mass (when mass_kg is null) [-]")
    ] = None
    inertia_scale: Annotated[
        tuple[Pos, Pos, Pos] | None,
        Field(description="true principal inertia over believed, per axis (when inertia_kg_m2 is null) [-]"),
    ] = None
    rotor_gain: Annotated[
        tuple[NonNeg, ...] | None,
        Field(description="per rotor: true K_F over believed K_F (force realised per N commanded) [-]"),
    ] = None

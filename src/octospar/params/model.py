"""Frozen, validated parameter objects for the vehicle, its rotors and the design tools.

Every class is a frozen dataclass validated by pydantic, so the same object is both the
typed parameter record the code passes around and the schema a YAML config file is
checked against (unknown keys, out-of-range values and NaN are rejected, naming the
field). Defaults are the thesis's values (SPEC.md §2); :mod:`octospar.params.presets`
builds the named presets from them.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import ConfigDict, Field, field_validator, model_validator
from pydantic.dataclasses import dataclass

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False, validate_default=True)

Pos = Annotated[float, Field(gt=0)]
NonNeg = Annotated[float, Field(ge=0)]

#: Rotor position sign pattern S of the thesis (SPEC.md §2); P_hat = S / sqrt(3).
THESIS_SIGNS: tuple[tuple[int, ...], ...] = (
    (1, -1, 1, -1, 1, -1, 1, -1),
    (1, 1, 1, 1, -1, -1, -1, -1),
    (1, 1, -1, -1, -1, -1, 1, 1),
)


@dataclass(frozen=True, config=_STRICT)
class Vehicle:
    """Rigid-body and geometry parameters of the vehicle."""

    mass_kg: Annotated[float, Field(gt=0, le=100, description="total mass m [kg] (Table 2.5 total)")] = 0.8422
    gravity_m_s2: Annotated[float, Field(gt=0, le=30, description="gravitational acceleration g [m/s^2]")] = 9.8
    drag_N_s_m: Annotated[float, Field(ge=0, le=100, description="translational drag C_d [N s/m] (App. G.2)")] = 0.5
    inertia_kg_m2: Annotated[
        tuple[Pos, Pos, Pos], Field(description="principal inertia (I_xx, I_yy, I_zz) [kg m^2] (App. G.1)")
    ] = (0.0028, 0.0028, 0.0028)
    rod_length_m: Annotated[
        float, Field(gt=0, le=10, description="rotor distance from the centre of mass L_rod [m] (Eq. 3.49, E6)")
    ] = 0.113
    sign_pattern: Annotated[
        tuple[tuple[int, ...], ...],
        Field(description="3 x N rotor position signs S; rotor i sits at L_rod * S_i / sqrt(3) [-]"),
    ] = THESIS_SIGNS

    @field_validator("sign_pattern")
    @classmethod
    def _check_signs(cls, value: tuple[tuple[int, ...], ...]) -> tuple[tuple[int, ...], ...]:
        if len(value) != 3 or len({len(row) for row in value}) != 1:
            raise ValueError("must be 3 rows of equal length (one column per rotor)")
        if any(v not in (-1, 1) for row in value for v in row):
            raise ValueError("entries must be +1 or -1")
        return value

    @property
    def n_rotors(self) -> int:
        """Number of rotors N [-]."""
        return len(self.sign_pattern[0])

    @property
    def hover_force_N(self) -> float:
        """Weight m*g [N] that the rotors must balance in hover."""
        return self.mass_kg * self.gravity_m_s2

    def positions(self, normalised: bool = False) -> np.ndarray:
        """Rotor positions in the body frame, shape (3, N).

        Parameters
        ----------
        normalised
            If True return the normalised displacement P_hat = S/sqrt(3) (unit vectors, used
            by the design search); otherwise the real positions L_rod*S/sqrt(3) [m].
        """
        scale = 1.0 if normalised else self.rod_length_m
        return scale * np.asarray(self.sign_pattern, dtype=float) / np.sqrt(3.0)


@dataclass(frozen=True, config=_STRICT)
class Rotor:
    """Static and dynamic parameters of one motor/propeller/ESC unit (all rotors alike)."""

    K_F_N: Annotated[float, Field(gt=0, le=1e3, description="force coefficient K_F = max thrust [N] (Eq. 3.1)")] = 10.414
    K_tau_Nm: Annotated[float, Field(gt=0, le=1e2, description="torque coefficient K_tau [N m] (Eq. 3.2)")] = 0.1123
    time_constant_s: Annotated[float, Field(gt=0, le=10, description="FOPDT time constant [s] (§3.1.2)")] = 0.085
    dead_time_s: Annotated[float, Field(ge=0, le=1, description="FOPDT dead time [s] (§3.1.2)")] = 0.02
    reversal_time_constant_s: Annotated[
        float, Field(gt=0, le=100, description="time constant after a sign change of the force [s]")
    ] = 5.0
    reversal_duration_s: Annotated[
        float, Field(ge=0, le=10, description="how long the slow time constant holds after a sign change [s]")
    ] = 0.18
    damping: Annotated[float, Field(gt=0, le=10, description="zeta of the discrete 2nd-order model (Eq. 3.8)")] = 1.0
    natural_frequency_rad_s: Annotated[
        float, Field(gt=0, le=1e3, description="omega_n of the discrete 2nd-order model [rad/s] (Eq. 3.8)")
    ] = 19.0

    @property
    def kappa_m(self) -> float:
        """Thrust-to-drag coefficient kappa = K_tau / K_F [m] (Eq. 2.5, 3.3)."""
        return self.K_tau_Nm / self.K_F_N


@dataclass(frozen=True, config=_STRICT)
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


@dataclass(frozen=True, config=_STRICT)
class FeasibilitySettings:
    """Blade roll angles over which the CAM is evaluated (Eq. 2.20-2.23, Table B.3)."""

    angle_min_deg: Annotated[float, Field(ge=-180, le=180)] = -90.0
    angle_max_deg: Annotated[float, Field(ge=-180, le=180)] = 90.0
    angle_step_deg: Annotated[float, Field(gt=0, le=360)] = 10.0

    @model_validator(mode="after")
    def _check_range(self) -> "FeasibilitySettings":
        if self.angle_max_deg < self.angle_min_deg:
            raise ValueError("angle_max_deg must not be below angle_min_deg")
        return self


@dataclass(frozen=True, config=_STRICT)
class RankingWeights:
    """Weights of the four criteria of §2.3.3 in the rank-sum (Borda) choice of a rotor."""

    motor_efficiency: NonNeg = 1.0
    total_efficiency: NonNeg = 1.0
    max_force: NonNeg = 1.0
    max_torque: NonNeg = 1.0


@dataclass(frozen=True, config=_STRICT)
class RotorSelection:
    """Settings for choosing the motor/propeller from thrust-stand data (§2.3.3)."""

    hover_force_N: Annotated[
        float | None, Field(gt=0, description="mean rotor force in hover [N]; null: m*g / v_z(0 deg) (Eq. 2.24)")
    ] = None
    weights: RankingWeights = RankingWeights()


@dataclass(frozen=True, config=_STRICT)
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


@dataclass(frozen=True, config=_STRICT)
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


@dataclass(frozen=True, config=_STRICT)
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


@dataclass(frozen=True, config=_STRICT)
class GroundEffect:
    """Ground and ceiling effect on the global-z rotor force (§3.5.1, Table 3.2, App. G.4)."""

    enabled: bool = True
    rotor_radius_m: Annotated[float, Field(gt=0, le=1, description="propeller radius R [m]")] = 0.0635
    rho: Annotated[float, Field(ge=0, le=10, description="tuning parameter rho [-]")] = 1.0
    a1: Annotated[float, Field(gt=0, le=10, description="ceiling tuning parameter a_1 [-]")] = 0.9
    a2: Annotated[float, Field(ge=0, le=10, description="ceiling tuning parameter a_2 [m]")] = 0.5
    active_radii: Annotated[float, Field(gt=0, le=100, description="effect is on within this many R of a wall")] = 5.0
    max_factor: Annotated[
        float | None,
        Field(gt=1, description="cap on T_out/T_in; null: none, as in the thesis (Eq. 3.46 has a pole at R/4)"),
    ] = None


@dataclass(frozen=True, config=_STRICT)
class Disturbance:
    """Random body torques (§3.5.2, Table 3.3, E14), held between draws."""

    multiplier: Annotated[float, Field(ge=0, le=1e4, description="scales the variances (0: no torques)")] = 1.0
    torque_variance_Nm2: Annotated[
        tuple[NonNeg, NonNeg, NonNeg], Field(description="roll, pitch, yaw torque variances [N^2 m^2] (Table 3.3)")
    ] = (1.87e-5, 1.18e-4, 4.28e-5)
    hold_rate_hz: Annotated[float, Field(gt=0, le=1e4, description="rate of new torque draws [Hz]")] = 100.0


@dataclass(frozen=True, config=_STRICT)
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


@dataclass(frozen=True, config=_STRICT)
class Simulation:
    """Integration of the plant."""

    dt_s: Annotated[float, Field(gt=0, le=0.01, description="fixed integration step [s] (RK4)")] = 0.001
    compiled: Annotated[bool, Field(description="compile the plant step to C with gcc when available")] = True
    ideal_rotors: Annotated[bool, Field(description="rotor forces follow their commands at once")] = False
    collisions: Annotated[bool, Field(description="end the flight when the vehicle touches a wall")] = True


@dataclass(frozen=True, config=_STRICT)
class UKFSettings:
    """Unscented Kalman filter on [x y z q0 q1 q2 q3] (§5.2-5.3, Table 5.2, E12)."""

    alpha: Annotated[float, Field(gt=0, le=1, description="sigma-point spread alpha [-]")] = 1e-4
    beta: Annotated[float, Field(ge=0, le=10, description="prior-distribution parameter beta [-]")] = 2.0
    kappa: Annotated[float, Field(ge=-7, le=100, description="secondary scaling kappa_lambda [-]")] = 0.0
    Q_T: Annotated[float, Field(gt=0, description="process variance, positions (10^1.6) [m^2]")] = 10**1.6
    Q_R: Annotated[float, Field(gt=0, description="process variance, quaternion (10^-0.7) [-]")] = 10**-0.7
    R_T: Annotated[float, Field(gt=0, description="measurement variance, positions (10^0) [m^2]")] = 1.0
    R_R: Annotated[float, Field(gt=0, description="measurement variance, quaternion (10^2) [-]")] = 100.0
    P0: Annotated[float, Field(gt=0, description="initial error variance of every state")] = 1e-4


@dataclass(frozen=True, config=_STRICT)
class AKFSettings:
    """Augmented Kalman filter on [z', z, F_ext,z] (§5.4, Eq. 5.41-5.44, Table 5.3)."""

    M: Annotated[tuple[Pos, Pos, Pos], Field(description="process covariance diagonal (Table 5.3)")] = (1.3, 2.0, 1.0)
    N: Annotated[tuple[Pos, Pos], Field(description="measurement covariance diagonal for (z', z)")] = (4e-4, 1e-3)
    variant: Annotated[
        Literal["thesis", "full"],
        Field(description="thesis: only the body-z rotor force, rotated (Eq. 5.35); full: the whole rotated force"),
    ] = "thesis"
    P0: Annotated[float, Field(gt=0, description="initial error variance of every state")] = 1.0


@dataclass(frozen=True, config=_STRICT)
class UKFTuning:
    """Three-level log-grid search of the UKF's Q/R diagonal (§5.3, Fig. 5.3, App. G.5.3)."""

    parameters: Annotated[
        tuple[Literal["Q_T", "Q_R", "R_T", "R_R"], ...],
        Field(description="which of Q_T, Q_R, R_T, R_R to tune (App. G.5.3 tunes R_T, R_R, Q_R with Q_T = 1)"),
    ] = ("Q_T", "Q_R", "R_T", "R_R")
    levels: Annotated[int, Field(ge=2, le=11, description="grid points per parameter and level")] = 5
    resolutions: Annotated[
        tuple[Pos, ...], Field(description="spacing of each grid level in decades (text: 1, 0.25, 0.05)")
    ] = (1.0, 0.25, 0.05)
    centre_log10: Annotated[float, Field(ge=-10, le=10, description="centre of the outer grid [decades]")] = 0.0
    duration_s: Annotated[float, Field(gt=0, le=600, description="length of the scoring run [s]")] = 5.0
    workers: Annotated[int, Field(ge=1, le=256, description="parallel processes")] = 2


def _check_horizons(obj):
    if obj.Nc > obj.Np:
        raise ValueError(f"Nc = {obj.Nc} must not exceed Np = {obj.Np}")
    return obj


@dataclass(frozen=True, config=_STRICT)
class AttitudeMPCSettings:
    """Attitude NMPC on [w, q] with torque inputs (§6.2, Eq. 6.6-6.11, Table 7.3, E11, E15)."""

    sample_time_s: Annotated[float, Field(gt=0, le=1, description="T_s,att [s]")] = 0.015
    Np: Annotated[int, Field(ge=1, le=200, description="prediction horizon N_p [samples]")] = 10
    Nc: Annotated[int, Field(ge=1, le=200, description="control horizon N_c [samples]")] = 4
    Q_q: Annotated[float, Field(ge=0, description="weight on each quaternion error (10^4.75)")] = 10**4.75
    Q_w: Annotated[float, Field(ge=0, description="weight on each body-rate error (10^4.83)")] = 10**4.83
    R: Annotated[float, Field(ge=0, description="weight on each torque (10^3.09)")] = 10**3.09
    R_d: Annotated[float, Field(ge=0, description="weight on each torque change (10^5)")] = 1e5
    du: Annotated[
        Literal["previous", "first"],
        Field(description="du_k = u_k - u_{k-1} (previous, u_{-1} the last applied) or u_k - u_0 (first, App. G.1)"),
    ] = "previous"
    torque_bound_Nm: Annotated[
        float | None, Field(gt=0, description="|tau_i| bound [N m]; null: from the rotor saturation (E15)")
    ] = None
    max_iter: Annotated[int, Field(ge=1, le=100, description="Gauss-Newton SQP iterations per solve")] = 4
    time_budget_s: Annotated[
        float | None, Field(gt=0, description="a slower solve falls back to the previous plan; null: T_s")
    ] = None

    @model_validator(mode="after")
    def _horizons(self):
        return _check_horizons(self)


@dataclass(frozen=True, config=_STRICT)
class PositionMPCSettings:
    """Position NMPC on [p', p] with body-force inputs (§6.3, Eq. 6.12-6.16, Table 7.6, E9)."""

    sample_time_s: Annotated[float, Field(gt=0, le=5, description="T_s,pos [s]")] = 0.12
    Np: Annotated[int, Field(ge=1, le=200)] = 10
    Nc: Annotated[int, Field(ge=1, le=200)] = 4
    Q_pos: Annotated[tuple[NonNeg, NonNeg, NonNeg], Field(description="Q_x, Q_y, Q_z of Table 7.6")] = (
        10**4.64, 10**4.51, 10**4.87)  # fmt: skip
    Q_vel: Annotated[tuple[NonNeg, NonNeg, NonNeg], Field(description="Q_dx, Q_dy, Q_dz of Table 7.6")] = (
        10**7.73, 10**7.69, 10**7.81)  # fmt: skip
    weights_as_flown: Annotated[
        bool, Field(description="E9: apply Q_pos to the velocities and Q_vel to the positions, as App. G.6.3 flew")
    ] = True
    R: Annotated[tuple[NonNeg, NonNeg, NonNeg], Field(description="R_x, R_y, R_z")] = (10**4.96, 10**4.74, 10**4.91)
    R_d: Annotated[tuple[NonNeg, NonNeg, NonNeg], Field(description="R_dx, R_dy, R_dz")] = (10**2.73, 10**4.74, 10**2.9)
    du: Literal["previous", "first"] = "previous"
    use_disturbance_estimate: Annotated[bool, Field(description="feed the AKF's F_ext,z to the prediction")] = True
    max_iter: Annotated[int, Field(ge=1, le=100)] = 4
    time_budget_s: Annotated[float | None, Field(gt=0)] = None

    @model_validator(mode="after")
    def _horizons(self):
        return _check_horizons(self)


@dataclass(frozen=True, config=_STRICT)
class LoopSettings:
    """Which blocks the closed loop uses (Figs. 3.19, 4.2)."""

    state_estimator: Annotated[Literal["ukf", "none"], Field(description="none: raw measurements")] = "ukf"
    disturbance_estimator: Annotated[Literal["akf", "none"], Field(description="none: F_ext,z = 0")] = "akf"
    torque_share: Annotated[
        float, Field(gt=0, lt=1, description="share of the rotors' spare force given to torques (E15)")
    ] = 0.5
    compiled: Annotated[bool, Field(description="compile the MPCs' and filters' functions to C")] = True


@dataclass(frozen=True, config=_STRICT)
class Config:
    """Everything a command needs. Load from YAML with :func:`octospar.params.load_config`."""

    vehicle: Vehicle = Vehicle()
    rotor: Rotor = Rotor()
    design: DesignSettings = DesignSettings()
    feasibility: FeasibilitySettings = FeasibilitySettings()
    rotor_selection: RotorSelection = RotorSelection()
    sizing: SizingSettings = SizingSettings()
    blade: Blade = Blade()
    ground_effect: GroundEffect = GroundEffect()
    disturbance: Disturbance = Disturbance()
    sensors: Sensors = Sensors()
    simulation: Simulation = Simulation()
    ukf: UKFSettings = UKFSettings()
    akf: AKFSettings = AKFSettings()
    ukf_tuning: UKFTuning = UKFTuning()
    attitude_mpc: AttitudeMPCSettings = AttitudeMPCSettings()
    position_mpc: PositionMPCSettings = PositionMPCSettings()
    loop: LoopSettings = LoopSettings()

    @model_validator(mode="after")
    def _check_pairs_match_rotors(self) -> "Config":
        if 2 * len(self.design.pair_signs) != self.vehicle.n_rotors:
            raise ValueError(
                f"design.pair_signs has {len(self.design.pair_signs)} pairs but the vehicle has "
                f"{self.vehicle.n_rotors} rotors (need one pair per two rotors)"
            )
        return self

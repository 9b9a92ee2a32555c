"""Frozen, validated parameter objects: the vehicle, its rotors, and the whole :class:`Config`.

Every class is a frozen dataclass validated by pydantic, so the same object is both the
typed parameter record the code passes around and the schema a YAML config file is
checked against (unknown keys, out-of-range values and NaN are rejected, naming the
field). Defaults are the thesis's values (its tables and App. G; where those disagree,
``docs/errata.md`` says which one is used); :mod:`octospar.params.config` builds the named presets
from them.
"""

from __future__ import annotations

from dataclasses import dataclass as stdlib_dataclass
from dataclasses import fields
from typing import Annotated

import numpy as np
from pydantic import Field, field_validator, model_validator
from pydantic.dataclasses import dataclass

from octospar.params._types import STRICT, Pos
from octospar.params.control import (
    AllocatorSettings,
    AttitudeMPCSettings,
    LoopSettings,
    PoseMPCSettings,
    PositionMPCSettings,
    ReferenceSettings,
)
from octospar.params.design import DesignSettings, FeasibilitySettings, RotorSelection, SizingSettings
from octospar.params.environment import Blade, Disturbance, GroundEffect, Sensors, Simulation, Truth
from octospar.params.estimation import AKFSettings, UKFSettings, UKFTuning, WrenchObserverSettings
from octospar.params.faults import FaultDetection, Faults

#: Rotor position sign pattern S of the thesis, App. G.3 completed (E1); P_hat = S / sqrt(3).
THESIS_SIGNS: tuple[tuple[int, ...], ...] = (
    (1, -1, 1, -1, 1, -1, 1, -1),
    (1, 1, 1, 1, -1, -1, -1, -1),
    (1, 1, -1, -1, -1, -1, 1, 1),
)


@dataclass(frozen=True, config=STRICT)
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
    arm_scale: Annotated[
        tuple[Annotated[float, Field(ge=0.2, le=1.0)], ...],
        Field(description="each rotor's distance from the centre as a share of its full arm [-]; empty: all 1"),
    ] = ()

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
            by the design search); otherwise the real positions L_rod*S/sqrt(3) [m]. Either is
            times ``arm_scale`` per rotor when given.
        """
        scale = 1.0 if normalised else self.rod_length_m
        out = scale * np.asarray(self.sign_pattern, dtype=float) / np.sqrt(3.0)
        return out * np.asarray(self.arm_scale) if self.arm_scale else out


@dataclass(frozen=True, config=STRICT)
class Rotor:
    """Static and dynamic parameters of one motor/propeller/ESC unit (all rotors alike)."""

    K_F_N: Annotated[float, Field(gt=0, le=1e3, description="force coefficient K_F = max thrust [N] (Eq. 3.1)")] = (
        10.414
    )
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


@dataclass(frozen=True, config=STRICT)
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
    truth: Truth = Truth()
    ukf: UKFSettings = UKFSettings()
    akf: AKFSettings = AKFSettings()
    wrench_observer: WrenchObserverSettings = WrenchObserverSettings()
    ukf_tuning: UKFTuning = UKFTuning()
    attitude_mpc: AttitudeMPCSettings = AttitudeMPCSettings()
    position_mpc: PositionMPCSettings = PositionMPCSettings()
    reference: ReferenceSettings = ReferenceSettings()
    pose_mpc: PoseMPCSettings = PoseMPCSettings()
    loop: LoopSettings = LoopSettings()
    allocator: AllocatorSettings = AllocatorSettings()
    faults: Faults = Faults()
    fault_detection: FaultDetection = FaultDetection()

    @model_validator(mode="after")
    def _check_pairs_match_rotors(self) -> Config:
        if 2 * len(self.design.pair_signs) != self.vehicle.n_rotors:
            raise ValueError(
                f"design.pair_signs has {len(self.design.pair_signs)} pairs but the vehicle has "
                f"{self.vehicle.n_rotors} rotors (need one pair per two rotors)"
            )
        if self.vehicle.arm_scale and len(self.vehicle.arm_scale) != self.vehicle.n_rotors:
            raise ValueError(f"vehicle.arm_scale has {len(self.vehicle.arm_scale)} entries but the vehicle has "
                             f"{self.vehicle.n_rotors} rotors")  # fmt: skip
        gain = self.truth.rotor_gain
        if gain is not None and len(gain) != self.vehicle.n_rotors:
            raise ValueError(
                f"truth.rotor_gain has {len(gain)} entries but the vehicle has {self.vehicle.n_rotors} rotors"
            )
        if self.faults.rotor is not None and self.faults.rotor > self.vehicle.n_rotors:
            raise ValueError(f"faults.rotor is {self.faults.rotor} but the vehicle has {self.vehicle.n_rotors} rotors")
        return self

    def belief(self) -> Belief:
        """This config without what only the plant may see (``truth``, ``faults``): what the loop is built from."""
        return Belief(**{f.name: getattr(self, f.name) for f in fields(Belief)})


#: the sections of a :class:`Config` that the plant alone may see (the world, not what the loop believes)
WORLD_ONLY: tuple[str, ...] = ("truth", "faults")


@stdlib_dataclass(frozen=True, slots=True)
class Belief:
    """What the closed loop's blocks may know: a :class:`Config` without ``truth`` and ``faults``.

    The estimators, observers, controllers and allocators are built from a belief, so a block that
    reads the plant's true parameters or the injected faults fails at type-check (mypy: no such
    attribute) and at construction (``AttributeError``: the class has slots and no such fields).
    Make one with :meth:`Config.belief`.
    """

    vehicle: Vehicle
    rotor: Rotor
    design: DesignSettings
    feasibility: FeasibilitySettings
    rotor_selection: RotorSelection
    sizing: SizingSettings
    blade: Blade
    ground_effect: GroundEffect
    disturbance: Disturbance
    sensors: Sensors
    simulation: Simulation
    ukf: UKFSettings
    akf: AKFSettings
    wrench_observer: WrenchObserverSettings
    ukf_tuning: UKFTuning
    attitude_mpc: AttitudeMPCSettings
    position_mpc: PositionMPCSettings
    reference: ReferenceSettings
    pose_mpc: PoseMPCSettings
    loop: LoopSettings
    allocator: AllocatorSettings
    fault_detection: FaultDetection

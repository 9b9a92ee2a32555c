"""Settings of the estimators: UKF, AKF and the UKF grid search (§5)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field
from pydantic.dataclasses import dataclass

from octospar.params._types import STRICT, Pos


@dataclass(frozen=True, config=STRICT)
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


@dataclass(frozen=True, config=STRICT)
class AKFSettings:
    """Augmented Kalman filter on [z', z, F_ext,z] (§5.4, Eq. 5.41-5.44, Table 5.3)."""

    M: Annotated[tuple[Pos, Pos, Pos], Field(description="process covariance diagonal (Table 5.3)")] = (1.3, 2.0, 1.0)
    N: Annotated[tuple[Pos, Pos], Field(description="measurement covariance diagonal for (z', z)")] = (4e-4, 1e-3)
    variant: Annotated[
        Literal["thesis", "full"],
        Field(description="thesis: only the body-z rotor force, rotated (Eq. 5.35); full: the whole rotated force"),
    ] = "thesis"
    P0: Annotated[float, Field(gt=0, description="initial error variance of every state")] = 1.0


@dataclass(frozen=True, config=STRICT)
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


@dataclass(frozen=True, config=STRICT)
class WrenchObserverSettings:
    """The full-axis disturbance observer (``loop.disturbance_estimator: wrench``), per-sample variances."""

    q_velocity: Annotated[float, Field(gt=0, description="process variance of v [m^2/s^2]")] = 1e-6
    q_force: Annotated[float, Field(gt=0, description="random-walk variance of F_ext [N^2]")] = 1e-2
    r_velocity: Annotated[float, Field(gt=0, description="measured v variance [m^2/s^2] (Table 3.5)")] = 1e-3
    q_rate: Annotated[float, Field(gt=0, description="process variance of w [rad^2/s^2]")] = 1e-6
    q_torque: Annotated[float, Field(gt=0, description="random-walk variance of tau_ext [N^2 m^2]")] = 1e-5
    r_rate: Annotated[float, Field(gt=0, description="measured w variance [rad^2/s^2] (Table 3.5)")] = 4e-4
    p0_force: Annotated[float, Field(gt=0, description="initial variance of F_ext [N^2]")] = 0.1
    p0_torque: Annotated[float, Field(gt=0, description="initial variance of tau_ext [N^2 m^2]")] = 1e-4

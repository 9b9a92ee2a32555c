"""Injected faults (what the plant suffers) and the fault detector's settings (what the loop believes)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field
from pydantic.dataclasses import dataclass

from octospar.params._types import STRICT


@dataclass(frozen=True, config=STRICT)
class Faults:
    """One rotor fault injected into the plant; the estimators and controllers are not told.

    ``failure``: the rotor's command drops to zero (its force decays with the rotor's lag);
    ``loss``: it realises only ``effectiveness`` of every command (loss of effectiveness, K_F eta);
    ``stuck``: it keeps the command it had at ``time_s``.
    """

    rotor: Annotated[int | None, Field(ge=1, le=64, description="the faulty rotor, 1-based (null: no fault)")] = None
    kind: Annotated[Literal["failure", "loss", "stuck"], Field(description="what happens to it")] = "failure"
    time_s: Annotated[float, Field(ge=0, le=3600, description="when it happens [s]")] = 5.0
    effectiveness: Annotated[
        float, Field(ge=0, le=1, description="kind loss: share of the command the rotor realises [-]")
    ] = 0.5


@dataclass(frozen=True, config=STRICT)
class FaultDetection:
    """Detection of a failed or degraded rotor from the IMU, and re-allocation.

    Every sample, the body wrench the IMU shows is compared with the wrench the rotor commands give
    (through the rotors' lag and dead time); the residual, whitened by its own running spread and
    averaged over ``window_s``, is matched with each rotor's signature -V_i f_i (the wrench rotor i
    takes away if it stops giving its force f_i). A rotor is declared faulty when the residual
    exceeds ``threshold`` standard deviations and that rotor's signature explains it best, by at
    least ``min_explained``, for ``persistence_s``. With ``reconfigure`` the controller then plans
    without it; off, the observer goes on compensating the lost force as an external wrench and the
    vehicle drifts (docs/faults.md has both measured). Needs ``loop.disturbance_estimator: wrench``.
    """

    enabled: Annotated[bool, Field(description="detect rotor faults (a fault_detected event and metrics)")] = True
    reconfigure: Annotated[
        bool,
        Field(description="fly on without the detected rotor (off: the observer keeps compensating its loss)"),
    ] = True
    threshold: Annotated[
        float, Field(gt=0, le=1000, description="norm of the whitened residual that starts a detection [sigma]")
    ] = 8.0
    min_explained: Annotated[
        float, Field(gt=0, le=1, description="share of the residual the rotor's signature must explain [-]")
    ] = 0.8
    separation: Annotated[
        float,
        Field(
            ge=0, le=100, description="how much better the rotor's signature must explain it than any other's [sigma]"
        ),
    ] = 3.0
    persistence_s: Annotated[float, Field(ge=0, le=5, description="how long the match must hold [s]")] = 0.01
    window_s: Annotated[
        float, Field(gt=0, le=1, description="the whitened residual is averaged over this long [s]")
    ] = 0.02
    baseline_s: Annotated[
        float, Field(gt=0, le=3600, description="time constant of the residual's baseline and spread [s]")
    ] = 2.0
    arm_after_s: Annotated[
        float, Field(ge=0, le=3600, description="watch from this time on: the baseline and spread settle first [s]")
    ] = 1.0

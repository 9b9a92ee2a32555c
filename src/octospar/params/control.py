"""Settings of the controllers: attitude and position NMPC and the closed loop (§6-7)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator
from pydantic.dataclasses import dataclass

from octospar.params._types import STRICT, NonNeg, Pos


def _check_horizons(obj):
    if obj.Nc > obj.Np:
        raise ValueError(f"Nc = {obj.Nc} must not exceed Np = {obj.Np}")
    return obj


@dataclass(frozen=True, config=STRICT)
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
    use_disturbance_estimate: Annotated[
        bool, Field(description="hold the observer's external torque over the horizon (zero from the AKF)")
    ] = True

    @model_validator(mode="after")
    def _horizons(self):
        return _check_horizons(self)


@dataclass(frozen=True, config=STRICT)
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
    use_disturbance_estimate: Annotated[
        bool, Field(description="hold the observer's external force over the horizon (Eq. 6.16)")
    ] = True
    rotor_model_time_unit: Annotated[
        Literal["s", "ms"],
        Field(description="T of the predicted rotor model (Eq. 6.12): s, or ms as App. G.2 flew it (no lag, E28)"),
    ] = "s"
    hold: Annotated[
        Literal["body", "world"],
        Field(description="between updates hold the body force (thesis) or the inertial force (turned with q)"),
    ] = "body"
    integrator: Annotated[
        Literal["euler", "zoh"],
        Field(description="prediction: forward Euler (Eq. 6.13) or exact for held inputs (p += T v + T^2 a / 2)"),
    ] = "euler"
    input_penalty: Annotated[
        Literal["absolute", "feedforward"],
        Field(description="R on u (App. G.2) or on u minus the force that flies the reference (hover + m a + drag)"),
    ] = "absolute"
    max_iter: Annotated[int, Field(ge=1, le=100, description="Gauss-Newton SQP iterations per solve")] = 4

    @model_validator(mode="after")
    def _horizons(self):
        return _check_horizons(self)


@dataclass(frozen=True, config=STRICT)
class LoopSettings:
    """Which blocks the closed loop uses (Figs. 3.19, 4.2)."""

    state_estimator: Annotated[Literal["ukf", "none"], Field(description="none: raw measurements")] = "ukf"
    disturbance_estimator: Annotated[
        Literal["akf", "wrench", "none"],
        Field(description="akf: F_ext,z (§5.4); wrench: force and torque in every axis; none: zero"),
    ] = "akf"
    torque_share: Annotated[
        float, Field(gt=0, lt=1, description="share of the rotors' spare force given to torques (E15)")
    ] = 0.5
    controller: Annotated[
        Literal["cascade", "pose"],
        Field(description="cascade: attitude + position NMPC (§6); pose: one NMPC on the rotor forces (pose_mpc)"),
    ] = "cascade"
    allocator: Annotated[
        Literal["pinv", "constrained"],
        Field(description="pinv: pseudo-inverse, clipped (§4.4); constrained: QP keeping rotor signs (allocator)"),
    ] = "pinv"
    bounds: Annotated[
        Literal["e15", "attainable"],
        Field(description="MPC input boxes: e15 (uniform, pinv corners) or the attainable set of `allocator`"),
    ] = "e15"
    computation_delay_s: Annotated[
        float, Field(ge=0, le=1, description="modelled solve time: a command acts this long after its inputs [s]")
    ] = 0.0
    dropout_mode: Annotated[
        Literal["predict", "hold"],
        Field(
            description="while no sensor delivers: predict (the believed model on the loop's own commands, the "
            "ramp waits) or hold (the estimators go on with the last measured v and w, the ramp goes on)"
        ),
    ] = "predict"
    dropout_stop_s: Annotated[
        float,
        Field(
            ge=0,
            le=60,
            description="predict: the ramp slows to a stop over this long, and after the drop-out "
            "speeds up again as long (0: at once; a stop at once took the authority the walls' motion needed) [s]",
        ),
    ] = 1.0


@dataclass(frozen=True, config=STRICT)
class ReferenceSettings:
    """The flight reference (§7.4, App. G.2): hold the start, then a y ramp with x, z on the blade."""

    start_time_s: Annotated[
        float, Field(ge=0, le=3600, description="the ramp and the x/z tracking start here [s] (App. G.2: 1 s)")
    ] = 1.0
    follow: Annotated[
        Literal["deflection", "centre_line"],
        Field(description="deflection: about the first section (as the thesis flies); centre_line: the geometry's own"),
    ] = "deflection"
    velocity: Annotated[
        Literal["zero", "trajectory"], Field(description="velocity reference: zero (App. G.2) or the trajectory's own")
    ] = "zero"


@dataclass(frozen=True, config=STRICT)
class AllocatorSettings:
    """The constrained allocator and the attainable input set (``loop.allocator: constrained``)."""

    min_force_N: Annotated[float, Field(ge=0, le=10, description="keep every rotor this far from zero [N]")] = 0.3
    allow_reversal: Annotated[bool, Field(description="let rotors change sign (bounds +-K_F)")] = False
    priority_weights: Annotated[
        tuple[Pos, Pos, Pos, Pos, Pos, Pos],
        Field(description="weights of F_x, F_y, F_z, tau_x, tau_y, tau_z when the wrench is not attainable"),
    ] = (10.0, 1.0, 100.0, 1e5, 1e5, 1e5)
    rho: Annotated[float, Field(gt=0, le=1e9, description="weight of the wrench error against moving the forces")] = 1e3
    attainable_tol: Annotated[float, Field(gt=0, le=1, description="relative wrench error counted as unattainable")] = (
        1e-6
    )
    torque_reserve_Nm: Annotated[
        tuple[Pos, Pos, Pos], Field(description="torques still attainable at every bound of the force box [N m]")
    ] = (0.04, 0.1, 0.06)
    attitude_torque_Nm: Annotated[
        tuple[Pos, Pos, Pos],
        Field(description="the attitude MPC's torque box [N m]; beyond the reserve the allocator holds torques first"),
    ] = (0.17, 0.17, 0.17)
    box_margin: Annotated[
        float, Field(gt=0, le=1, description="share of each force axis's attainable range given to the MPC")
    ] = 1.0


@dataclass(frozen=True, config=STRICT)
class PoseMPCSettings:
    """Full-pose NMPC on the rotor forces (``loop.controller: pose``)."""

    sample_time_s: Annotated[float, Field(gt=0, le=1, description="prediction step and solve period [s] (100 Hz)")] = (
        0.01
    )
    Np: Annotated[int, Field(ge=1, le=200, description="prediction horizon [samples] (0.4 s)")] = 40
    Nc: Annotated[int, Field(ge=1, le=200, description="control moves (the last held to the horizon's end)")] = 40
    move_steps: Annotated[int, Field(ge=1, le=50, description="prediction steps each move is held")] = 1
    solver: Annotated[
        Literal["riccati", "condensed"],
        Field(
            description="riccati: all Np moves free, a structured Riccati RTI in C; condensed: blocked moves, "
            "single-shooting Gauss-Newton SQP"
        ),  # fmt: skip
    ] = "riccati"
    # the weights for the 40 free moves (2026-12-17): a Bayesian study of reach in the spar (worst case x10 and
    # x30, tuning seeds 0-2) raised the walled axes' weights and R_d to the edge of its space; these round values
    # keep the stabilisation targets in the tube too (Q_p_unwalled 1e2 let x drift 0.4 m there)
    Q_p: Annotated[tuple[NonNeg, NonNeg, NonNeg], Field(description="weights on the x, y, z position errors")] = (
        1e6, 1e4, 1e6)  # fmt: skip
    Q_p_unwalled: Annotated[
        NonNeg | None,
        Field(description="weight on the x error where x has no walls (the thesis's tube); null: Q_p's"),
    ] = 1e3
    Q_v: Annotated[float, Field(ge=0, description="weight on each velocity error")] = 1e2
    Q_q: Annotated[
        float,
        Field(
            ge=0, description="weight on each vector-part quaternion error (1e5 lost ~30 % of inertia-mismatch draws)"
        ),
    ] = 3e4
    Q_w: Annotated[float, Field(ge=0, description="weight on each body rate")] = 10.0
    R: Annotated[float, Field(ge=0, description="weight on each rotor force's deviation from feed-forward")] = 1.0
    R_d: Annotated[float, Field(ge=0, description="weight on each rotor force change")] = 300.0
    max_iter: Annotated[int, Field(ge=1, le=100, description="Gauss-Newton SQP iterations per solve (1: RTI)")] = 1
    # the after-fault weights were chosen for the 40 free moves on tuning seeds 0-5 (stabilisation x10 in the
    # tube, rotors 1, 2, 7, 8 lost at 5 s: worst peak error 0.116 m; Q_p's 1e6 after the loss gave 0.19 m)
    Q_p_after_fault: Annotated[
        tuple[NonNeg, NonNeg, NonNeg] | None,
        Field(description="Q_p once a rotor is lost (x held in the tube too); null: Q_p's"),
    ] = (1e5, 1e4, 1e5)
    Q_v_after_fault: Annotated[
        float, Field(ge=0, description="Q_v once a rotor is lost: damps the drift while the vehicle tilts")
    ] = 3e3
    Q_q_after_fault: Annotated[
        float, Field(ge=0, description="Q_q once a rotor is lost: the vehicle must tilt to hover without it")
    ] = 100.0
    R_after_fault: Annotated[
        float, Field(ge=0, description="R once a rotor is lost (its feed-forward then asks for reversals)")
    ] = 0.1
    R_d_after_fault: Annotated[
        float, Field(ge=0, description="R_d once a rotor is lost (with every move free, R_d's own value holds best)")
    ] = 10.0

    @model_validator(mode="after")
    def _horizons(self):
        if (self.Nc - 1) * self.move_steps >= self.Np:
            raise ValueError(f"Nc = {self.Nc} moves of move_steps = {self.move_steps} do not fit in Np = {self.Np}")
        if self.solver == "riccati" and (self.Nc != self.Np or self.move_steps != 1):
            raise ValueError(f"solver riccati plans all Np = {self.Np} moves free: set Nc = {self.Np} and "
                             "move_steps = 1, or solver: condensed for blocked moves")  # fmt: skip
        return self

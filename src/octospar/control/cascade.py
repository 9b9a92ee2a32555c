"""The thesis's cascade (Figs. 3.19, 4.2): attitude NMPC every T_s,att, position NMPC every T_s,pos.

Called every loop tick; between its own updates each MPC's output is held (ZOH). The output is
the body wrench [F_b, tau_b], which the loop allocates to the rotors.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from octospar.control.allocation import InputBounds, derive_bounds
from octospar.control.attitude import AttitudeMPC
from octospar.control.position import PositionMPC
from octospar.model.blocks import Estimate, Trajectory
from octospar.model.vehicle import VehicleModel
from octospar.params import Config


def loop_tick(config: Config) -> float:
    """The tick that all rates divide: gcd of the sensor and both MPC periods [s]."""
    ms = [round(1000 / config.sensors.rate_hz), round(config.attitude_mpc.sample_time_s * 1000),
          round(config.position_mpc.sample_time_s * 1000)]  # fmt: skip
    return math.gcd(*ms) / 1000.0


class CascadeController:
    """Attitude + position NMPC with E15's input boxes.

    Parameters
    ----------
    config
        MPC settings, the believed vehicle and rotor parameters, ``loop.torque_share``.
    vehicle
        The vehicle (CAM and rotor bound) the boxes are derived for.
    tick_s
        The loop tick the controller is called at [s].
    """

    output: Literal["wrench", "rotors"] = "wrench"

    def __init__(self, config: Config, vehicle: VehicleModel, tick_s: float):
        v, r, loop = config.vehicle, config.rotor, config.loop
        self.bounds: InputBounds = derive_bounds(vehicle.cam, vehicle.K_F_N, v.hover_force_N, loop.torque_share)
        tb = config.attitude_mpc.torque_bound_Nm or self.bounds.torque_Nm
        self.att = AttitudeMPC(config.attitude_mpc, v, r, tb, compiled=config.simulation.compiled)
        self.pos = PositionMPC(config.position_mpc, v, r, self.bounds.hover_force_N, self.bounds.force_dev_N,
                               compiled=config.simulation.compiled)  # fmt: skip
        self.every_att = round(config.attitude_mpc.sample_time_s / tick_s)
        self.every_pos = round(config.position_mpc.sample_time_s / tick_s)
        self.Np, self.Ts_pos = config.position_mpc.Np, config.position_mpc.sample_time_s
        self.torque = np.zeros(3)
        self.force = self.bounds.hover_force_N.copy()
        self.wrench = np.concatenate([self.force, self.torque])
        self.tick_s = tick_s

    def due(self, tick: int) -> bool:
        """Whether either MPC solves at loop tick ``tick`` (t = tick * tick_s)."""
        return tick % self.every_att == 0 or tick % self.every_pos == 0

    def step(self, t: float, estimate: Estimate, trajectory: Trajectory) -> np.ndarray:
        """The body wrench for this tick (the same array as before when neither MPC ran)."""
        tick = round(t / self.tick_s)
        ran = False
        if tick % self.every_att == 0:
            self.torque, _ = self.att.step(estimate.w, estimate.q)
            ran = True
        if tick % self.every_pos == 0:
            ref = trajectory.preview(t, self.Np, self.Ts_pos)
            self.force, _ = self.pos.step(estimate.v, estimate.p, estimate.q, estimate.wrench_ext[2], ref)
            ran = True
        if ran:
            self.wrench = np.concatenate([self.force, self.torque])
        return self.wrench

    def summary(self) -> dict[str, Any]:
        """Solve statistics of both MPCs and the bounds they planned in."""
        return {"mpc_att": self.att.horizon.stats.summary(), "mpc_pos": self.pos.horizon.stats.summary(),
                "torque_bound_Nm": self.att.torque_bound_Nm, "force_bound_dev_N": self.bounds.force_dev_N}  # fmt: skip

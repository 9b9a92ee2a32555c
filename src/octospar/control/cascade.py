"""The thesis's cascade (Figs. 3.19, 4.2): attitude NMPC every T_s,att, position NMPC every T_s,pos.

Called every loop tick; between its own updates each MPC's output is held (ZOH). The output is
the body wrench [F_b, tau_b], which the loop allocates to the rotors.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from octospar.control.allocation import InputBounds, derive_bounds
from octospar.control.attitude import AttitudeMPC
from octospar.control.constrained import attainable_bounds
from octospar.control.position import PositionMPC
from octospar.errors import InputError
from octospar.model.blocks import Estimate, Trajectory
from octospar.model.quaternion import rotation_np
from octospar.model.vehicle import VehicleModel
from octospar.params import Belief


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

    def __init__(self, config: Belief, vehicle: VehicleModel, tick_s: float):
        v, r = config.vehicle, config.rotor
        self.config, self.vehicle = config, vehicle
        self.bounds = self._bounds(vehicle)
        tb = config.attitude_mpc.torque_bound_Nm or self.bounds.torque_per_axis_Nm
        self.att = AttitudeMPC(config.attitude_mpc, v, r, tb, compiled=config.simulation.compiled)
        self.pos = PositionMPC(config.position_mpc, v, r, self.bounds.hover_force_N, self.bounds.force_dev_N,
                               compiled=config.simulation.compiled)  # fmt: skip
        self.every_att = round(config.attitude_mpc.sample_time_s / tick_s)
        self.every_pos = round(config.position_mpc.sample_time_s / tick_s)
        self.Np, self.Ts_pos = config.position_mpc.Np, config.position_mpc.sample_time_s
        self.torque = np.zeros(3)
        self.force = self.bounds.hover_force_N.copy()
        self.feedforward = config.position_mpc.input_penalty == "feedforward"
        self.hold_world = config.position_mpc.hold == "world"
        self.force_world = self.force.copy()
        #: (t, kind, details) of every failed solve (the loop turns them into events; the plan falls back)
        self.incidents: list[tuple[float, str, dict]] = []
        self._q_used: np.ndarray | None = None
        self.lead_s = 2 * r.damping / r.natural_frequency_rad_s + r.dead_time_s  # rotor lag + dead time

        self.command = np.concatenate([self.force, self.torque])
        self.tick_s = tick_s

    def _bounds(self, vehicle: VehicleModel) -> InputBounds:
        cfg = self.config
        if cfg.loop.bounds == "attainable":
            return attainable_bounds(vehicle, cfg.vehicle.hover_force_N, cfg.allocator)
        return derive_bounds(vehicle.cam, vehicle.K_F_N, cfg.vehicle.hover_force_N, cfg.loop.torque_share)

    def disable_rotor(self, index: int, remaining_N: float = 0.0) -> None:
        """Plan in the boxes of the CAM without rotor ``index`` (0-based) from now on, where the
        remaining rotors have boxes of that kind (else the boxes stay as they were)."""
        try:
            self.bounds = self._bounds(self.vehicle.without_rotor(index))
        except InputError:  # e.g. no torque reserve left around hover: keep planning in the old boxes
            return
        if not self.config.attitude_mpc.torque_bound_Nm:
            tb = self.bounds.torque_per_axis_Nm
            self.att.horizon.set_bounds(-tb, tb)
        lo, hi = self.bounds.force_box_N()
        self.pos.horizon.set_bounds(lo, hi)

    def due(self, tick: int) -> bool:
        """Whether the command can change at loop tick ``tick`` (t = tick * tick_s)."""
        return tick % self.every_att == 0 or tick % self.every_pos == 0

    def _feedforward(self, ts: np.ndarray, estimate: Estimate, trajectory: Trajectory) -> np.ndarray:
        """Body forces (len(ts), 3) that fly the reference at ts + the rotors' lag [N]."""
        ahead = ts + self.lead_s
        return self.pos.feedforward(estimate.q, estimate.wrench_ext[:3], trajectory.velocity(ahead),
                                    trajectory.acceleration(ahead))  # fmt: skip

    def step(self, t: float, estimate: Estimate, trajectory: Trajectory) -> np.ndarray:
        """The body wrench for this tick (the same array as before when neither MPC ran)."""
        tick = round(t / self.tick_s)
        ran = False
        if tick % self.every_att == 0:
            tau_ext = estimate.wrench_ext[3:] if self.att.settings.use_disturbance_estimate else None
            torque, info = self.att.step(estimate.w, estimate.q, tau_ext)
            if not info.success:
                self.incidents.append((t, "solver_failure", {"mpc": "attitude", "status": info.status}))
            self.torque = torque
            ran = True
        if tick % self.every_pos == 0:
            ref = trajectory.preview(t, self.Np, self.Ts_pos)
            u_ff = None
            if self.feedforward:  # the force that flies the reference, led by the rotors' lag
                u_ff = self._feedforward(t + self.Ts_pos * np.arange(self.Np), estimate, trajectory)
            self.force, info = self.pos.step(estimate.v, estimate.p, estimate.q, estimate.wrench_ext[:3], ref, u_ff)
            if not info.success:
                self.incidents.append((t, "solver_failure", {"mpc": "position", "status": info.status}))
            self.force_world = rotation_np(estimate.q) @ self.force
            ran = True
        elif self.hold_world and estimate.q is not self._q_used:
            # hold the planned force in the inertial frame: turn it with every new attitude estimate, so
            # an attitude error between position updates does not push the vehicle sideways
            self.force = self.force_world @ rotation_np(estimate.q)
            ran = True
        self._q_used = estimate.q
        if ran:
            self.command = np.concatenate([self.force, self.torque])
        return self.command

    def summary(self) -> dict[str, Any]:
        """Solve statistics of both MPCs and the bounds they planned in."""
        return {"mpc_att": self.att.horizon.stats.summary(), "mpc_pos": self.pos.horizon.stats.summary(),
                "torque_bound_Nm": self.att.torque_bound_Nm,
                "force_bound_dev_N": np.ravel(self.bounds.force_dev_N).tolist()}  # fmt: skip

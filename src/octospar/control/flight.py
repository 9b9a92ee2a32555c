"""The multi-rate flight controller of Figs. 3.19 and 4.2.

Every control tick (5 ms for the thesis's 10/15/120 ms rates) it takes the newest measurement,
if one arrived: the UKF estimates [p, q], the AKF F_ext,z; the attitude MPC runs every
T_s,att, the position MPC every T_s,pos, and between updates their outputs are held (ZOH).
The wrench [F_b, tau_b] is allocated to the rotors. Blocks can be switched off through
``config.loop`` (raw measurements instead of the UKF, no AKF).
"""

from __future__ import annotations

import math

import numpy as np

from octospar.control.allocation import Allocator, derive_bounds
from octospar.control.attitude import AttitudeMPC
from octospar.control.position import PositionMPC
from octospar.control.reference import Reference
from octospar.estimation import AKF, UKF
from octospar.params import Config
from octospar.sensors import Measurement


def control_period(config: Config) -> float:
    """The tick that all rates divide: gcd of the sensor and both MPC periods [s]."""
    ms = [round(1000 / config.sensors.rate_hz), round(config.attitude_mpc.sample_time_s * 1000),
          round(config.position_mpc.sample_time_s * 1000)]  # fmt: skip
    return math.gcd(*ms) / 1000.0


class FlightController:
    """Estimators + two MPCs + allocation, called by :class:`~octospar.sim.simulator.Simulator`.

    Parameters
    ----------
    config
        All settings.
    cam_real
        Real CAM of the vehicle (6, 8).
    reference
        What to fly.
    """

    def __init__(self, config: Config, cam_real: np.ndarray, reference: Reference):
        self.config, self.reference = config, reference
        v, r, loop = config.vehicle, config.rotor, config.loop
        self.bounds = derive_bounds(cam_real, r.K_F_N, v.hover_force_N, loop.torque_share)
        tb = config.attitude_mpc.torque_bound_Nm or self.bounds.torque_Nm
        self.att = AttitudeMPC(config.attitude_mpc, v, r, tb, compiled=loop.compiled)
        self.pos = PositionMPC(config.position_mpc, v, r, self.bounds.hover_force_N, self.bounds.force_dev_N,
                               compiled=loop.compiled)  # fmt: skip
        self.alloc = Allocator(cam_real, r.K_F_N)
        self.cam = cam_real
        self.tick_s = control_period(config)
        self.every_att = round(config.attitude_mpc.sample_time_s / self.tick_s)
        self.every_pos = round(config.position_mpc.sample_time_s / self.tick_s)
        self.sensor_dt = 1.0 / config.sensors.rate_hz
        self.ukf: UKF | None = None
        self.akf: AKF | None = None
        self.torque = np.zeros(3)
        self.force = self.bounds.hover_force_N.copy()
        self.rotors = self.alloc(np.concatenate([self.force, self.torque]))
        self.v = np.zeros(3)
        self.w = np.zeros(3)
        self.p = np.zeros(3)
        self.q = np.array([1.0, 0, 0, 0])
        self.f_ext = 0.0
        self.ticks = 0
        self.events: list[dict] = []
        self.log_t, self.log_est, self.log_f, self.log_u = [], [], [], []

    def _estimate(self, m: Measurement) -> None:
        loop = self.config.loop
        z = np.concatenate([m.p, m.q])
        if loop.state_estimator == "none":
            if m.valid:
                self.p, self.q, self.v, self.w = m.p, m.q / np.linalg.norm(m.q), m.v, m.w
            return
        if self.ukf is None:
            if not m.valid:
                return
            self.ukf = UKF(self.config.ukf, self.config.vehicle, self.sensor_dt,
                           np.concatenate([m.p, m.q / np.linalg.norm(m.q)]), compiled=loop.compiled)  # fmt: skip
            if loop.disturbance_estimator == "akf":
                self.akf = AKF(self.config.akf, self.config.vehicle, self.config.rotor, self.cam, self.sensor_dt,
                               x0=(m.v[2], m.p[2], 0.0), f0=self.rotors, compiled=loop.compiled)  # fmt: skip
            self.v, self.w = m.v, m.w
        else:
            self.ukf.predict(self.v, self.w, self.force)
            if m.valid:
                self.ukf.update(z)
                self.v, self.w = m.v, m.w
            if self.akf is not None:
                self.akf.step(self.ukf.x[3:], self.rotors, self.v[2], self.ukf.x[2], measured=m.valid)
        x = self.ukf.x
        if not np.all(np.isfinite(x)):
            self.events.append({"type": "estimator_nonfinite", "time_s": m.t})
            self.ukf = self.akf = None  # restart from the next valid measurement
            return
        self.p, self.q = x[:3], x[3:]
        self.f_ext = self.akf.force if self.akf is not None and np.isfinite(self.akf.force) else 0.0

    def step(self, t: float, m: Measurement | None) -> np.ndarray:
        """Rotor force commands [N] for this tick."""
        if m is not None:
            self._estimate(m)
            self.log_t.append(t)
            self.log_est.append(np.concatenate([self.p, self.q]))
            self.log_f.append(self.f_ext)
        if self.ticks % self.every_att == 0:
            self.torque, _ = self.att.step(t, self.w, self.q)
        if self.ticks % self.every_pos == 0:
            ref = self.reference.preview(t, self.config.position_mpc.Np, self.config.position_mpc.sample_time_s)
            self.force, _ = self.pos.step(t, self.v, self.p, self.q, self.f_ext, ref)
        self.ticks += 1
        self.rotors = self.alloc(np.concatenate([self.force, self.torque]))
        if m is not None:
            self.log_u.append(np.concatenate([self.force, self.torque]))
        return self.rotors

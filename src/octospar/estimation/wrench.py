"""A disturbance observer in every axis: external force (inertial) and torque (body) (§5.4, §10).

The AKF's idea extended to six axes: two linear Kalman filters whose disturbance states are random
walks and whose known inputs are the rotor commands, passed through the estimators' discrete
rotor model (Eq. 3.8) and the CAM.

* Force: states [v, F_ext] (6), v+ = v + T ((Q(q) F_b + F_ext) / m - g e_z - C_d v / m), measured v.
* Torque: states [w, tau_ext] (6), w+ = w + T J^-1 (tau_b + tau_ext - w x J w), measured w.

q is the state estimator's; with the measured v and w both filters are linear in their states.
"""

from __future__ import annotations

import numpy as np

from octospar.estimation.symbolic import wrench_step_function
from octospar.model.blocks import Estimate, Measurement
from octospar.model.codegen import FastFunction
from octospar.model.quaternion import rotation_np
from octospar.model.rotors import second_order_coefficients
from octospar.model.vehicle import VehicleModel
from octospar.params import Rotor, Vehicle, WrenchObserverSettings


class _KF:
    """x = [s (3), d (3)]: s+ = s + T (a(s) + B d), d+ = d; measured s."""

    def __init__(self, gain: np.ndarray, q_s: float, q_d: float, r: float, p0: float):
        self.x = np.zeros(6)
        self.P = np.diag([r] * 3 + [p0] * 3)
        self.gain = np.asarray(gain, dtype=float)  # d enters s' as gain * d (per axis)
        self.Q = np.diag([q_s] * 3 + [q_d] * 3)
        self.R = np.eye(3) * r

    def step(self, T: float, rate: np.ndarray, measured: np.ndarray | None, jac_s: np.ndarray) -> None:
        A = np.eye(6)
        A[:3, :3] += T * jac_s
        A[:3, 3:] = T * np.diag(self.gain)
        s, d = self.x[:3], self.x[3:]
        self.x = np.concatenate((s + T * (rate + self.gain * d), d))
        self.P = A @ self.P @ A.T + self.Q
        if measured is None:
            return
        S = self.P[:3, :3] + self.R
        K = np.linalg.solve(S, self.P[:3, :]).T
        self.x = self.x + K @ (measured - self.x[:3])
        self.P = self.P - K @ self.P[:3, :]
        self.P = 0.5 * (self.P + self.P.T)


class WrenchObserver:
    """:class:`~octospar.model.blocks.DisturbanceObserver` for the whole external wrench.

    Parameters
    ----------
    settings
        Process and measurement variances.
    vehicle, rotor
        Mass, gravity, drag, inertia; the discrete rotor model.
    model
        The vehicle (CAM).
    dt
        Sensor period [s].
    """

    def __init__(self, settings: WrenchObserverSettings, vehicle: Vehicle, rotor: Rotor, model: VehicleModel,
                 dt: float, *, compiled: bool = True):  # fmt: skip
        self.s, self.v, self.dt, self.V = settings, vehicle, dt, model.cam
        c = second_order_coefficients(rotor, dt)
        self.b0, self.a1, self.a2 = c.b0, c.a1, c.a2
        self.J = np.asarray(vehicle.inertia_kg_m2, dtype=float)
        s = settings
        self._p = np.r_[vehicle.mass_kg, vehicle.gravity_m_s2, vehicle.drag_N_s_m, dt, c.b0, c.a1, c.a2, self.J,
                        s.q_velocity, s.q_force, s.r_velocity, s.q_rate, s.q_torque, s.r_rate]  # fmt: skip
        self._fast = FastFunction(wrench_step_function(model.n_rotors), kind="estimation") if compiled else None
        if self._fast is not None:  # the constant inputs stay in their buffers: the calls pass None for them
            self._fast.inputs[8][...], self._fast.inputs[12][...] = self.V, self._p
        self.reset()

    def reset(self) -> None:
        """Forget everything: start again at the next call."""
        self.force: _KF | None = None
        self.torque: _KF | None = None
        self.f1: np.ndarray | None = None
        self.f2: np.ndarray | None = None

    def rotor_lost(self, index: int, remaining_N: float) -> None:
        """Rotor ``index`` now gives ``remaining_N`` [N] and decays under its zero commands: the rotor model
        starts from there. The filters go on; the share of the loss they carried before fades as a
        random walk (restarting them instead cost a start-up transient of up to 1.5 N)."""
        if self.f1 is not None and self.f2 is not None:
            self.f1, self.f2 = self.f1.copy(), self.f2.copy()
            self.f1[index] = self.f2[index] = remaining_N

    def step(self, estimate: Estimate, m: Measurement, rotor_forces: np.ndarray) -> np.ndarray:
        """External wrench after this sample: [F_ext (inertial), tau_ext (body)] [N, N m]."""
        s, v = self.s, self.v
        vel_meas = m.v if m.position_valid else estimate.v  # without a fix: v dead-reckoned on the accelerometer
        if self.force is None or self.torque is None or self.f1 is None or self.f2 is None:
            self.force = _KF(np.full(3, 1 / v.mass_kg), s.q_velocity, s.q_force, s.r_velocity, s.p0_force)
            self.torque = _KF(1 / self.J, s.q_rate, s.q_torque, s.r_rate, s.p0_torque)
            self.force.x[:3], self.torque.x[:3] = m.v, m.w
            self.f1 = self.f2 = np.asarray(rotor_forces, dtype=float)
            return np.zeros(6)
        if self._fast is not None:  # the same filters as below, in one native call
            fk, tk = self.force, self.torque
            xf, Pf, xt, Pt, f_p = self._fast(fk.x, fk.P, tk.x, tk.P, estimate.q, rotor_forces, self.f1, self.f2,
                                             None, vel_meas, m.w, 1.0 if m.valid else 0.0, None)  # fmt: skip
            fk.x, fk.P, tk.x, tk.P = xf.copy(), Pf.copy(), xt.copy(), Pt.copy()
            self.f2, self.f1 = self.f1, f_p.copy()
            return np.concatenate((fk.x[3:], tk.x[3:]))
        f_p = self.b0 * rotor_forces + self.a1 * self.f1 + self.a2 * self.f2
        self.f2, self.f1 = self.f1, f_p
        wrench = self.V @ f_p
        vel, w = self.force.x[:3], self.torque.x[:3]
        g = np.array([0.0, 0.0, v.gravity_m_s2])
        acc = (rotation_np(estimate.q) @ wrench[:3]) / v.mass_kg - g - v.drag_N_s_m * vel / v.mass_kg
        Jx, Jy, Jz = self.J
        gyro = np.array([(Jz - Jy) * w[1] * w[2], (Jx - Jz) * w[2] * w[0], (Jy - Jx) * w[0] * w[1]])
        w_dot = (wrench[3:] - gyro) / self.J
        jac_w = -np.array([[0.0, w[2], w[1]], [w[2], 0.0, w[0]], [w[1], w[0], 0.0]]) * (
            np.array([Jz - Jy, Jx - Jz, Jy - Jx]) / self.J)[:, None]  # fmt: skip
        self.force.step(self.dt, acc, vel_meas if m.valid else None, -np.eye(3) * v.drag_N_s_m / v.mass_kg)
        self.torque.step(self.dt, w_dot, m.w if m.valid else None, jac_w)
        return np.concatenate((self.force.x[3:], self.torque.x[3:]))

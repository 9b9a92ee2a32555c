"""Attitude NMPC on [w, q] with torque inputs (§6.2, Eq. 6.6-6.11, Table 7.3).

Prediction (Eq. 6.7): forward Euler at T_s of the one model's angular acceleration and
quaternion rate (with the factor 1/2; App. G.1's code leaves it out, E25), the torques passing
the discrete rotor model of Eq. 6.6 (zeta = 1, omega_n = 19 rad/s at T = T_s). Reference
w = 0, q = [1 0 0 0]. Bounds from the rotor saturation (E15).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from octospar.codegen import keyed_name
from octospar.control.mpc import RecedingHorizon, held_inputs, input_change
from octospar.model import angular_acceleration
from octospar.model.quaternion import rate as quaternion_rate
from octospar.model.rotors import second_order_coefficients
from octospar.params import AttitudeMPCSettings, Rotor, Vehicle

#: parameter vector: x0 (7: w, q), torque model history u(k-1), u(k-2) (3 + 3), last applied (3), q_ref (4)
N_PARAM = 7 + 3 + 3 + 3 + 4


def attitude_residual(s: AttitudeMPCSettings, vehicle: Vehicle, rotor: Rotor) -> ca.Function:
    """The OCP residual (U[3 N_c], p[20]) -> r."""
    U, p = ca.SX.sym("U", 3 * s.Nc), ca.SX.sym("p", N_PARAM)
    w, q = p[0:3], p[3:7]
    m1, m2, u_last, q_ref = p[7:10], p[10:13], p[13:16], p[16:20]
    c = second_order_coefficients(rotor, s.sample_time_s)
    sq, sw, sr, sd = (np.sqrt(v) for v in (s.Q_q, s.Q_w, s.R, s.R_d))
    res = []
    for k in range(s.Np):
        u = held_inputs(U, k, 3, s.Nc)
        tau = c.b0 * u + c.a1 * m1 + c.a2 * m2
        m2, m1 = m1, tau
        w, q = (w + s.sample_time_s * angular_acceleration(w, tau, inertia=vehicle.inertia_kg_m2),
                q + s.sample_time_s * quaternion_rate(q, w))  # fmt: skip
        res += [sw * w, sq * (q - q_ref), sr * u, sd * input_change(U, k, 3, s.Nc, u_last, s.du)]
    return ca.Function(keyed_name("attitude_ocp", s, vehicle.inertia_kg_m2, rotor), [U, p], [ca.vertcat(*res)])


class AttitudeMPC:
    """``step(t, w, q) -> (torque, info)`` every T_s,att.

    Parameters
    ----------
    settings, vehicle, rotor
        Tuning (Table 7.3), inertia, discrete rotor model.
    torque_bound_Nm
        |tau_i| bound [N m] (E15).
    """

    def __init__(self, settings: AttitudeMPCSettings, vehicle: Vehicle, rotor: Rotor, torque_bound_Nm: float,
                 *, compiled: bool = True):  # fmt: skip
        self.settings = settings
        b = np.full(3, torque_bound_Nm)
        budget = settings.time_budget_s or settings.sample_time_s
        self.horizon = RecedingHorizon(attitude_residual(settings, vehicle, rotor), 3, settings.Nc, -b, b,
                                       max_iter=settings.max_iter, time_budget_s=budget, compiled=compiled)  # fmt: skip
        self.coef = second_order_coefficients(rotor, settings.sample_time_s)
        self.m1 = np.zeros(3)
        self.m2 = np.zeros(3)
        self.u_last = np.zeros(3)
        self.q_ref = np.array([1.0, 0, 0, 0])

    def parameters(self, w: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The OCP's parameter vector for the current state."""
        q = q if q @ self.q_ref >= 0 else -q  # q and -q: predict from the one nearer the reference
        return np.concatenate([w, q, self.m1, self.m2, self.u_last, self.q_ref])

    def step(self, t: float, w: np.ndarray, q: np.ndarray):
        """Solve and return the torque command [N m] and the solve info."""
        u, info = self.horizon.solve(self.parameters(w, q))
        c = self.coef
        self.m2, self.m1 = self.m1, c.b0 * u + c.a1 * self.m1 + c.a2 * self.m2
        self.u_last = u
        return u, info

"""Attitude NMPC on [w, q] with torque inputs (§6.2, Eq. 6.6-6.11, Table 7.3).

Prediction (Eq. 6.7): forward Euler at T_s of the one model's angular acceleration and
quaternion rate (with the factor 1/2; App. G.1's code leaves it out, E25), the torques passing
the discrete rotor model of Eq. 6.6 (zeta = 1, omega_n = 19 rad/s at T = T_s). Reference
w = 0, q = q_ref. Bounds from the rotor saturation (E15). The weights are runtime parameters.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from octospar.control.mpc import RecedingHorizon, held_inputs, input_change
from octospar.model import angular_acceleration
from octospar.model.layout import VectorLayout
from octospar.model.quaternion import rate as quaternion_rate
from octospar.model.rotors import second_order_coefficients
from octospar.params import AttitudeMPCSettings, Rotor, Vehicle

#: the OCP's parameters: state, torque-model history u(k-1), u(k-2), last applied input, the
#: reference, the external torque estimate (body, held over the horizon) and the square roots of the weights
PARAMETERS = VectorLayout({"w": 3, "q": 4, "m1": 3, "m2": 3, "u_last": 3, "q_ref": 4, "tau_ext": 3,
                           "sqrt_Q_w": 1, "sqrt_Q_q": 1, "sqrt_R": 1, "sqrt_R_d": 1})  # fmt: skip


def prediction_step(w, q, tau, T: float, inertia):
    """One forward-Euler step of Eq. 6.7: (w, q) after T [s] under body torque tau [N m] (symbolic or numeric)."""
    return w + T * angular_acceleration(w, tau, inertia=inertia), q + T * quaternion_rate(q, w)


@lru_cache(maxsize=16)  # a config's flights (seeds, campaign runs) share it: building it takes 25-40 ms
def attitude_residual(s: AttitudeMPCSettings, vehicle: Vehicle, rotor: Rotor) -> ca.Function:
    """The OCP residual (U[3 N_c], p) -> r, ``p`` laid out as :data:`PARAMETERS`."""
    U = ca.SX.sym("U", 3 * s.Nc)
    p, P = PARAMETERS.symbols()
    w, q, m1, m2 = P["w"], P["q"], P["m1"], P["m2"]
    c = second_order_coefficients(rotor, s.sample_time_s)
    res = []
    for k in range(s.Np):
        u = held_inputs(U, k, 3, s.Nc)
        tau = c.b0 * u + c.a1 * m1 + c.a2 * m2
        m2, m1 = m1, tau
        w, q = prediction_step(w, q, tau + P["tau_ext"], s.sample_time_s, vehicle.inertia_kg_m2)
        res += [P["sqrt_Q_w"] * w, P["sqrt_Q_q"] * (q - P["q_ref"]), P["sqrt_R"] * u,
                P["sqrt_R_d"] * input_change(U, k, 3, s.Nc, P["u_last"], s.du)]  # fmt: skip
    return ca.Function("attitude_ocp", [U, p], [ca.vertcat(*res)])


class AttitudeMPC:
    """``step(w, q) -> (torque, info)`` every T_s,att.

    Parameters
    ----------
    settings, vehicle, rotor
        Tuning (Table 7.3), inertia, discrete rotor model.
    torque_bound_Nm
        |tau_i| bound [N m] (E15), a number or one per axis.
    """

    def __init__(self, settings: AttitudeMPCSettings, vehicle: Vehicle, rotor: Rotor, torque_bound_Nm,
                 *, compiled: bool = True):  # fmt: skip
        self.settings = settings
        b = np.broadcast_to(np.asarray(torque_bound_Nm, dtype=float), (3,)).copy()
        self.horizon = RecedingHorizon(attitude_residual(settings, vehicle, rotor), 3, settings.Nc, -b, b,
                                       max_iter=settings.max_iter, compiled=compiled)  # fmt: skip
        self.coef = second_order_coefficients(rotor, settings.sample_time_s)
        self.m1 = np.zeros(3)
        self.m2 = np.zeros(3)
        self.u_last = np.zeros(3)
        self.q_ref = np.array([1.0, 0, 0, 0])
        self._p = PARAMETERS.pack(sqrt_Q_w=np.sqrt(settings.Q_w), sqrt_Q_q=np.sqrt(settings.Q_q),
                                  sqrt_R=np.sqrt(settings.R), sqrt_R_d=np.sqrt(settings.R_d))  # fmt: skip

    @property
    def torque_bound_Nm(self) -> float:
        """The |tau_i| bound in force [N m]."""
        return float(self.horizon.solver.ub[0])

    def parameters(self, w: np.ndarray, q: np.ndarray, tau_ext=None) -> np.ndarray:
        """The OCP's parameter vector for the current state (and external torque [N m], None: zero)."""
        q = q if q @ self.q_ref >= 0 else -q  # q and -q: predict from the one nearer the reference
        return PARAMETERS.pack(self._p.copy(), w=w, q=q, m1=self.m1, m2=self.m2, u_last=self.u_last, q_ref=self.q_ref,
                               tau_ext=0.0 if tau_ext is None else tau_ext)  # fmt: skip

    def step(self, w: np.ndarray, q: np.ndarray, tau_ext=None):
        """Solve and return the torque command [N m] and the solve info."""
        u, info = self.horizon.solve(self.parameters(w, q, tau_ext))
        c = self.coef
        self.m2, self.m1 = self.m1, c.b0 * u + c.a1 * self.m1 + c.a2 * self.m2
        self.u_last = u
        return u, info

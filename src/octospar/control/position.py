"""Position NMPC on [p', p] with body-force inputs (§6.3, Eq. 6.12-6.16, Table 7.6).

Prediction (Eq. 6.13-6.14): forward Euler at T_s,pos of the one model's translational
acceleration, with the attitude q held at its estimate, the AKF's F_ext,z held constant over
the horizon (Eq. 6.16), and the body forces passing the discrete rotor model (Eq. 6.12). The
reference is previewed over the horizon (Assumption 24): positions from the trajectory, the
velocity reference zero as in App. G.2. E9: with ``weights_as_flown`` the weights are those
App. G.6.3 flew, Q_pos on the velocities and Q_vel on the positions. Unlike App. G.2, whose
prediction keeps the rotor-model history fixed over the horizon, the history is propagated.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from octospar.codegen import keyed_name
from octospar.control.mpc import RecedingHorizon, held_inputs, input_change
from octospar.model import translational_acceleration
from octospar.model.rotors import second_order_coefficients
from octospar.params import PositionMPCSettings, Rotor, Vehicle


def n_params(s: PositionMPCSettings) -> int:
    """x0 (6), q (4), F_ext,z (1), rotor history (3 + 3), last applied (3), reference (6 N_p)."""
    return 6 + 4 + 1 + 3 + 3 + 3 + 6 * s.Np


def state_weights(s: PositionMPCSettings) -> np.ndarray:
    """Diagonal of Q on [p', p] (E9)."""
    vel, pos = (s.Q_pos, s.Q_vel) if s.weights_as_flown else (s.Q_vel, s.Q_pos)
    return np.array([*vel, *pos])


def position_residual(s: PositionMPCSettings, vehicle: Vehicle, rotor: Rotor) -> ca.Function:
    """The OCP residual (U[3 N_c], p) -> r."""
    U, p = ca.SX.sym("U", 3 * s.Nc), ca.SX.sym("p", n_params(s))
    v, pos, q, fz = p[0:3], p[3:6], p[6:10], p[10]
    m1, m2, u_last, ref = p[11:14], p[14:17], p[17:20], p[20:]
    c = second_order_coefficients(rotor, s.sample_time_s)
    sq = np.sqrt(state_weights(s))
    sr, sd = np.sqrt(s.R), np.sqrt(s.R_d)
    extra = ca.vertcat(0, 0, fz)
    res = []
    for k in range(s.Np):
        u = held_inputs(U, k, 3, s.Nc)
        F = c.b0 * u + c.a1 * m1 + c.a2 * m2
        m2, m1 = m1, F
        acc = translational_acceleration(q, v, F, mass=vehicle.mass_kg, drag=vehicle.drag_N_s_m,
                                         gravity=vehicle.gravity_m_s2, force_world_extra=extra)  # fmt: skip
        v, pos = v + s.sample_time_s * acc, pos + s.sample_time_s * v
        res += [sq * (ca.vertcat(v, pos) - ref[6 * k : 6 * k + 6]), sr * u,
                sd * input_change(U, k, 3, s.Nc, u_last, s.du)]  # fmt: skip
    return ca.Function(keyed_name("position_ocp", s, vehicle, rotor), [U, p], [ca.vertcat(*res)])


class PositionMPC:
    """``step(t, v, p, q, f_ext_z, reference) -> (body force, info)`` every T_s,pos.

    Parameters
    ----------
    settings, vehicle, rotor
        Tuning (Table 7.6), mass/drag/gravity, discrete rotor model.
    hover_force_N, force_dev_N
        Body force bounds: hover +- deviation per axis [N] (E15).
    """

    def __init__(self, settings: PositionMPCSettings, vehicle: Vehicle, rotor: Rotor, hover_force_N: np.ndarray,
                 force_dev_N: float, *, compiled: bool = True):  # fmt: skip
        self.settings = settings
        lb, ub = hover_force_N - force_dev_N, hover_force_N + force_dev_N
        budget = settings.time_budget_s or settings.sample_time_s
        self.horizon = RecedingHorizon(position_residual(settings, vehicle, rotor), 3, settings.Nc, lb, ub,
                                       max_iter=settings.max_iter, time_budget_s=budget, compiled=compiled)  # fmt: skip
        self.horizon.plan = np.tile(hover_force_N, settings.Nc)
        self.coef = second_order_coefficients(rotor, settings.sample_time_s)
        self.m1 = hover_force_N.copy()
        self.m2 = hover_force_N.copy()
        self.u_last = hover_force_N.copy()

    def step(self, t: float, v, p, q, f_ext_z: float, reference: np.ndarray):
        """Solve; ``reference`` is (N_p, 6) of [p'_ref, p_ref] at t + k T_s, k = 1..N_p."""
        if not self.settings.use_disturbance_estimate:
            f_ext_z = 0.0
        par = np.concatenate([v, p, q, [f_ext_z], self.m1, self.m2, self.u_last, np.ravel(reference)])
        u, info = self.horizon.solve(par)
        c = self.coef
        self.m2, self.m1 = self.m1, c.b0 * u + c.a1 * self.m1 + c.a2 * self.m2
        self.u_last = u
        return u, info

"""Position NMPC on [p', p] with body-force inputs (§6.3, Eq. 6.12-6.16, Table 7.6).

Prediction (Eq. 6.13-6.14): forward Euler at T_s,pos of the one model's translational
acceleration, with the attitude q held at its estimate, the estimated external force held
constant over the horizon (Eq. 6.16), and the body forces passing the discrete rotor model
(Eq. 6.12). The reference is previewed over the horizon (Assumption 24). E9: with
``weights_as_flown`` the weights are those App. G.6.3 flew, Q_pos on the velocities and Q_vel
on the positions. Unlike App. G.2, whose prediction keeps the rotor-model history fixed over
the horizon, the history is propagated. The weights are runtime parameters.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from octospar.control.mpc import RecedingHorizon, held_inputs, input_change
from octospar.model import force_to_fly, translational_acceleration
from octospar.model.layout import VectorLayout
from octospar.model.quaternion import rotation_np
from octospar.model.rotors import second_order_coefficients
from octospar.params import PositionMPCSettings, Rotor, Vehicle


def parameter_layout(s: PositionMPCSettings) -> VectorLayout:
    """State, attitude, external force (inertial), rotor history, last input, reference (N_p x 6), the
    inputs' feed-forward (N_p x 3; zero: the thesis's absolute penalty R u^2), sqrt weights."""
    return VectorLayout({"v": 3, "p": 3, "q": 4, "f_ext": 3, "m1": 3, "m2": 3, "u_last": 3, "ref": 6 * s.Np,
                         "u_ff": 3 * s.Np, "sqrt_Q": 6, "sqrt_R": 3, "sqrt_R_d": 3})  # fmt: skip


def state_weights(s: PositionMPCSettings) -> np.ndarray:
    """Diagonal of Q on [p', p] (E9)."""
    vel, pos = (s.Q_pos, s.Q_vel) if s.weights_as_flown else (s.Q_vel, s.Q_pos)
    return np.array([*vel, *pos])


@lru_cache(maxsize=16)  # a config's flights (seeds, campaign runs) share it: building it takes 25-40 ms
def position_residual(s: PositionMPCSettings, vehicle: Vehicle, rotor: Rotor) -> ca.Function:
    """The OCP residual (U[3 N_c], p) -> r, ``p`` laid out as :func:`parameter_layout`."""
    U = ca.SX.sym("U", 3 * s.Nc)
    p, P = parameter_layout(s).symbols()
    v, pos, q, ref, m1, m2 = P["v"], P["p"], P["q"], P["ref"], P["m1"], P["m2"]
    # App. G.2 (E28) builds the predicted rotor response with T in milliseconds: b0 ~ 0.999, no lag
    c = second_order_coefficients(rotor, s.sample_time_s * (1000.0 if s.rotor_model_time_unit == "ms" else 1.0))
    extra = P["f_ext"]
    res = []
    for k in range(s.Np):
        u = held_inputs(U, k, 3, s.Nc)
        F = c.b0 * u + c.a1 * m1 + c.a2 * m2
        m2, m1 = m1, F
        acc = translational_acceleration(q, v, F, mass=vehicle.mass_kg, drag=vehicle.drag_N_s_m,
                                         gravity=vehicle.gravity_m_s2, force_world_extra=extra)  # fmt: skip
        T = s.sample_time_s
        if s.integrator == "euler":  # Eq. 6.13: the position moves with the old velocity
            v, pos = v + T * acc, pos + T * v
        else:  # exact for a force held over the step (ZOH): no artificial step of delay
            v, pos = v + T * acc, pos + T * v + 0.5 * T * T * acc
        res += [P["sqrt_Q"] * (ca.vertcat(v, pos) - ref[6 * k : 6 * k + 6]), P["sqrt_R"] * (u - P["u_ff"][3 * k : 3 * k + 3]),
                P["sqrt_R_d"] * input_change(U, k, 3, s.Nc, P["u_last"], s.du)]  # fmt: skip
    return ca.Function("position_ocp", [U, p], [ca.vertcat(*res)])


class PositionMPC:
    """``step(v, p, q, f_ext_z, reference) -> (body force, info)`` every T_s,pos.

    Parameters
    ----------
    settings, vehicle, rotor
        Tuning (Table 7.6), mass/drag/gravity, discrete rotor model.
    hover_force_N, force_dev_N
        Body force bounds: hover +- deviation (a number, one per axis, or (2, 3) below/above hover) [N]
        (E15 or the attainable set).
    """

    def __init__(self, settings: PositionMPCSettings, vehicle: Vehicle, rotor: Rotor, hover_force_N: np.ndarray,
                 force_dev_N: float | np.ndarray, *, compiled: bool = True):  # fmt: skip
        self.settings, self.vehicle = settings, vehicle
        self.layout = parameter_layout(settings)
        dev = np.broadcast_to(np.asarray(force_dev_N, dtype=float), (2, 3))
        lb, ub = hover_force_N - dev[0], hover_force_N + dev[1]
        self.horizon = RecedingHorizon(position_residual(settings, vehicle, rotor), 3, settings.Nc, lb, ub,
                                       max_iter=settings.max_iter, compiled=compiled)  # fmt: skip
        self.horizon.plan = np.tile(hover_force_N, settings.Nc)
        self.coef = second_order_coefficients(rotor, settings.sample_time_s)
        self.m1 = hover_force_N.copy()
        self.m2 = hover_force_N.copy()
        self.u_last = hover_force_N.copy()
        self._p = self.layout.pack(sqrt_Q=np.sqrt(state_weights(settings)), sqrt_R=np.sqrt(settings.R),
                                   sqrt_R_d=np.sqrt(settings.R_d))  # fmt: skip

    def feedforward(self, q: np.ndarray, f_ext: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray):
        """Body forces (N_p, 3) that fly the reference exactly: Q(q)^T (m a + m g e_z + C_d v - F_ext) [N]."""
        v = self.vehicle
        world = force_to_fly(acceleration, velocity, f_ext, mass=v.mass_kg, drag=v.drag_N_s_m, gravity=v.gravity_m_s2)
        return world @ rotation_np(q)  # rows: Q^T F_world

    def step(self, v, p, q, f_ext: np.ndarray, reference: np.ndarray, u_ff: np.ndarray | None = None):
        """Solve; ``reference`` is (N_p, 6) of [p'_ref, p_ref] at t + k T_s, k = 1..N_p; ``f_ext`` the
        external force (inertial, 3) [N]; ``u_ff`` (N_p, 3) the inputs' feed-forward (None: zero)."""
        f_ext = np.asarray(f_ext, dtype=float) if self.settings.use_disturbance_estimate else np.zeros(3)
        ff = 0.0 if u_ff is None else np.ravel(u_ff)
        par = self.layout.pack(self._p.copy(), v=v, p=p, q=q, f_ext=f_ext, m1=self.m1, m2=self.m2,
                               u_last=self.u_last, ref=np.ravel(reference), u_ff=ff)  # fmt: skip
        u, info = self.horizon.solve(par)
        c = self.coef
        self.m2, self.m1 = self.m1, c.b0 * u + c.a1 * self.m1 + c.a2 * self.m2
        self.u_last = u
        return u, info

"""The attitude OCP solved the thesis's way, for comparison: scipy's SLSQP (the analogue of
fmincon's SQP) on a cost function written as a plain loop over the horizon (App. G.1's
CostFcn_att), with finite-difference gradients as fmincon uses by default."""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import minimize

from octospar.control.attitude import PARAMETERS, AttitudeMPC


def attitude_cost(U: np.ndarray, p: np.ndarray, mpc: AttitudeMPC, inertia) -> float:
    """The same cost as the NMPC's residual, evaluated step by step in numpy."""
    s, c = mpc.settings, mpc.coef
    J = np.asarray(inertia)
    P = PARAMETERS.split(p)
    w, q, m1, m2, u_last, q_ref, tau_ext = (P[k].copy() for k in ("w", "q", "m1", "m2", "u_last", "q_ref", "tau_ext"))
    Q_w, Q_q, R, R_d = (float(P[k][0]) ** 2 for k in ("sqrt_Q_w", "sqrt_Q_q", "sqrt_R", "sqrt_R_d"))
    plan = U.reshape(s.Nc, 3)
    total = 0.0
    for k in range(s.Np):
        u = plan[min(k, s.Nc - 1)]
        tau = c.b0 * u + c.a1 * m1 + c.a2 * m2
        m2, m1 = m1, tau
        w_dot = (tau + tau_ext - np.cross(w, J * w)) / J
        q_dot = 0.5 * np.array([-w @ q[1:], *(q[0] * w + np.cross(q[1:], w))])
        w, q = w + s.sample_time_s * w_dot, q + s.sample_time_s * q_dot
        if s.du == "first":
            du = u - plan[0]
        else:
            du = u - (u_last if k == 0 else plan[min(k - 1, s.Nc - 1)])
        total += Q_w * w @ w + Q_q * (q - q_ref) @ (q - q_ref) + R * u @ u + R_d * du @ du
    return float(total)


def solve_slsqp(mpc: AttitudeMPC, p: np.ndarray, u0: np.ndarray, inertia) -> tuple[np.ndarray, float, float]:
    """Solve from ``u0``; returns (plan, cost, seconds).

    The torques are scaled by their bound (the variables are then O(1)) and the cost by its
    value at ``u0``: without that SLSQP's finite differences and stopping test, made for
    O(1) problems, stop far from the optimum.
    """
    lb, ub = mpc.horizon.solver.lb, mpc.horizon.solver.ub
    scale = ub
    t0 = time.perf_counter()
    f0 = max(attitude_cost(u0, p, mpc, inertia), 1e-12)
    res = minimize(lambda z: attitude_cost(z * scale, p, mpc, inertia) / f0, u0 / scale, method="SLSQP",
                   bounds=list(zip(lb / scale, ub / scale)), options={"maxiter": 200, "ftol": 1e-12})  # fmt: skip
    x = res.x * scale
    return x, attitude_cost(x, p, mpc, inertia), time.perf_counter() - t0

"""The attitude OCP solved the thesis's way, for comparison: scipy's SLSQP (the analogue of
fmincon's SQP) on a cost function written as a plain loop over the horizon (App. G.1's
CostFcn_att), with finite-difference gradients as fmincon uses by default.

App. G.1 calls ``optimoptions('fmincon', 'Algorithm', 'sqp', 'Display', 'off')`` and sets no
tolerance or iteration cap, so the thesis's solver stopped at fmincon's defaults:
OptimalityTolerance 1e-6 and MaxIterations 400 (sqp). :data:`FMINCON_DEFAULTS` stops SLSQP
there; :data:`STRICT` is the baseline as it was before, run to near machine precision.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.optimize import minimize

from octospar.control.attitude import PARAMETERS, AttitudeMPC


@dataclass(frozen=True)
class StopRule:
    """When SLSQP stops.

    Attributes
    ----------
    ftol : float
        scipy's ``ftol``: the change in the cost between iterations at which it stops [-]. The
        cost is scaled to 1 at the initial guess, so this is relative to the starting cost.
        (fmincon's OptimalityTolerance is a first-order-optimality test, which SLSQP has not;
        this is its nearest equivalent.)
    max_iter : int
        Iteration cap.
    """

    ftol: float
    max_iter: int


#: where the thesis's fmincon stopped (its defaults: App. G.1 sets none)
FMINCON_DEFAULTS = StopRule(ftol=1e-6, max_iter=400)
#: the baseline before: to near machine precision, at most 200 iterations
STRICT = StopRule(ftol=1e-12, max_iter=200)


class SlsqpSolve(NamedTuple):
    """One SLSQP solve: the plan [N m], its cost (the NMPC's), the seconds inside ``minimize``
    alone, the iterations and whether scipy reported success."""

    plan: np.ndarray
    cost: float
    seconds: float
    iterations: int
    success: bool


def attitude_cost(U: np.ndarray, p: np.ndarray, mpc: AttitudeMPC, inertia) -> float:
    """The same cost as the NMPC's residual (its sum of squares), evaluated step by step in numpy.

    Parameters
    ----------
    U
        The plan, 3 N_c torques [N m].
    p
        The OCP's parameters, laid out as :data:`~octospar.control.attitude.PARAMETERS`.
    mpc
        The NMPC whose settings and rotor model define the problem.
    inertia
        Principal inertia (I_xx, I_yy, I_zz) [kg m^2].

    Returns
    -------
    float
        The cost [-].
    """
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


def solve_slsqp(mpc: AttitudeMPC, p: np.ndarray, u0: np.ndarray, inertia,
                rule: StopRule = FMINCON_DEFAULTS) -> SlsqpSolve:  # fmt: skip
    """Solve from ``u0`` within the NMPC's torque bounds, stopping by ``rule``.

    The torques are scaled by their bound (the variables are then O(1)) and the cost by its
    value at ``u0``: without that SLSQP's finite differences and stopping test, made for
    O(1) problems, stop far from the optimum. Only the ``minimize`` call is timed: the
    scaling's cost evaluation before and the unscaled cost after are not the solver's work.

    Parameters
    ----------
    mpc
        The attitude NMPC whose problem is solved (settings, rotor model, bounds).
    p
        The OCP's parameters (:data:`~octospar.control.attitude.PARAMETERS`).
    u0
        Initial guess, 3 N_c torques [N m] (the NMPC's warm start).
    inertia
        Principal inertia (I_xx, I_yy, I_zz) [kg m^2].
    rule
        When to stop (default: fmincon's defaults, as the thesis ran it).

    Returns
    -------
    SlsqpSolve
        Plan [N m], cost [-], seconds in ``minimize`` [s], iterations and success.
    """
    lb, ub = mpc.horizon.solver.lb, mpc.horizon.solver.ub
    scale = ub
    f0 = max(attitude_cost(u0, p, mpc, inertia), 1e-12)
    bounds = list(zip(lb / scale, ub / scale))
    t0 = time.perf_counter()
    res = minimize(lambda z: attitude_cost(z * scale, p, mpc, inertia) / f0, u0 / scale, method="SLSQP",
                   bounds=bounds, options={"maxiter": rule.max_iter, "ftol": rule.ftol})  # fmt: skip
    seconds = time.perf_counter() - t0
    x = res.x * scale
    return SlsqpSolve(x, attitude_cost(x, p, mpc, inertia), seconds, int(res.nit), bool(res.success))

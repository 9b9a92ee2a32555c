"""Shared machinery of the NMPCs: the OCP as a least-squares residual, warm start, fallback.

The OCPs are single-shooting: the decision is the N_c planned inputs (held after N_c), the
prediction runs N_p steps of forward Euler (Eq. 6.7, 6.13) through the discrete rotor model
(Eq. 6.6, 6.12), and the cost (Eq. 6.8-6.9, 6.15) is a sum of squares, written as the residual
r = [sqrt(Q) e_k, sqrt(R) u_k, sqrt(R_d) du_k] for k = 1..N_p.

Only the structure (N_p, N_c, T_s, the model) is compiled in; the state, the reference, the
rotor-model history and the square roots of the weights are parameters of the compiled
function, and the bounds are the QP's, so flying new weights or bounds compiles nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from octospar.control.solver import GaussNewtonSQP, SolveInfo


def held_inputs(U, k: int, nu: int, Nc: int):
    """u_k of the plan: the k-th planned input, the last one after the control horizon."""
    j = min(k, Nc - 1)
    return U[j * nu : (j + 1) * nu]


def input_change(U, k: int, nu: int, Nc: int, u_last, du: str):
    """du_k: against the previous planned input (u_{-1} = last applied), or against u_0 (App. G.1, E11)."""
    u = held_inputs(U, k, nu, Nc)
    if du == "first":
        return u - held_inputs(U, 0, nu, Nc)
    return u - (u_last if k == 0 else held_inputs(U, k - 1, nu, Nc))


@dataclass
class MPCStats:
    """Solve times and outcomes of every call."""

    times_s: list[float] = field(default_factory=list)
    statuses: list[str] = field(default_factory=list)

    def summary(self) -> dict:
        """p50/p99/max solve time [ms], calls and failures (solves whose plan was not used)."""
        t = np.array(self.times_s) * 1e3
        fails = sum(s not in ("ok", "max_iter") for s in self.statuses)
        if t.size == 0:
            return {"p50_ms": None, "p99_ms": None, "max_ms": None, "calls": 0, "failures": 0}
        return {"p50_ms": float(np.median(t)), "p99_ms": float(np.percentile(t, 99)), "max_ms": float(t.max()),
                "calls": int(t.size), "failures": int(fails)}  # fmt: skip


class RecedingHorizon:
    """Warm-started solves with a fallback to the previous plan, shifted.

    Parameters
    ----------
    residual
        CasADi function (U, p) -> r.
    nu, Nc
        Inputs per step and control horizon.
    lb, ub
        Per-step input bounds (nu,).
    solver
        A solver with GaussNewtonSQP's ``solve``, ``lb`` and ``ub`` (e.g. the pose OCP's
        :class:`~octospar.control.riccati.RiccatiRTI`) instead of one built on ``residual``.
    shift_every
        Solves per move: the warm start shifts by one move every ``shift_every`` solves (moves held
        over several solve periods).
    """

    def __init__(self, residual: ca.Function | None, nu: int, Nc: int, lb, ub, *, max_iter: int, compiled: bool,
                 expand: bool = True, shift_every: int = 1, solver: Any = None):  # fmt: skip
        self.nu, self.Nc, self.shift_every = nu, Nc, shift_every
        if solver is None:
            assert residual is not None
            solver = GaussNewtonSQP(residual, np.tile(lb, Nc), np.tile(ub, Nc), max_iter=max_iter,
                                    compiled=compiled, expand=expand)  # fmt: skip
        self.solver = solver
        self.plan = np.tile(np.clip(np.zeros(nu), lb, ub), Nc)
        self.stats = MPCStats()

    def set_bounds(self, lb, ub) -> None:
        """New per-step input bounds (nu,) for the next solves."""
        self.solver.lb, self.solver.ub = np.tile(lb, self.Nc), np.tile(ub, self.Nc)

    def _shifted(self) -> np.ndarray:
        if len(self.stats.times_s) % self.shift_every:
            return self.plan.copy()
        return np.concatenate([self.plan[self.nu :], self.plan[-self.nu :]])

    def solve(self, p: np.ndarray) -> tuple[np.ndarray, SolveInfo]:
        """New plan from the shifted previous one; on failure the shifted previous plan is kept."""
        guess = self._shifted()
        U, info = self.solver.solve(guess, p)
        if not info.success:
            U = guess
        self.plan = U
        self.stats.times_s.append(info.solve_time_s)
        self.stats.statuses.append(info.status)
        return U[: self.nu].copy(), info

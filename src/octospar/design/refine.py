"""Continuous refinement of the grid design (beyond the thesis).

Each rotor pair's first direction is parameterised as in Table 2.2 by two fractions in
[0, 1]: c = s_c u, b = s_b sqrt(1 - c^2) v, a = sqrt(1 - b^2 - c^2). COBYLA (derivative-free:
the objective and the condition number are not smooth) maximises the same objective
(sum |V|) from the best grid point, under the grid's constraints with one change: "V_y, V_z
non-zero" (Eq. 2.16-2.17) is made concrete as min |V_row| >= ``refine_min_abs_row``. Left
strict, the continuous supremum sits on degenerate designs whose rotors have a y or z
component of 1e-6 (SLSQP and COBYQA both run there), which no one would build. The result
is accepted only if it passes that strict test.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from octospar.design.cam import cam, directions_from_pairs, hover_forces
from octospar.design.orientation import DesignResult, evaluate
from octospar.params import DesignSettings, Rotor, Vehicle

_MARGIN = 1e-6  # keep strict inequalities strict after the solver's tolerance


@dataclass(frozen=True)
class Refinement:
    """Outcome of :func:`refine`.

    Attributes
    ----------
    grid_objective, objective : float
        sum |V| at the grid optimum and after refinement [-].
    improved : bool
        True if the refined design is feasible and beats the grid by more than 1e-6.
    result : DesignResult
        The refined design if ``improved``, else the grid design.
    message : str
        The solver's message.
    """

    grid_objective: float
    objective: float
    improved: bool
    result: DesignResult
    message: str


def _directions(z: np.ndarray, settings: DesignSettings) -> np.ndarray:
    firsts = []
    for (c_sign, b_sign), (u, v) in zip(settings.pair_signs, z.reshape(-1, 2)):
        c = c_sign * u
        b = b_sign * np.sqrt(max(1.0 - c * c, 0.0)) * v
        a = np.sqrt(max(1.0 - b * b - c * c, 0.0))
        firsts.append((a, b, c))
    return directions_from_pairs(np.array(firsts))


def _margins(X: np.ndarray, vehicle: Vehicle, rotor: Rotor, settings: DesignSettings) -> np.ndarray:
    """All constraints as values that must be > 0."""
    V = cam(X, vehicle.positions(normalised=True), rotor.kappa_m)
    s = np.linalg.svd(V, compute_uv=False)
    floors = np.maximum([settings.min_abs_vx, settings.min_abs_vy, settings.min_abs_vz], settings.refine_min_abs_row)
    rows = np.abs(V[:3]).min(axis=1) - floors
    f = hover_forces(V, vehicle.hover_force_N)
    hover = settings.hover_margin_N - np.abs(settings.hover_setpoint_frac * rotor.K_F_N - np.abs(f))
    return np.concatenate([[settings.condition_max * s[-1] - s[0]], rows, hover])


def refine(grid: DesignResult, vehicle: Vehicle, rotor: Rotor, settings: DesignSettings) -> Refinement:
    """Refine the grid optimum with COBYLA on the continuous pair parameters.

    Parameters
    ----------
    grid
        Result of :func:`octospar.design.orientation.search`.
    vehicle, rotor, settings
        The same parameters the grid search used.
    """
    X0 = grid.directions
    parts: list[float] = []
    for g in range(len(settings.pair_signs)):
        _, b, c = X0[:, 2 * g]
        bmax = np.sqrt(max(1.0 - c * c, 0.0))
        parts += [abs(c), abs(b) / bmax if bmax > 0 else 0.0]
    z0 = np.array(parts)

    def objective(z: np.ndarray) -> float:
        return -float(np.abs(cam(_directions(z, settings), vehicle.positions(normalised=True), rotor.kappa_m)).sum())

    def constraint(z: np.ndarray) -> np.ndarray:
        return _margins(_directions(z, settings), vehicle, rotor, settings) - _MARGIN

    sol = minimize(
        objective,
        z0,
        method="COBYLA",
        bounds=[(0.0, 1.0)] * z0.size,
        constraints=[{"type": "ineq", "fun": constraint}],
        options={"maxiter": 2000},
    )
    X = _directions(sol.x, settings)
    feasible = bool(np.all(_margins(X, vehicle, rotor, settings) > 0))
    value = -objective(sol.x)
    improved = feasible and value > grid.objective + 1e-6
    result = evaluate(X, vehicle, rotor, counts=grid.counts, elapsed_s=grid.elapsed_s) if improved else grid
    return Refinement(grid.objective, value if feasible else grid.objective, improved, result, str(sol.message))

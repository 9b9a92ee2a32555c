"""Grid search for the rotor orientations (§2.3, Eq. 2.13-2.18 as corrected by E1-E2, App. G.3).

Each rotor pair g has ``levels**2`` possible directions (:func:`pair_directions`), so the
grid holds ``levels**(2K)`` CAMs (5**8 = 390,625 for the thesis). The search exploits the
pair structure: V V^T is the sum of the pairs' Gram matrices, the objective sum|V| is the
sum of the pairs' sums, and the row bounds min|V_x|, min|V_y|, min|V_z| hold for V iff they
hold for every pair. So pairs that break a row bound are dropped before the product
(``prefilter``; exact, it changes no result), and the surviving product is evaluated in
chunks of ``chunk_size`` candidates so memory stays bounded on fine grids.

Among feasible candidates the largest objective wins; equal objectives (to 1e-9) resolve to
the last in the thesis's loop order, as MATLAB's ``MAKS(count) == max(MAKS)`` does.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from octospar.design.cam import (
    cam,
    condition_number,
    directions_from_pairs,
    hover_forces,
    pair_columns,
    pair_directions,
)
from octospar.errors import InputError
from octospar.params import DesignSettings, Rotor, Vehicle

_TIE_TOL = 1e-9


class InfeasibleDesignError(InputError):
    """No grid point satisfies the design constraints."""


@dataclass(frozen=True)
class GridCounts:
    """How many candidates each constraint removed (in the order they are applied)."""

    candidates: int
    rejected_rows: int
    rejected_condition: int
    rejected_hover: int
    feasible: int
    ties_at_best: int


@dataclass(frozen=True)
class DesignResult:
    """Outcome of the orientation design.

    Attributes
    ----------
    directions : numpy.ndarray
        Orientation matrix X, shape (3, N), unit thrust directions in the body frame [-].
    cam : numpy.ndarray
        Normalised CAM (positions S/sqrt(3)), shape (6, N); Eq. 2.19 for the thesis.
    cam_real : numpy.ndarray
        CAM with the real rotor positions L_rod S/sqrt(3), shape (6, N) (E3); torque rows in m.
    objective : float
        sum |V| of the normalised CAM (Eq. 2.13) [-].
    condition_number : float
        cond(V) of the normalised CAM [-].
    hover_forces_N : numpy.ndarray
        pinv(V) [0, 0, m g, 0, 0, 0] for the normalised CAM [N] (the search's hover rule).
    counts : GridCounts
        Candidate and constraint counts.
    elapsed_s : float
        Wall time of the grid search itself [s].
    """

    directions: np.ndarray
    cam: np.ndarray
    cam_real: np.ndarray
    objective: float
    condition_number: float
    hover_forces_N: np.ndarray
    counts: GridCounts
    elapsed_s: float
    grid_index: tuple[int, ...] = field(default=())


def _pair_tables(vehicle: Vehicle, kappa: float, settings: DesignSettings):
    """Per pair: its direction options and their CAM columns (M, 6, 2)."""
    P = vehicle.positions(normalised=True)
    firsts, columns = [], []
    for g, (c_sign, b_sign) in enumerate(settings.pair_signs):
        first = pair_directions(settings.levels, c_sign, b_sign)  # (M, 3)
        X = pair_columns(first)  # (M, 3, 2)
        Pg = P[:, 2 * g : 2 * g + 2]
        torque = np.cross(Pg[None], X, axis=1) + kappa * X
        firsts.append(first)
        columns.append(np.concatenate([X, torque], axis=1))
    return firsts, columns


def search(vehicle: Vehicle, rotor: Rotor, settings: DesignSettings) -> DesignResult:
    """Run the orientation grid search.

    Parameters
    ----------
    vehicle
        Rotor layout (sign pattern, rod length), mass and gravity.
    rotor
        K_F (sets the hover set-point) and kappa.
    settings
        Grid resolution, constraints and chunking.

    Returns
    -------
    DesignResult
        The best feasible design.

    Raises
    ------
    InfeasibleDesignError
        If no candidate satisfies the constraints.
    """
    t0 = time.perf_counter()
    firsts, columns = _pair_tables(vehicle, rotor.kappa_m, settings)
    n_pairs = len(columns)
    per_pair = columns[0].shape[0]
    candidates = per_pair**n_pairs

    gram = [c @ c.transpose(0, 2, 1) for c in columns]  # (M, 6, 6)
    abs_sum = [np.abs(c).sum(axis=(1, 2)) for c in columns]  # (M,)
    bounds = np.array([settings.min_abs_vx, settings.min_abs_vy, settings.min_abs_vz])
    row_ok = [np.all(np.abs(c[:, :3, :]).min(axis=2) > bounds, axis=1) for c in columns]  # (M,)

    if settings.prefilter:
        keep = [np.flatnonzero(ok) for ok in row_ok]
    else:
        keep = [np.arange(per_pair) for _ in columns]
    shape = tuple(len(k) for k in keep)
    total = int(np.prod(shape, dtype=np.int64))

    weight = vehicle.hover_force_N
    setpoint = settings.hover_setpoint_frac * rotor.K_F_N
    rejected_rows = candidates - total
    rejected_cond = rejected_hover = feasible = ties = 0
    best_val, best_idx = -np.inf, None

    for start in range(0, total, settings.chunk_size):
        flat = np.arange(start, min(start + settings.chunk_size, total), dtype=np.int64)
        idx = [keep[g][i] for g, i in enumerate(np.unravel_index(flat, shape))]
        ok = np.ones(flat.size, dtype=bool)
        if not settings.prefilter:
            for g in range(n_pairs):
                ok &= row_ok[g][idx[g]]
            rejected_rows += int((~ok).sum())
        G = sum(gram[g][idx[g]] for g in range(n_pairs))
        eig = np.linalg.eigvalsh(G)  # ascending; sigma^2 of V
        # MATLAB keeps V when max(sigma) < c_max * min(sigma); compare squares.
        cond_ok = eig[:, -1] < settings.condition_max**2 * eig[:, 0]
        rejected_cond += int((ok & ~cond_ok).sum())
        ok &= cond_ok
        sel = np.flatnonzero(ok)
        if sel.size == 0:
            continue
        y = np.linalg.solve(G[sel], np.broadcast_to(np.eye(6)[2] * weight, (sel.size, 6))[..., None])[..., 0]
        hover_ok = np.ones(sel.size, dtype=bool)
        for g in range(n_pairs):
            f = np.einsum("nij,ni->nj", columns[g][idx[g][sel]], y)  # (n, 2) rotor forces
            hover_ok &= np.all(np.abs(setpoint - np.abs(f)) < settings.hover_margin_N, axis=1)
        rejected_hover += int((~hover_ok).sum())
        sel = sel[hover_ok]
        feasible += sel.size
        if sel.size == 0:
            continue
        val = sum(abs_sum[g][idx[g][sel]] for g in range(n_pairs))
        top = val.max()
        if top > best_val + _TIE_TOL:
            best_val, ties = top, 0
        if top >= best_val - _TIE_TOL:
            at_top = np.flatnonzero(val >= best_val - _TIE_TOL)
            ties += at_top.size
            best_val = max(best_val, top)
            best_idx = tuple(int(idx[g][sel[at_top[-1]]]) for g in range(n_pairs))
    elapsed = time.perf_counter() - t0

    if best_idx is None:
        raise InfeasibleDesignError(
            f"no feasible design among {candidates} candidates: relax design.condition_max, "
            "design.min_abs_v* or design.hover_margin_N"
        )
    X = directions_from_pairs(np.array([firsts[g][i] for g, i in enumerate(best_idx)]))
    counts = GridCounts(candidates, rejected_rows, rejected_cond, rejected_hover, feasible, ties)
    return evaluate(X, vehicle, rotor, counts=counts, elapsed_s=elapsed, grid_index=best_idx)


def evaluate(
    directions: np.ndarray,
    vehicle: Vehicle,
    rotor: Rotor,
    *,
    counts: GridCounts | None = None,
    elapsed_s: float = 0.0,
    grid_index: tuple[int, ...] = (),
) -> DesignResult:
    """Build the full :class:`DesignResult` for given thrust directions X (3, N)."""
    V = cam(directions, vehicle.positions(normalised=True), rotor.kappa_m)
    V_real = cam(directions, vehicle.positions(), rotor.kappa_m)
    if counts is None:
        counts = GridCounts(1, 0, 0, 0, 1, 1)
    return DesignResult(
        directions=np.asarray(directions, dtype=float),
        cam=V,
        cam_real=V_real,
        objective=float(np.abs(V).sum()),
        condition_number=condition_number(V),
        hover_forces_N=hover_forces(V, vehicle.hover_force_N),
        counts=counts,
        elapsed_s=elapsed_s,
        grid_index=grid_index,
    )

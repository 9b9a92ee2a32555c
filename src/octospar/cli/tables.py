"""Human-readable tables of the pipeline's results (rich)."""

from __future__ import annotations

import numpy as np
from rich.console import Console
from rich.table import Table

from octospar.design import FeasibilityRow, SizingResult
from octospar.rotors import Candidate, Ranking
from octospar.studies.design_pipeline import DesignRun

_ROWS = ("F_x", "F_y", "F_z", "τ_roll", "τ_pitch", "τ_yaw")


def _matrix(title: str, M: np.ndarray) -> Table:
    t = Table(title=title, show_header=True, header_style="bold")
    t.add_column("")
    for j in range(M.shape[1]):
        t.add_column(f"r{j + 1}", justify="right")
    for name, row in zip(_ROWS, M):
        t.add_row(name, *(f"{v:.3f}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}" for v in row))
    return t


def show_design(console: Console, run: DesignRun) -> None:
    """Print the CAMs, constraint counts and hover forces."""
    g = run.grid
    console.print(_matrix("Normalised CAM V (Eq. 2.19)", g.cam))
    console.print(_matrix("Real CAM (rotor positions L_rod·S/√3, E3)", g.cam_real))
    c = g.counts
    console.print(
        f"candidates {c.candidates:,}  rejected: rows {c.rejected_rows:,}, condition {c.rejected_condition:,}, "
        f"hover {c.rejected_hover:,}  feasible {c.feasible:,}  (search {g.elapsed_s * 1e3:.1f} ms)"
    )
    console.print(f"objective Σ|V| = {g.objective:.4f}   cond(V) = {g.condition_number:.3f}")
    forces = ", ".join(f"{f:+.2f}" for f in g.hover_forces_N)
    console.print(f"hover rotor forces [N]: {forces}  (mean |f| {np.mean(np.abs(g.hover_forces_N)):.2f} N)")
    if run.refinement is not None:
        r = run.refinement
        verdict = "beats the grid" if r.improved else "does not beat the grid"
        console.print(f"continuous refinement: Σ|V| = {r.objective:.4f} vs grid {r.grid_objective:.4f} ({verdict})")


def show_feasibility(console: Console, rows: list[FeasibilityRow]) -> None:
    """Print Table B.3."""
    t = Table(title="Σ|V| per axis across blade roll angles (Table B.3)")
    for name in ("angle [°]", "v_x", "v_y", "v_z", "v_roll", "v_pitch", "v_yaw"):
        t.add_column(name, justify="right")
    for r in rows:
        t.add_row(f"{r.angle_deg:g}", *(f"{v:.2f}" for v in (r.vx, r.vy, r.vz, r.vroll, r.vpitch, r.vyaw)))
    console.print(t)


def show_rotors(console: Console, candidates: list[Candidate], ranking: Ranking) -> None:
    """Print the fits, Table 2.3's characteristics and the choice."""
    fits = Table(title="Thrust-stand fits (Eq. 2.26, Eq. 3.1-3.3)")
    for name in ("#", "name", "a [N/RPM²]", "b [N/RPM]", "R²", "K_F [N]", "K_τ [N m]", "κ [m]"):
        fits.add_column(name, justify="right")
    for c in candidates:
        f = c.fit
        fits.add_row(str(c.id), c.name, f"{f.fit_a:.3e}", f"{f.fit_b:.3e}", f"{f.fit_r2:.5f}", f"{f.K_F_N:.3f}",
                     f"{f.K_tau_Nm:.4f}", f"{f.kappa_m:.5f}")  # fmt: skip
    console.print(fits)
    t = Table(title=f"At the hover force {candidates[0].fit.hover_force_N:.2f} N per rotor (Table 2.3)")
    for name in ("#", "hover RPM", "App. B.3", "motor eff [%]", "total eff [%]", "max F [N]", "max τ [N m]",
                 "rank sum"):  # fmt: skip
        t.add_column(name, justify="right")
    for c in candidates:
        f = c.fit
        printed = "-" if c.printed_hover_rpm is None else f"{c.printed_hover_rpm:,.0f}"
        if c.printed_hover_rpm_matches is False:
            printed += " (E4)"
        score = ranking.scores.get(c.id)
        t.add_row(
            str(c.id), f"{f.hover_rpm:,.0f}", printed,
            "-" if c.motor_efficiency_pct is None else f"{c.motor_efficiency_pct:.0f}",
            "-" if c.total_efficiency_pct is None else f"{c.total_efficiency_pct:.0f}",
            f"{f.max_force_N:.2f}", f"{f.max_torque_Nm:.4f}", "excluded" if score is None else f"{score:g}",
        )  # fmt: skip
    console.print(t)
    chosen = next(c for c in candidates if c.id == ranking.chosen)
    console.print(f"chosen: {chosen.id}. {chosen.name}")


def show_sizing(console: Console, s: SizingResult) -> None:
    """Print the size estimate, mass budget and inertia, with the errata found."""
    t = Table(title="Size (Eq. 2.27, Table 2.4)")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    for name, v in (("D_max [mm]", s.D_max_m), ("D_casing [mm]", s.D_casing_m), ("L_diag [mm]", s.L_diag_m),
                    ("L_rod, Eq. 2.27 [mm]", s.L_rod_eq227_m), ("L_rod, used [mm]", s.L_rod_used_m),
                    ("spar side at inspection depth [mm]", s.spar_height_at_depth_m)):  # fmt: skip
        t.add_row(name, f"{v * 1e3:.2f}")
    console.print(t)
    m = Table(title="Mass budget (Table 2.5)")
    for name in ("component", "units", "unit [kg]", "units × unit [kg]", "listed [kg]"):
        m.add_column(name, justify="right")
    for line in s.mass_lines:
        m.add_row(line.name, str(line.units), f"{line.unit_mass_kg:g}", f"{line.computed_kg:.4f}",
                  "-" if line.listed_kg is None else f"{line.listed_kg:g}")  # fmt: skip
    m.add_row("total", "", "", f"{s.mass_computed_sum_kg:.4f}", f"{s.mass_listed_sum_kg:.4f}")
    console.print(m)
    inertia = ", ".join(f"{v:.5f}" for v in s.inertia_kg_m2)
    console.print(
        f"cuboid {s.cuboid_m[0]:.4f} × {s.cuboid_m[1]:.4f} × {s.cuboid_m[2]:.4f} m with m = {s.mass_used_kg} kg: "
        f"I = ({inertia}) kg m²; the {s.inertia_used_kg_m2[0]} kg m² used is a cube of side "
        f"{s.cube_side_for_used_inertia_m:.4f} m"
    )
    for note in s.notes:
        console.print(f"note: {note}")

"""Markdown summary of a mission run."""

from __future__ import annotations

from typing import Any

import numpy as np

_THESIS_CAM = np.array([
    [0.839, -0.839, 0.839, -0.839, 0.839, -0.839, 0.839, -0.839],
    [0.484, 0.484, 0.484, 0.484, -0.484, -0.484, -0.484, -0.484],
    [0.250, 0.250, -0.250, -0.250, -0.250, -0.250, 0.250, 0.250],
    [-0.126, -0.144, 0.144, 0.126, -0.126, -0.144, 0.144, 0.126],
    [0.345, -0.334, -0.334, 0.345, -0.345, 0.334, 0.334, -0.345],
    [-0.202, 0.207, -0.207, 0.202, 0.202, -0.207, 0.207, -0.202],
])  # fmt: skip
"""Eq. 2.19 as printed (E1 fills the third row; E16: ±0.334 is ±0.3346, i.e. ±0.335)."""


def _md_matrix(M: Any) -> str:
    M = np.asarray(M)
    head = "| | " + " | ".join(f"r{j + 1}" for j in range(M.shape[1])) + " |"
    sep = "|---" * (M.shape[1] + 1) + "|"
    names = ("F_x", "F_y", "F_z", "τ_x", "τ_y", "τ_z")
    rows = [f"| {n} | " + " | ".join(f"{v:.3f}" for v in row) + " |" for n, row in zip(names, M)]
    return "\n".join([head, sep, *rows])


def mission_markdown(results: dict[str, Any], figures: list[str], flights_table: str | None = None) -> str:
    """Summary of the design pipeline, with the thesis's printed values beside ours."""
    d, rot, siz = results["design"], results["rotors"], results["sizing"]
    cam = np.asarray(d["cam"])
    diff = np.abs(np.round(cam, 3) - _THESIS_CAM)
    lines = [
        "# octospar mission summary",
        "",
        f"octospar {results['version']}, preset `{results['preset']}`, config in `config.yaml`.",
        "",
        "## Rotor orientation design (§2.3)",
        "",
        f"{d['candidates']:,} candidates, {d['feasible']:,} feasible "
        f"(rejected: {d['rejected']['rows']:,} by the row bounds, {d['rejected']['condition']:,} by the "
        f"condition number, {d['rejected']['hover']:,} by the hover rule); search time {d['elapsed_s'] * 1e3:.1f} ms.",
        "",
        "Normalised CAM (thesis Eq. 2.19):",
        "",
        _md_matrix(cam),
        "",
        f"Largest difference from Eq. 2.19 as printed, at 3 decimals: {diff.max():.3f} "
        f"({int((diff > 5e-4).sum())} entries; erratum E16 in docs/errata.md).",
        "",
        f"Objective Σ|V| = {d['objective']:.4f}; cond(V) = {d['condition_number']:.3f}; "
        f"mean |hover force| = {d['hover_force_mean_N']:.3f} N (thesis Eq. 2.24: 4.13 N).",
        "",
    ]
    if "refinement" in d:
        r = d["refinement"]
        lines += [
            f"Continuous refinement (COBYLA): Σ|V| = {r['objective']:.4f} against the grid's "
            f"{r['grid_objective']:.4f}: {'beats' if r['improved'] else 'does not beat'} the grid.",
            "",
        ]
    lines += [
        "## Feasibility across blade angles (Table B.3)",
        "",
        "| angle [°] | v_x | v_y | v_z | v_roll | v_pitch | v_yaw |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in results["feasibility"]:
        vals = " | ".join(f"{row[k]:.2f}" for k in ("vx", "vy", "vz", "vroll", "vpitch", "vyaw"))
        lines.append(f"| {row['angle_deg']:g} | {vals} |")
    lines += [
        "",
        f"## Rotor choice (§2.3.3, Table 2.3) at {rot['hover_force_N']:.3f} N per rotor",
        "",
        "| # | name | K_F [N] | K_τ [N m] | κ [m] | hover RPM | App. B.3 RPM | max F [N] | max τ [N m] | rank sum |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in rot["candidates"]:
        printed = "-" if c["printed_hover_rpm"] is None else f"{c['printed_hover_rpm']:,.0f}"
        if c["printed_hover_rpm_matches"] is False:
            printed += " (E4)"
        score = "excluded" if c["rank_score"] is None else f"{c['rank_score']:g}"
        lines.append(
            f"| {c['id']} | {c['name']} | {c['K_F_N']:.3f} | {c['K_tau_Nm']:.4f} | {c['kappa_m']:.5f} | "
            f"{c['hover_rpm']:,.0f} | {printed} | {c['max_force_N']:.2f} | {c['max_torque_Nm']:.4f} | {score} |"
        )
    lines += [
        "",
        f"Chosen: **{rot['chosen']['id']}. {rot['chosen']['name']}** (the thesis chose 3, HQ Prop 5045).",
        "",
        "## Size, mass and inertia (§2.4-2.5)",
        "",
        f"L_rod from Eq. 2.27: {siz['L_rod_eq227_m'] * 1e3:.1f} mm (used: {siz['L_rod_used_m'] * 1e3:.1f} mm). "
        f"Components sum to {siz['mass_listed_sum_kg']:.4f} kg (used: {siz['mass_used_kg']} kg). "
        f"Spar side at {results['config']['sizing']['inspection_depth_m']} m: "
        f"{siz['spar_height_at_depth_m']:.2f} m; D_max = {siz['D_max_m']} m fits: {siz['fits_spar']}.",
        "",
    ]
    lines += [f"- {n}" for n in siz["notes"]]
    if flights_table:
        lines += ["", "## The six thesis flights (§7.4): octospar (thesis)", "", flights_table, "",
                  "Time series, metrics, figures and a 3D replay of each flight are in `flights/` (`report.html` links them).", ""]  # fmt: skip
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in figures] + [""]
    return "\n".join(lines)

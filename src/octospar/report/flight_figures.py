"""Figures of closed-loop flights (Figs. 7.4-7.15, 8.1)."""

from __future__ import annotations

from pathlib import Path

from octospar.environment.geometries import depth_note
from octospar.report.figures import _save, plt
from octospar.studies.flights import Flight


def flight_figures(flight: Flight, folder: Path) -> list[Path]:
    """Positions, quaternions, rotor forces and the disturbance estimate of one flight."""
    r, e = flight.result, flight.result.extra
    stem = f"{flight.scenario}_x{flight.metrics['disturbance']:g}"
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, "xyz")):
        ax.plot(r.t, e["ref_p"][:, i], "k--", lw=1, label="reference")
        ax.plot(r.t, r.x[:, 3 + i], "C0", lw=1, label="true")
        if len(e["est_t"]):
            ax.plot(e["est_t"], e["est_pq"][:, i], "C3", lw=0.7, label="estimate")
        ax.set_ylabel(f"{name} [m]")
        ax.grid(True)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{flight.scenario}, torques x{flight.metrics['disturbance']:g}: positions")
    out = [_save(fig, folder, f"{stem}_positions.png")]

    fig, axes = plt.subplots(4, 1, figsize=(9, 8), sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(r.t, r.x[:, 9 + i], "C0", lw=1, label="true")
        if len(e["est_t"]):
            ax.plot(e["est_t"], e["est_pq"][:, 3 + i], "C3", lw=0.7, label="estimate")
        ax.axhline(1.0 if i == 0 else 0.0, color="k", ls="--", lw=1)
        ax.set_ylabel(f"q{i}")
        ax.grid(True)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("time [s]")
    out.append(_save(fig, folder, f"{stem}_quaternions.png"))

    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    axes[0].plot(r.t, r.rotor_forces, lw=0.8)
    axes[0].set_ylabel("rotor force [N]")
    axes[0].grid(True)
    axes[1].plot(r.t, r.f_ext_z, "k", lw=1, label="true F_ext,z")
    if len(e["est_t"]):
        axes[1].plot(e["est_t"], e["est_f_ext_z"], "C3", lw=0.7, label="AKF")
    axes[1].set(xlabel="time [s]", ylabel="force [N]")
    axes[1].grid(True)
    axes[1].legend(fontsize=7)
    out.append(_save(fig, folder, f"{stem}_inputs.png"))
    return out


def reproduction_table(rows: list[dict]) -> str:
    """Markdown table of our six flights beside the thesis's numbers, like beside like.

    The thesis's position deviation (§7.4.1) is the per-axis peak of the *estimated* position; it
    stands beside ours of the same kind (``peak_est_axis_error_m``), with the norm of the true
    error after it. A caption says which geometry the depths belong to (E27).
    """
    head = ("| scenario | torques | distance [m] (thesis) | collision [s] (thesis) | peak q error (thesis) | "
            "est. pos. dev., axis peak [m] (thesis) | true pos. error peak / rms [m] | sign changes | "
            "MPC p50/p99 [ms] (pose or attitude) | RTF |")  # fmt: skip
    lines = [head, "|" + "---|" * 10]
    for m in rows:
        th = m.get("thesis") or {}
        dist = f"{m['distance_m']:.1f} ({th.get('distance_m', '-')})"
        col = "-" if m["collision_time_s"] is None else f"{m['collision_time_s']:.1f}"
        col += f" ({th.get('collision_time_s', '-')})"
        q = f"{m['peak_q_error']:.3f} ({th.get('peak_q_error', '-')})"
        dev = f"{m['peak_est_axis_error_m']:.3f}" + (f" ({th['pos_dev_m']})" if "pos_dev_m" in th else "")
        err = f"{m['peak_pos_error_m']:.3f} / {m['rms_pos_error_m']:.3f}"
        att = m.get("mpc_pose") or m["mpc_att"]  # the pose NMPC's, or the cascade's attitude MPC
        lines.append(
            f"| {m['scenario']} | x{m['disturbance']:g} | {dist} | {col} | {q} | {dev} | {err} | "
            f"{m['rotor_sign_changes']} | {att['p50_ms']:.3f}/{att['p99_ms']:.3f} | {m['realtime_factor']:.1f} |"
        )
    return depth_caption(rows) + "\n\n" + "\n".join(lines)


def depth_caption(rows: list[dict]) -> str:
    """Which geometry the table's depths belong to, and where they are measured from (E27)."""
    return "Depths: " + "; ".join(depth_note(g) for g in sorted({m["geometry"] for m in rows})) + "."

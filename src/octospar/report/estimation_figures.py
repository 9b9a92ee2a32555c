"""Figures of the estimators (Figs. 5.4-5.7)."""

from __future__ import annotations

from pathlib import Path

from octospar.report.figures import _save, plt
from octospar.studies.estimation_experiment import EstimateSeries


def ukf_states(series: EstimateSeries, folder: Path, stem: str = "ukf") -> Path:
    """True, measured and estimated positions and quaternions (Figs. 5.4-5.5)."""
    fig, axes = plt.subplots(2, 4, figsize=(15, 6), sharex=True)
    names = ("x [m]", "y [m]", "z [m]", "q0", "q1", "q2", "q3")
    for k, ax in enumerate(axes.flat[:7]):
        ax.plot(series.t, series.measured[:, k], ".", ms=2, color="0.7", label="measured")
        ax.plot(series.t, series.truth[:, k], "k", lw=1, label="true")
        ax.plot(series.t, series.ukf[:, k], "C3", lw=1, label="UKF")
        ax.set_title(names[k])
        ax.grid(True)
    axes.flat[0].legend(fontsize=7)
    axes.flat[7].plot(series.t, series.nis, "C0", lw=0.8)
    axes.flat[7].set_title("NIS")
    axes.flat[7].grid(True)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    return _save(fig, folder, f"{stem}_states.png")


def akf_force(series: EstimateSeries, folder: Path, stem: str = "akf") -> Path:
    """Estimated against true ground/ceiling-effect force (Figs. 5.6-5.7)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(series.t, series.true_force, "k", label="true F_ext,z")
    ax.plot(series.t, series.akf_force, "C3", label="AKF estimate")
    ax.set(xlabel="time [s]", ylabel="force [N]", title="Ground/ceiling-effect force")
    ax.grid(True)
    ax.legend()
    return _save(fig, folder, f"{stem}_force.png")

"""Figures of the design pipeline (matplotlib, written to files; nothing is shown)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from octospar.design import FeasibilityRow  # noqa: E402
from octospar.rotors import Candidate  # noqa: E402


def _save(fig, folder: Path, name: str) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def thrust_vectors(directions: np.ndarray, positions: np.ndarray, folder: Path) -> list[Path]:
    """Rotor arms and thrust directions in the three body planes (Fig. 2.8) and in 3D (Fig. 2.9)."""
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, (i, j) in zip(axes, [(0, 1), (0, 2), (1, 2)]):
        for k in range(positions.shape[1]):
            ax.plot([0, positions[i, k]], [0, positions[j, k]], "k", lw=1)
            ax.quiver(positions[i, k], positions[j, k], directions[i, k], directions[j, k],
                      color="r", angles="xy", scale_units="xy", scale=1, width=0.006)  # fmt: skip
            ax.annotate(str(k + 1), (positions[i, k], positions[j, k]), fontsize=8)
        ax.set(xlabel="xyz"[i], ylabel="xyz"[j], xlim=(-1.5, 1.5), ylim=(-1.5, 1.5), aspect="equal")
        ax.grid(True)
    fig.suptitle("Rotor thrust directions (normalised arms)")
    planes = _save(fig, folder, "thrust_vectors_planes.png")

    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    for k in range(positions.shape[1]):
        p, x = positions[:, k], directions[:, k]
        ax.plot([0, p[0]], [0, p[1]], [0, p[2]], "k", lw=1.5)
        ax.quiver(p[0], p[1], p[2], x[0], x[1], x[2], color="r", length=0.8)
        ax.text(*(p * 1.1), str(k + 1))
    ax.set(xlabel="x", ylabel="y", zlabel="z", xlim=(-1.5, 1.5), ylim=(-1.5, 1.5), zlim=(-1.5, 1.5))
    ax.set_title("Final design")
    return [planes, _save(fig, folder, "thrust_vectors_3d.png")]


def feasibility_plot(rows: list[FeasibilityRow], folder: Path) -> Path:
    """Row sums of |V| against blade roll angle (Table B.3 as a figure)."""
    angles = [r.angle_deg for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    for key, label in zip(("vx", "vy", "vz", "vroll", "vpitch", "vyaw"), ("x", "y", "z", "roll", "pitch", "yaw")):
        ax.plot(angles, [getattr(r, key) for r in rows], marker="o", label=label)
    ax.set(xlabel="blade roll angle [deg]", ylabel="sum |V| [-]", title="Actuation across blade angles")
    ax.grid(True)
    ax.legend(ncol=3)
    return _save(fig, folder, "feasibility.png")


def force_fits(candidates: list[Candidate], folder: Path) -> Path:
    """Thrust against RPM with the quadratic fits through the origin (Fig. 2.10)."""
    fig, ax = plt.subplots(figsize=(8, 5))
    for c in candidates:
        r = np.linspace(0, c.data.rpm.max(), 200)
        (line,) = ax.plot(r, c.fit.fit_a * r**2 + c.fit.fit_b * r,
                          label=f"{c.id}. {c.name}: {c.fit.fit_a:.3e} RPM² {c.fit.fit_b:+.3e} RPM, R²={c.fit.fit_r2:.4f}")  # fmt: skip
        ax.plot(c.data.rpm, c.data.thrust_N, "o", color=line.get_color(), ms=3)
    ax.axhline(candidates[0].fit.hover_force_N, color="grey", ls="--", lw=1, label="hover force")
    ax.set(xlabel="rotor speed [RPM]", ylabel="thrust [N]", title="Thrust-stand data and Eq. 2.26 fits")
    ax.grid(True)
    ax.legend(fontsize=7)
    return _save(fig, folder, "rotor_force_fits.png")


def coefficient_fits(candidate: Candidate, folder: Path) -> Path:
    """Thrust and torque against normalised speed squared, slopes K_F and K_tau (Fig. 3.1)."""
    u = (candidate.data.rpm / candidate.data.rpm.max()) ** 2
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, y, k, name, unit in ((axes[0], candidate.data.thrust_N, candidate.fit.K_F_N, "K_F", "N"),
                                 (axes[1], candidate.data.torque_Nm, candidate.fit.K_tau_Nm, "K_τ", "N m")):  # fmt: skip
        ax.plot(u, y, "o", ms=4, label="data")
        ax.plot([0, 1], [0, k], "-", label=f"{name} = {k:.4g} {unit}")
        ax.set(xlabel="(RPM / RPM_max)² [-]", ylabel=f"[{unit}]")
        ax.grid(True)
        ax.legend()
    fig.suptitle(f"Force and torque coefficients: {candidate.name}")
    return _save(fig, folder, "rotor_coefficients.png")

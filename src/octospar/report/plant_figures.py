"""Figures of open-loop flights (Figs. 3.7-3.13, 3.16, D.1-D.8)."""

from __future__ import annotations

from pathlib import Path

from octospar.report.figures import _save, plt
from octospar.sim.result import SimResult


def flight_states(result: SimResult, folder: Path, title: str, stem: str) -> list[Path]:
    """Translational positions and quaternions against time, one figure each."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for i, name in enumerate("xyz"):
        ax.plot(result.t, result.x[:, 3 + i], label=name)
    ax.set(xlabel="time [s]", ylabel="position [m]", title=f"Translational positions: {title}")
    ax.grid(True)
    ax.legend()
    pos = _save(fig, folder, f"{stem}_positions.png")
    fig, ax = plt.subplots(figsize=(7, 4))
    for i in range(4):
        ax.plot(result.t, result.x[:, 9 + i], label=f"q{i}")
    ax.set(xlabel="time [s]", ylabel="quaternion [-]", title=f"Rotational positions: {title}")
    ax.grid(True)
    ax.legend()
    return [pos, _save(fig, folder, f"{stem}_quaternions.png")]


def rotor_forces(result: SimResult, folder: Path, stem: str) -> Path:
    """Rotor forces and their delayed commands against time."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for i in range(result.rotor_forces.shape[1]):
        (line,) = ax.plot(result.t, result.rotor_forces[:, i], label=f"f{i + 1}")
        ax.plot(result.t, result.commands[:, i], ls=":", color=line.get_color())
    ax.set(xlabel="time [s]", ylabel="rotor force [N]", title="Rotor forces (dotted: delayed commands)")
    ax.grid(True)
    ax.legend(ncol=4, fontsize=7)
    return _save(fig, folder, f"{stem}_rotors.png")


def drop_comparison(ideal: SimResult, rotor: SimResult, folder: Path) -> Path:
    """z with and without the rotor model when the rotors start at rest (Fig. 3.13)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    axes[0].plot(ideal.t, ideal.x[:, 5], label="ideal inputs")
    axes[0].plot(rotor.t, rotor.x[:, 5], label="rotor model")
    axes[0].set(xlabel="time [s]", ylabel="z [m]", title="Drop from rest")
    axes[1].plot(rotor.t, rotor.rotor_forces)
    axes[1].set(xlabel="time [s]", ylabel="rotor force [N]", title="Rotor forces (rotor model)")
    for ax in axes:
        ax.grid(True)
    axes[0].legend()
    return _save(fig, folder, "drop_rotor_model.png")


def ground_effect(result: SimResult, folder: Path) -> Path:
    """y and z, and the thrust seen by the vehicle, when it flies into the effect zone (Fig. 3.16)."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    fig.subplots_adjust(wspace=0.45)
    axes[0].plot(result.t, result.x[:, 4], label="y")
    ax2 = axes[0].twinx()
    ax2.plot(result.t, result.x[:, 5], color="C1", label="z")
    axes[0].set(xlabel="time [s]", ylabel="y [m]", title="Position")
    ax2.set_ylabel("z [m]")
    axes[1].plot(result.t, result.thrust_z + result.f_ext_z)
    axes[1].set(xlabel="time [s]", ylabel="thrust along global z [N]", title="Thrust seen by the vehicle")
    for ax in axes:
        ax.grid(True)
    return _save(fig, folder, "ground_effect.png")

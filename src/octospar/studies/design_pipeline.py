"""The design pipeline as plain functions of a :class:`~octospar.params.Config`.

Each step takes what the previous one produced, so a script, the CLI and the mission run
the same code: orientation design -> feasibility -> rotor choice -> sizing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from octospar.design import (
    DesignResult,
    FeasibilityRow,
    Refinement,
    SizingResult,
    feasibility,
    refine,
    search,
    size_vehicle,
)
from octospar.design.feasibility import row_sums_at
from octospar.errors import InputError
from octospar.params import Config
from octospar.rotors import Candidate, Ranking, imported_candidates, rank, shipped_candidates


@dataclass(frozen=True)
class DesignRun:
    """Grid design and, if asked for, its continuous refinement."""

    grid: DesignResult
    refinement: Refinement | None


def run_design(config: Config) -> DesignRun:
    """Orientation grid search (and refinement when ``config.design.refine``)."""
    grid = search(config.vehicle, config.rotor, config.design)
    ref = refine(grid, config.vehicle, config.rotor, config.design) if config.design.refine else None
    return DesignRun(grid, ref)


def run_feasibility(config: Config, design: DesignResult) -> list[FeasibilityRow]:
    """Table B.3 for the design (normalised positions, as in the thesis)."""
    return feasibility(design.directions, config.vehicle.positions(normalised=True), config.rotor.kappa_m,
                       config.feasibility)  # fmt: skip


def rotor_hover_force(config: Config, design: DesignResult) -> float:
    """Mean rotor force in hover [N]: the configured value, or m g / v_z(0 deg) (Eq. 2.24)."""
    if config.rotor_selection.hover_force_N is not None:
        return config.rotor_selection.hover_force_N
    vz = row_sums_at(design.directions, config.vehicle.positions(normalised=True), config.rotor.kappa_m, 0.0)[2]
    return config.vehicle.hover_force_N / vz


def run_rotors(
    config: Config, design: DesignResult, data: Sequence[str | Path] | None = None, include_shipped: bool = True
) -> tuple[list[Candidate], Ranking]:
    """Fit the shipped and/or imported thrust-stand sets and choose one (§2.3.3)."""
    force = rotor_hover_force(config, design)
    candidates = shipped_candidates(force) if include_shipped else []
    candidates += imported_candidates(list(data or []), force, first_id=len(candidates) + 1)
    if not candidates:
        raise InputError("no rotor data: give --data FILE or keep the shipped candidates")
    return candidates, rank(candidates, config.rotor_selection.weights)


def run_sizing(config: Config) -> SizingResult:
    """Size estimate, mass budget and cuboid inertia (§2.4-2.5)."""
    return size_vehicle(config.sizing, config.vehicle)

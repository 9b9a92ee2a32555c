"""Size, mass budget and inertia (§2.4-2.5, Eq. 2.27, Tables 2.4-2.5, Eq. 3.34-3.40).

The thesis chooses D_max = 500 mm so the vehicle fits the box spar at 2/3 of the blade
(0.53 m at 40.29 m, Table B.2), derives D_casing = D_rotor + 2 L_slack = 147 mm and
L_diag = sqrt(3) L_cube = 103.92 mm, and solves Eq. 2.27 for L_rod. Two of its printed
numbers do not follow from its own inputs; both are reported, not hidden:

* E5: Table 2.5's components sum to 1.0186 kg, not the 0.8422 kg the thesis flies with
  (and the motor line's 8 x 0.0455 kg is 0.364 kg, printed as 0.36).
* E6: Eq. 2.27 gives L_rod = 124.5 mm, not the 113 mm of Table 2.4 and Eq. 3.49.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from octospar.environment.spar import SPAR_HEIGHT_M, SPAR_LENGTH_M
from octospar.params import SizingSettings, Vehicle


@dataclass(frozen=True)
class MassLine:
    """One component of the mass budget [kg]."""

    name: str
    units: int
    unit_mass_kg: float
    computed_kg: float
    listed_kg: float | None


@dataclass(frozen=True)
class SizingResult:
    """Outcome of :func:`size_vehicle`; lengths in m, masses in kg, inertia in kg m^2."""

    D_casing_m: float
    L_diag_m: float
    L_rod_eq227_m: float
    L_rod_used_m: float
    D_max_m: float
    spar_height_at_depth_m: float
    fits_spar: bool
    mass_lines: tuple[MassLine, ...]
    mass_listed_sum_kg: float
    mass_computed_sum_kg: float
    mass_used_kg: float
    cuboid_m: tuple[float, float, float]
    inertia_kg_m2: tuple[float, float, float]
    inertia_used_kg_m2: tuple[float, float, float]
    cube_side_for_used_inertia_m: float
    notes: tuple[str, ...]


def spar_height(depth_m: float) -> float:
    """Inner side H_cs of the square box spar at a blade depth, linear in Table B.2 [m]."""
    return float(np.interp(depth_m, SPAR_LENGTH_M, SPAR_HEIGHT_M))


def cuboid_inertia(mass_kg: float, sides_m: tuple[float, float, float]) -> tuple[float, float, float]:
    """Principal inertia of a uniform cuboid with sides (A, B, C) along (x, y, z) (Eq. 3.40) [kg m^2]."""
    A, B, C = sides_m
    return (mass_kg * (B**2 + C**2) / 12, mass_kg * (A**2 + C**2) / 12, mass_kg * (A**2 + B**2) / 12)


def size_vehicle(settings: SizingSettings, vehicle: Vehicle) -> SizingResult:
    """Size estimate, mass budget and cuboid inertia, with the checks and errata stated.

    Parameters
    ----------
    settings
        Dimensions [m] and the component list [kg].
    vehicle
        The mass, rod length and inertia actually used downstream.
    """
    D_casing = settings.D_rotor_m + 2 * settings.L_slack_m
    L_diag = np.sqrt(3.0) * settings.L_cube_m
    L_rod = (settings.D_max_m - (D_casing + L_diag)) / 2  # Eq. 2.27
    H = spar_height(settings.inspection_depth_m)
    lines = tuple(
        MassLine(c.name, c.units, c.unit_mass_kg, c.units * c.unit_mass_kg, c.listed_mass_kg)
        for c in settings.components
    )
    listed = sum(line.listed_kg if line.listed_kg is not None else line.computed_kg for line in lines)
    computed = sum(line.computed_kg for line in lines)
    side = 2 * vehicle.rod_length_m / np.sqrt(3.0)
    cuboid = settings.cuboid_m or (side, side, side)
    inertia = cuboid_inertia(vehicle.mass_kg, cuboid)
    cube_side = float(np.sqrt(6 * np.mean(vehicle.inertia_kg_m2) / vehicle.mass_kg))

    notes = []
    if abs(L_rod - vehicle.rod_length_m) > 5e-4:
        notes.append(
            f"E6: Eq. 2.27 gives L_rod = {L_rod * 1e3:.1f} mm; the vehicle uses {vehicle.rod_length_m * 1e3:.1f} mm"
        )
    if abs(listed - vehicle.mass_kg) > 5e-5:
        notes.append(f"E5: the components sum to {listed:.4f} kg; the vehicle uses {vehicle.mass_kg:.4f} kg")
    for line in lines:
        if line.listed_kg is not None and abs(line.listed_kg - line.computed_kg) > 5e-5:
            notes.append(
                f"E5: {line.name}: {line.units} x {line.unit_mass_kg} kg = {line.computed_kg:.4f} kg, "
                f"listed as {line.listed_kg} kg"
            )
    if settings.D_max_m >= H:
        notes.append(f"D_max = {settings.D_max_m} m does not fit the {H:.3f} m spar at {settings.inspection_depth_m} m")
    return SizingResult(
        D_casing_m=D_casing,
        L_diag_m=float(L_diag),
        L_rod_eq227_m=float(L_rod),
        L_rod_used_m=vehicle.rod_length_m,
        D_max_m=settings.D_max_m,
        spar_height_at_depth_m=H,
        fits_spar=settings.D_max_m < H,
        mass_lines=lines,
        mass_listed_sum_kg=float(listed),
        mass_computed_sum_kg=float(computed),
        mass_used_kg=vehicle.mass_kg,
        cuboid_m=(float(cuboid[0]), float(cuboid[1]), float(cuboid[2])),
        inertia_kg_m2=inertia,
        inertia_used_kg_m2=vehicle.inertia_kg_m2,
        cube_side_for_used_inertia_m=cube_side,
        notes=tuple(notes),
    )

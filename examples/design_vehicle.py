"""Design a vehicle: the rotor-orientation grid search (§2.3), its refinement, and the vehicle file it gives.

Run it from the project folder::

    .venv/bin/python examples/design_vehicle.py                        # 5 levels, as the thesis
    .venv/bin/python examples/design_vehicle.py --levels 3 --out /tmp/vehicle.json

The vehicle file flies with ``octospar fly stabilization --vehicle vehicle.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from octospar.design import designed_vehicle, feasibility, refine, search
from octospar.params import preset


def main(argv: list[str] | None = None) -> Path:
    """Search, refine, check the feasibility across blade angles and save the vehicle; returns its file.

    Parameters
    ----------
    argv
        Command-line arguments (default: ``sys.argv[1:]``): ``--levels`` (grid levels per
        coefficient) and ``--out`` (the vehicle file).
    """
    parser = argparse.ArgumentParser(description="Design a vehicle.")
    parser.add_argument("--levels", type=int, default=5, help="grid levels per coefficient (default 5)")
    parser.add_argument("--out", type=Path, default=Path("runs/vehicle.json"), help="vehicle file to write")
    args = parser.parse_args(argv)

    config = preset("thesis")
    settings = dataclasses.replace(config.design, levels=args.levels)

    grid = search(config.vehicle, config.rotor, settings)  # every candidate, vectorised
    c = grid.counts
    print(f"{c.candidates:,} candidates, {c.feasible:,} feasible; sum|V| = {grid.objective:.4f}, "
          f"cond(V) = {grid.condition_number:.3f}")  # fmt: skip
    print("normalised CAM V (rows F_x, F_y, F_z, tau_x, tau_y, tau_z):")
    print(np.array2string(grid.cam, precision=3, suppress_small=True))

    better = refine(grid, config.vehicle, config.rotor, settings)  # COBYLA on the continuous directions
    print(f"refinement: sum|V| {better.grid_objective:.4f} -> {better.objective:.4f}")

    rows = feasibility(better.result.directions, config.vehicle.positions(normalised=True), config.rotor.kappa_m,
                       config.feasibility)  # fmt: skip
    print(f"feasibility evaluated at {len(rows)} blade roll angles")

    vehicle = designed_vehicle(config.vehicle, config.rotor, settings)
    path = vehicle.save(args.out)
    print(f"vehicle written to {path}")
    return path


if __name__ == "__main__":
    main()

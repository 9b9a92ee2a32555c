"""Vehicle design: rotor orientations, feasibility across blade angles, size and mass."""

from octospar.design.cam import cam, condition_number, hover_forces, rotation_x
from octospar.design.feasibility import FeasibilityRow, feasibility
from octospar.design.orientation import DesignResult, GridCounts, evaluate, search
from octospar.design.refine import Refinement, refine
from octospar.design.sizing import SizingResult, cuboid_inertia, size_vehicle, spar_height
from octospar.design.vehicle import designed_vehicle, vehicle_of

__all__ = [
    "DesignResult",
    "FeasibilityRow",
    "GridCounts",
    "Refinement",
    "SizingResult",
    "cam",
    "condition_number",
    "cuboid_inertia",
    "designed_vehicle",
    "evaluate",
    "feasibility",
    "hover_forces",
    "refine",
    "rotation_x",
    "search",
    "size_vehicle",
    "spar_height",
    "vehicle_of",
]

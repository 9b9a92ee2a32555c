"""The world around the vehicle: the blade and its geometry, ground/ceiling effect and random torques."""

from octospar.environment.blade import Collision, centre_line, clearances, find_collision, half_width, oscillation
from octospar.environment.disturbance import TorqueProcess
from octospar.environment.geometries import carry_geometry, geometry_of, use_geometry
from octospar.environment.geometry import Geometry
from octospar.environment.ground_effect import extra_force_z, thrust_factor

__all__ = [
    "TorqueProcess",
    "Collision",
    "Geometry",
    "carry_geometry",
    "centre_line",
    "clearances",
    "extra_force_z",
    "find_collision",
    "geometry_of",
    "half_width",
    "oscillation",
    "thrust_factor",
    "use_geometry",
]

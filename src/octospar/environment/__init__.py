"""The world around the vehicle: the blade, ground/ceiling effect and random torques."""

from octospar.environment.blade import Collision, centre_line, clearances, find_collision, half_width, oscillation
from octospar.environment.disturbance import TorqueProcess
from octospar.environment.ground_effect import extra_force_z, thrust_factor

__all__ = [
    "TorqueProcess",
    "Collision",
    "centre_line",
    "clearances",
    "extra_force_z",
    "find_collision",
    "half_width",
    "oscillation",
    "thrust_factor",
]

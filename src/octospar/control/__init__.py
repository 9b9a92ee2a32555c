"""Control: allocation and its bounds, the Gauss-Newton SQP, the attitude and position NMPCs and the
multi-rate flight controller."""

from octospar.control.allocation import Allocator, InputBounds, derive_bounds, least_norm
from octospar.control.attitude import AttitudeMPC
from octospar.control.flight import FlightController, control_period
from octospar.control.position import PositionMPC
from octospar.control.reference import Reference
from octospar.control.solver import GaussNewtonSQP, SolveInfo

__all__ = [
    "Allocator",
    "AttitudeMPC",
    "FlightController",
    "GaussNewtonSQP",
    "InputBounds",
    "PositionMPC",
    "Reference",
    "SolveInfo",
    "control_period",
    "derive_bounds",
    "least_norm",
]

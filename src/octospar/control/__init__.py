"""Control: allocators and the input bounds they imply, the Gauss-Newton SQP, the attitude and
position NMPCs. Controllers see estimates and references, never the simulator or an estimator."""

from octospar.control.allocation import Allocator, InputBounds, derive_bounds
from octospar.control.attitude import AttitudeMPC
from octospar.control.position import PositionMPC
from octospar.control.solver import GaussNewtonSQP, SolveInfo

__all__ = [
    "Allocator",
    "AttitudeMPC",
    "GaussNewtonSQP",
    "InputBounds",
    "PositionMPC",
    "SolveInfo",
    "derive_bounds",
]

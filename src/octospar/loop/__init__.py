"""The closed loop: wires a state estimator, a disturbance observer, a controller and an allocator."""

from octospar.loop.closed_loop import ClosedLoop
from octospar.loop.recorder import Recorder
from octospar.loop.reference import Reference

__all__ = ["ClosedLoop", "Recorder", "Reference"]

"""Typed events of a flight and why it ended."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any


class EventKind(StrEnum):
    """What happened."""

    COLLISION = "collision"
    DIVERGENCE = "divergence"
    QUATERNION_NORM = "quaternion_norm"
    NONFINITE_COMMAND = "nonfinite_command"
    ESTIMATOR_NONFINITE = "estimator_nonfinite"
    SOLVER_FAILURE = "solver_failure"
    UNATTAINABLE_WRENCH = "unattainable_wrench"
    ROTOR_FAULT = "rotor_fault"
    FAULT_DETECTED = "fault_detected"


class EndReason(StrEnum):
    """Why a flight ended."""

    COMPLETED = "completed"
    COLLISION = "collision"
    DIVERGENCE = "divergence"


@dataclass(frozen=True)
class Event:
    """One event: its kind, its time [s] and what else is known (wall, depth, error size)."""

    kind: EventKind
    time_s: float
    data: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``{"type": kind, "time_s": t, **data}``."""
        return {"type": self.kind.value, "time_s": self.time_s, **self.data}

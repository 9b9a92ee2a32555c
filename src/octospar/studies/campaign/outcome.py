"""What a campaign run's outcome is: success, its cause, and whether the fault detector raised a false alarm.

A campaign spec states which outcome its runs test (``outcome``):

* ``completed`` — the flight ended ``completed`` (the vehicle survived it);
* ``named`` — for a run with an injected rotor fault, the flight completed *and* the fault detector
  named the rotor that failed, at or after the fault. A run without a fault needs only to complete.

Whatever the spec tests, a detection before the fault (or in a run without one) is a false alarm and
is counted as such, never as a negative detection time. Under ``named`` it is also the run's failure
mode (the detector, having fired, no longer watches for the real fault), and so are a wrong rotor
named and a fault not detected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

#: what a campaign's runs are judged by
OutcomeRule = Literal["completed", "named"]
OUTCOME_RULES: tuple[str, ...] = ("completed", "named")

#: the failure modes of the fault detector (besides the flight's own end reasons and run errors)
FALSE_ALARM = "false alarm"
WRONG_ROTOR = "wrong rotor named"
NOT_DETECTED = "fault not detected"


@dataclass(frozen=True)
class Verdict:
    """A run judged: success, its cause (``completed`` or the failure mode) and the detector's word.

    Attributes
    ----------
    false_alarm
        The detector named a rotor before the fault, or in a run without one; None for a run that
        did not fly.
    detection_time_s
        Time from the fault to its detection [s] (a detection at or after the fault only).
    named_right
        For a run with a rotor fault: whether the detector named that rotor at or after the fault,
        whatever became of the flight; None without a fault or a flight.
    """

    success: bool
    cause: str
    false_alarm: bool | None
    detection_time_s: float | None
    named_right: bool | None = None


def fault_of(config: dict[str, Any]) -> tuple[int | None, float]:
    """The injected fault of a run's config: (rotor, 1-based, or None; its time [s])."""
    faults = config.get("faults") or {}
    return faults.get("rotor"), float(faults.get("time_s", 0.0))


def _number(value: Any) -> float | None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    return float(value) if ok else None


def judge(config: dict[str, Any], rule: str, metrics: dict[str, Any] | None, error: str | None) -> Verdict:
    """Judge one run by ``rule`` (``completed`` or ``named``).

    Parameters
    ----------
    config
        The run's full config dict (its ``faults`` section says what was injected).
    rule
        What the campaign tests (:data:`OUTCOME_RULES`).
    metrics
        The run's kept metrics (``end_reason``, ``fault_detected_rotor``, ``fault_detected_at_s``).
    error
        Why the run failed to fly, or None.
    """
    if rule not in OUTCOME_RULES:
        raise ValueError(f"unknown outcome rule {rule!r}; choose one of: {', '.join(OUTCOME_RULES)}")
    if error is not None or metrics is None:
        return Verdict(False, error or "no result", None, None, None)
    rotor, fault_time = fault_of(config)
    named, at = metrics.get("fault_detected_rotor"), _number(metrics.get("fault_detected_at_s"))
    if named is not None and at is None:  # a row without the time: trust the relative one where it is
        rel = _number(metrics.get("fault_detection_time_s"))
        at = fault_time + rel if rel is not None else None
    false_alarm = named is not None and (rotor is None or (at is not None and at < fault_time))
    delay = at - fault_time if named is not None and at is not None and not false_alarm else None
    completed = metrics.get("end_reason") == "completed"
    cause = "completed" if completed else str(metrics.get("end_reason"))
    if rule == "named" and rotor is not None:
        if false_alarm:
            cause = FALSE_ALARM
        elif delay is not None and named != rotor:
            cause = WRONG_ROTOR
        elif delay is None and completed:
            cause = NOT_DETECTED
    right = None if rotor is None else (delay is not None and named == rotor)
    return Verdict(cause == "completed", cause, false_alarm, delay, right)

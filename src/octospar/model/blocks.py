"""What the blocks of a closed loop pass each other, and the interfaces they implement.

Estimators, observers, controllers and allocators know nothing of each other or of the
simulator; the loop (:mod:`octospar.loop`) wires them through these types. A new block is
one class that implements its protocol, registered under a config key in
:mod:`octospar.loop.blocks`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np

from octospar.model.layout import MEASUREMENT

#: where p, v, a, w and q are in a measurement vector
_MEASURED = tuple(MEASUREMENT.slices[k] for k in ("p", "v", "a", "w", "q"))


@dataclass(slots=True)
class Measurement:
    """One sample of all sensors at time ``t`` [s] (read-only).

    ``valid`` is False inside a drop-out of every sensor; ``position_valid`` is False when p and v are
    missing (any drop-out), while a, w and q may still be valid.
    """

    t: float
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    w: np.ndarray
    q: np.ndarray
    valid: bool = True
    position_valid: bool = True
    _y: np.ndarray | None = field(default=None, init=False, repr=False, compare=False)  # what p ... q are views of

    @property
    def vector(self) -> np.ndarray:
        """[p, v, a, w, q] in the order of :data:`~octospar.model.layout.MEASUREMENT` (a new array)."""
        if self._y is not None:
            return self._y.copy()
        return np.concatenate([self.p, self.v, self.a, self.w, self.q])

    @classmethod
    def from_vector(cls, t: float, y: np.ndarray, valid: bool = True, position_valid: bool = True) -> Measurement:
        """The inverse of :attr:`vector` (no position fix where nothing is valid); p ... q are views of ``y``."""
        p, v, a, w, q = _MEASURED
        m = cls(t, y[p], y[v], y[a], y[w], y[q], valid, valid and position_valid)
        m._y = y
        return m


@dataclass(slots=True)
class Estimate:
    """What the estimators believe at time ``t``.

    Attributes
    ----------
    p, v : numpy.ndarray
        Inertial position [m] and velocity [m/s].
    q : numpy.ndarray
        Attitude quaternion (unit) [-].
    w : numpy.ndarray
        Body rates [rad/s].
    wrench_ext : numpy.ndarray
        External wrench (6): force in the inertial frame [N], torque in the body frame [N m].
    covariance : numpy.ndarray or None
        Covariance of the estimated states, where the estimator knows it.
    """

    t: float
    p: np.ndarray
    v: np.ndarray
    q: np.ndarray
    w: np.ndarray
    wrench_ext: np.ndarray = field(default_factory=lambda: np.zeros(6))
    covariance: np.ndarray | None = None

    def with_wrench(self, wrench: np.ndarray) -> Estimate:
        """The same estimate with an external-wrench estimate (treat estimates as read-only)."""
        return Estimate(self.t, self.p, self.v, self.q, self.w, wrench, self.covariance)

    @property
    def finite(self) -> bool:
        """False if any entry is NaN or infinite."""
        return all_finite(np.concatenate((self.p, self.v, self.q, self.w, self.wrench_ext)))


def all_finite(a: np.ndarray) -> bool:
    """Whether every entry of a small array is finite (neither NaN nor infinite).

    The sum of the entries, in Python floats, is finite exactly when every entry is, unless it overflows;
    only then are the entries tested one by one. For a few entries this costs a fraction of
    ``np.isfinite(a).all()`` (a per-tick test in the loop).

    Parameters
    ----------
    a
        Any numbers [any unit].
    """
    return math.isfinite(sum(a.ravel().tolist())) or bool(np.isfinite(a).all())


class StateEstimator(Protocol):
    """Turns measurements into state estimates, once per sensor sample."""

    def step(self, m: Measurement, body_force: np.ndarray) -> Estimate | None:
        """Estimate after measurement ``m`` (``body_force`` [N]: the last commanded); None until started."""
        ...

    def reset(self) -> None:
        """Forget everything; start again from the next valid measurement."""
        ...


class DisturbanceObserver(Protocol):
    """Estimates the external wrench from the state estimate and the rotor commands."""

    def step(self, estimate: Estimate, m: Measurement, rotor_forces: np.ndarray) -> np.ndarray:
        """External wrench (6) [N, N m] after this sample."""
        ...

    def reset(self) -> None:
        """Forget everything."""
        ...

    def rotor_lost(self, index: int, remaining_N: float) -> None:
        """Rotor ``index`` (0-based) was found lost: it gives ``remaining_N`` [N] now and its commands are
        zero from now on (what was taken for an external wrench was partly its missing force)."""
        ...


class Trajectory(Protocol):
    """What to fly, known ahead (Assumption 24).

    A trajectory may also have the attitude to fly (:class:`AttitudeTrajectory`): the pose NMPC
    (``loop.controller: pose``) then tracks that attitude and its body rates; without it the attitude
    reference is level. Other controllers fly level regardless.
    """

    def preview(self, t: float, n: int, step_s: float) -> np.ndarray:
        """[v_ref, p_ref] at t + k step_s, k = 1..n, shape (n, 6) [m/s, m]."""
        ...

    def velocity(self, t) -> np.ndarray:
        """The trajectory's velocity at time(s) t, shape (..., 3) [m/s]."""
        ...

    def acceleration(self, t) -> np.ndarray:
        """The trajectory's acceleration at time(s) t, shape (..., 3) [m/s^2]."""
        ...


class AttitudeTrajectory(Trajectory, Protocol):
    """A :class:`Trajectory` with an attitude reference (e.g. an inspection pointing a camera)."""

    def attitude(self, t) -> np.ndarray:
        """The attitude to fly at time(s) t [s]: unit quaternions [q0, q1, q2, q3] (q0 the scalar part, body to
        inertial as the state's), shape (..., 4) [-]. Either sign will do. It should be smooth: the pose NMPC
        takes the reference body rates from it by central differences over +-50 ms."""
        ...


class Controller(Protocol):
    """Called every loop tick; solves when its own schedule says so and holds its output between."""

    #: what :meth:`step` returns: a body wrench (6) or rotor forces (N)
    output: Literal["wrench", "rotors"]
    #: the command in force (before the first step: what the controller starts from, e.g. hover)
    command: np.ndarray
    #: (t, kind, details) of every failed solve since the loop last emptied the list (kind: an event kind)
    incidents: list[tuple[float, str, dict]]

    def step(self, t: float, estimate: Estimate, trajectory: Trajectory) -> np.ndarray:
        """The command for this tick; the same array object as before when nothing changed."""
        ...

    def due(self, tick: int) -> bool:
        """Whether :meth:`step` may change the command at loop tick ``tick`` without a new estimate."""
        ...

    def disable_rotor(self, index: int, remaining_N: float = 0.0) -> None:
        """Plan without rotor ``index`` (0-based) from now on (a fault was detected); it still gives
        ``remaining_N`` [N] now, decaying with its lag."""
        ...

    def summary(self) -> dict[str, Any]:
        """Solve statistics and the bounds in force."""
        ...


class Allocator(Protocol):
    """Maps a body wrench to rotor force commands."""

    def __call__(self, wrench: np.ndarray) -> np.ndarray:
        """Rotor force commands (N) [N] for a body wrench (6) [N, N m]."""
        ...

    def summary(self) -> dict[str, Any]:
        """Counters (saturations, sign changes, unattainable requests)."""
        ...

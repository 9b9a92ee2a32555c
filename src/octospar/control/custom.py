"""A base class for a controller of your own: write one method, :meth:`WrenchController.wrench`.

Any object that satisfies :class:`~octospar.model.blocks.Controller` can fly in the loop
(``octospar.fly(..., controller=obj)``); this class fills in the bookkeeping (the schedule, the
hover command to start from, solve times, rotor loss), so a controller is its control law alone::

    class Hover(WrenchController):
        def wrench(self, t, estimate, trajectory):
            ref = trajectory.preview(t, 1, self.sample_time_s)[0]  # [v_ref, p_ref] one step ahead
            force = self.weight_N * np.array([0, 0, 1]) + 4 * (ref[3:] - estimate.p) - 2 * estimate.v
            return self.body_wrench(estimate, force, self.level_torque(estimate))

The loop allocates the wrench to the rotors with ``loop.allocator`` (pinv or constrained).
"""

from __future__ import annotations

import time
from typing import Any, Literal

import numpy as np

from octospar.model.blocks import Estimate, Trajectory
from octospar.model.quaternion import rotation_np
from octospar.model.vehicle import VehicleModel
from octospar.params import Belief


class WrenchController:
    """Bookkeeping for a controller whose law is :meth:`wrench`; subclass it and implement that.

    Parameters
    ----------
    config
        What the loop believes (vehicle, rotors, settings); never the plant's truth.
    vehicle
        The believed vehicle (its CAM).
    tick_s
        The loop's tick [s].
    sample_time_s
        How often :meth:`wrench` runs [s]; rounded to whole ticks (default 10 ms).
    """

    output: Literal["wrench", "rotors"] = "wrench"

    def __init__(self, config: Belief, vehicle: VehicleModel, tick_s: float, sample_time_s: float = 0.01):
        self.config, self.vehicle, self.tick_s = config, vehicle, tick_s
        self.every = max(1, round(sample_time_s / tick_s))
        self.sample_time_s = self.every * tick_s
        v = config.vehicle
        self.mass_kg, self.weight_N = v.mass_kg, v.hover_force_N
        self.inertia_kg_m2 = np.asarray(v.inertia_kg_m2, dtype=float)
        self.command = np.array([0.0, 0.0, self.weight_N, 0.0, 0.0, 0.0])  #: hover, level
        self.incidents: list[tuple[float, str, dict]] = []
        self.lost: list[int] = []  #: rotors reported lost (0-based)
        self._times_ms: list[float] = []

    def wrench(self, t: float, estimate: Estimate, trajectory: Trajectory) -> np.ndarray:
        """The body wrench [F_b (N), tau_b (N m)] to fly now; implement this.

        Parameters
        ----------
        t
            Time [s].
        estimate
            The state estimate (p [m], v [m/s], q, w [rad/s], the external wrench).
        trajectory
            The reference: ``preview(t, n, step_s)`` gives [v_ref, p_ref] ahead, ``velocity(t)`` and
            ``acceleration(t)`` its derivatives.
        """
        raise NotImplementedError("a WrenchController implements wrench(t, estimate, trajectory)")

    # helpers for control laws
    def body_wrench(self, estimate: Estimate, force_world_N: np.ndarray, torque_body_Nm: np.ndarray) -> np.ndarray:
        """[F_b, tau_b] of an inertial-frame force [N] and a body torque [N m], at the estimated attitude."""
        force_body = rotation_np(estimate.q).T @ np.asarray(force_world_N, dtype=float)
        return np.concatenate([force_body, np.asarray(torque_body_Nm, dtype=float)])

    def level_torque(self, estimate: Estimate, bandwidth_rad_s: float = 8.0) -> np.ndarray:
        """A PD body torque that holds the attitude level (q = [1, 0, 0, 0]) with critical damping [N m].

        Parameters
        ----------
        bandwidth_rad_s
            Natural frequency of the closed attitude loop [rad/s]; the rotors' lag (85 ms) and dead time
            (20 ms) leave room for about 8 rad/s (12 rad/s was unstable in stabilisation x10).
        """
        q = estimate.q if estimate.q[0] >= 0 else -estimate.q  # q and -q are the same attitude
        wn = bandwidth_rad_s
        return self.inertia_kg_m2 * (-(wn**2) * 2 * q[1:] - 2 * wn * estimate.w)

    # the Controller protocol
    def due(self, tick: int) -> bool:
        """Whether the command may change at loop tick ``tick``."""
        return tick % self.every == 0

    def step(self, t: float, estimate: Estimate, trajectory: Trajectory) -> np.ndarray:
        """The command for this tick: :meth:`wrench` on its schedule, else the one in force."""
        if round(t / self.tick_s) % self.every:
            return self.command
        t0 = time.perf_counter()
        w = np.asarray(self.wrench(t, estimate, trajectory), dtype=float)
        self._times_ms.append(1e3 * (time.perf_counter() - t0))
        if w.shape != (6,) or not np.all(np.isfinite(w)):
            self.incidents.append((t, "solver_failure", {"mpc": type(self).__name__, "status": "nonfinite"}))
            return self.command  # hold the last good command: the loop records the failure
        self.command = w
        return self.command

    def disable_rotor(self, index: int, remaining_N: float = 0.0) -> None:
        """Note that rotor ``index`` (0-based) was lost; the loop's allocator already flies without it."""
        self.lost.append(index)

    def summary(self) -> dict[str, Any]:
        """Calls and times of :meth:`wrench` [ms]."""
        t = np.asarray(self._times_ms)
        stats: dict[str, float] = {
            "calls": int(t.size),
            "failures": sum(1 for i in self.incidents if i[1] == "solver_failure"),
        }
        if t.size:
            stats.update(p50_ms=float(np.median(t)), p99_ms=float(np.percentile(t, 99)), max_ms=float(t.max()))
        return {"custom": stats}

"""The closed loop of Figs. 3.19 and 4.2: estimator -> observer -> controller -> allocator.

Every loop tick (5 ms for the thesis's 10/15/120 ms rates) the simulator hands over the
newest measurement, if one arrived. The state estimator and the disturbance observer run on
it; the controller runs every tick and re-solves on its own schedule; a wrench command is
allocated to the rotors. ``loop.computation_delay_s`` models the solve time: a command acts
that long (rounded up to whole ticks) after the estimate it was computed from. With the
full-axis wrench observer a fault detector watches its residual; when it names a failed rotor,
the controller and the allocator fly on without it (``fault_detection``, docs/faults.md).

While no sensor delivers (``loop.dropout_mode: predict``), the controller is handed the believed
model's prediction from the last estimate on the loop's own rotor commands (the external force
held, the external torque zero), and the reference's ramp slows to a stop (``loop.dropout_stop_s``;
:attr:`ClosedLoop.trajectory` keeps the waits, so the reference flown can be read after the
flight); when measurements return,
the state estimator and the disturbance observer start again from them (docs/faults.md).
"""

from __future__ import annotations

import collections
import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from octospar.errors import InputError
from octospar.estimation.blocks import ModelPrediction
from octospar.estimation.chain import EstimationChain
from octospar.estimation.fault import FaultDetector
from octospar.loop.blocks import ALLOCATORS, blocks_for, build
from octospar.loop.recorder import Recorder
from octospar.loop.reference import Reference
from octospar.model.blocks import Estimate, Measurement, Trajectory
from octospar.model.vehicle import VehicleModel
from octospar.params import Belief, Config
from octospar.sim.events import Event, EventKind


def loop_tick(config: Belief | Config) -> float:
    """The tick that all rates divide: gcd of the sensor period and the controller's MPC periods [s]."""
    periods = ([config.pose_mpc.sample_time_s] if config.loop.controller == "pose" else
               [config.attitude_mpc.sample_time_s, config.position_mpc.sample_time_s])  # fmt: skip
    ms = [round(1000 / config.sensors.rate_hz), *(round(p * 1000) for p in periods)]
    return math.gcd(*ms) / 1000.0


class ClosedLoop:
    """Implements the simulator's controller slot (``step(t, measurement) -> rotor commands``).

    Parameters
    ----------
    config
        What the loop may know (a :class:`~octospar.params.Belief`; a full config is reduced to its
        belief first, so no block sees ``truth`` or ``faults``); ``config.loop`` chooses the blocks.
    vehicle
        The vehicle as the controller believes it.
    trajectory
        What to fly.
    blocks
        Blocks of one's own by slot (``estimator``, ``observer``, ``controller``, ``allocator``), objects
        or factories (:func:`~octospar.loop.blocks.blocks_for`); the others come from ``config.loop``.
        After a detected rotor fault an allocator factory is called again on the remaining rotors; an
        allocator object is kept as it is.
    """

    def __init__(self, config: Belief | Config, vehicle: VehicleModel, trajectory: Trajectory,
                 blocks: Mapping[str, Any] | None = None):  # fmt: skip
        config = config.belief() if isinstance(config, Config) else config  # the blocks never see the world
        self.config, self.trajectory = config, trajectory
        self.tick_s = loop_tick(config)
        self.own = dict(blocks or {})
        self.estimator, self.observer, self.controller, self.allocator = blocks_for(config, vehicle, self.tick_s,
                                                                                    self.own)  # fmt: skip
        self.vehicle, self.cam = vehicle, vehicle.cam
        self._cam_force = np.ascontiguousarray(self.cam[:3])  # the body force rows (the same layout: the same bits)
        fd, dt = config.fault_detection, 1.0 / config.sensors.rate_hz
        self.detector = (
            FaultDetector(fd, config.vehicle, config.rotor, vehicle.cam, dt, compiled=config.simulation.compiled)
            if fd.enabled and config.loop.disturbance_estimator == "wrench"
            else None
        )
        self.estimate = Estimate(0.0, np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3))
        self.command: np.ndarray = self.controller.command
        self.rotors = self._to_rotors(self.command)
        delay = math.ceil(round(config.loop.computation_delay_s / self.tick_s, 9))
        self._pending: collections.deque = collections.deque([self.command] * delay)
        self.events: list[Event] = []
        self.recorder = Recorder()
        self._short = False
        self.predictor = (
            ModelPrediction(config.vehicle, config.rotor, vehicle.cam, 1.0 / config.sensors.rate_hz)
            if config.loop.dropout_mode == "predict"
            else None
        )
        self.degraded_since: float | None = None  #: start of the drop-out flown on the model [s]
        if self.predictor is not None and isinstance(trajectory, Reference):
            self.trajectory = dataclasses.replace(trajectory, stop_s=config.loop.dropout_stop_s)
        self._measured = False  # an estimate from measurements exists to predict from
        #: the built-in estimator, detector and observer in one native call per sample, where they are all there
        self.chain = EstimationChain.of(self.estimator, self.detector, self.observer,
                                        None if self.predictor is None else self.predictor.rotors)  # fmt: skip

    def _unattainable(self) -> int:
        return int(getattr(self.allocator, "unattainable", 0))

    def due(self, tick: int) -> bool:
        """Whether :meth:`step` can change the command at loop tick ``tick`` without a new measurement."""
        return bool(self._pending) or self.controller.due(tick)

    def _to_rotors(self, command: np.ndarray) -> np.ndarray:
        return self.allocator(command) if self.controller.output == "wrench" else np.asarray(command, dtype=float)

    def _estimate(self, m: Measurement) -> None:
        body_force = self.command[:3] if self.controller.output == "wrench" else self._cam_force @ self.rotors
        chain, chained = self.chain, None
        if chain is not None and m.valid and self.degraded_since is None:  # no drop-out flown on the model: the
            chained = chain.step(m, body_force, self.rotors)  # chain may take the sample, the predictor's rotors too
        if chained is not None:  # the estimate (checked finite) and the detector's finding in one call
            est, rotor = chained
            self._measured = True
            if rotor is not None:
                self._detected(m, rotor)
                est = est.with_wrench(self._observed(est, m))
            self.estimate = est
            return
        predicted = self._predict(m)
        est = self.estimator.step(m, body_force) if predicted is None else predicted
        finite = est is not None and est.finite
        self._measured = self._measured or (predicted is None and finite)
        if self.detector is not None:
            rotor = self.detector.step(m, est if finite else self.estimate, self.rotors)
            if rotor is not None:
                self._detected(m, rotor)
        if est is None:
            return
        if not finite:
            self.events.append(Event(EventKind.ESTIMATOR_NONFINITE, m.t))
            self.estimator.reset()  # restart from the next valid measurement
            self.observer.reset()
            return
        if predicted is not None:
            self.estimate = predicted
            return
        self.estimate = est.with_wrench(self._observed(est, m))

    def _observed(self, est: Estimate, m: Measurement) -> np.ndarray:
        """The observer's external wrench after this sample [N, N m] (zero where it is not finite)."""
        wrench = self.observer.step(est, m, self.rotors)
        return wrench if math.isfinite(sum(wrench.tolist())) else np.zeros(6)

    def _detected(self, m: Measurement, rotor: int) -> None:
        """The detector named ``rotor`` (0-based) at this sample: the event, and the loop flies on without it."""
        assert self.detector is not None
        self.events.append(Event(EventKind.FAULT_DETECTED, m.t, {"rotor": rotor + 1}))
        if self.config.fault_detection.reconfigure:
            self._reconfigure(rotor, self.detector.remaining_N)

    def _predict(self, m: Measurement) -> Estimate | None:
        """The model's prediction while nothing is measured (None otherwise): the ramp waits meanwhile,
        and the state estimator and the observer start again from the first measurement after."""
        if self.predictor is None:
            return None
        degraded = not m.valid and self._measured
        predicted = self.predictor.step(m.t, self.rotors, self.estimate if degraded else None)
        if degraded and self.degraded_since is None:  # the drop-out begins: the ramp waits from here on
            self.degraded_since = m.t
            self.estimator.reset()
            self.observer.reset()
            if isinstance(self.trajectory, Reference):
                self.trajectory = self.trajectory.waiting(m.t)
        elif not degraded and self.degraded_since is not None:  # it ends: the ramp goes on from where it was
            if isinstance(self.trajectory, Reference):
                self.trajectory = self.trajectory.waiting(self.degraded_since, m.t)
            self.degraded_since = None
        return predicted

    def _reconfigure(self, rotor: int, remaining_N: float) -> None:
        """Fly on without a faulty rotor (0-based): the controller's bounds and the allocation follow
        the remaining CAM (unless the others alone cannot give every wrench: then detection only)."""
        try:
            reduced = self.vehicle.without_rotor(rotor)
        except InputError:
            return
        self.controller.disable_rotor(rotor, remaining_N)
        self.observer.rotor_lost(rotor, remaining_N)
        try:
            self.allocator = build(ALLOCATORS, self.own.get("allocator", self.config.loop.allocator), self.config,
                                   reduced)  # fmt: skip
        except InputError:  # the remaining rotors cannot keep the allocator's own margins: least norm
            self.allocator = build(ALLOCATORS, "pinv", self.config, reduced)

    def step(self, t: float, m: Measurement | None) -> np.ndarray:
        """Rotor force commands [N] for this tick (the same array as before when nothing changed)."""
        if m is not None:
            self._estimate(m)
        command = self.controller.step(t, self.estimate, self.trajectory)
        if self._pending:
            self._pending.append(command)
            command = self._pending.popleft()
        incidents = self.controller.incidents
        if incidents:
            self.events.extend(Event(EventKind(kind), when, details) for when, kind, details in incidents)
            incidents.clear()
        if command is not self.command:
            self.command = command
            before = self._unattainable()
            self.rotors = self._to_rotors(command)
            short = self._unattainable() > before
            if short and not self._short:  # a new episode of requests the rotors cannot realise
                self.events.append(Event(EventKind.UNATTAINABLE_WRENCH, t, {"wrench": np.round(command, 4).tolist()}))
            self._short = short
        if m is not None:
            self.recorder.record(t, self.estimate, self.command)
        return self.rotors

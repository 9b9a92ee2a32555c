"""The registry of loop blocks: one config key per implementation.

A new estimator, observer, controller or allocator is one module with its class, one entry
here and its name in the ``loop`` section's choices (:class:`~octospar.params.LoopSettings`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from octospar.control.allocation import Allocator
from octospar.control.cascade import CascadeController
from octospar.control.constrained import ConstrainedAllocator
from octospar.control.pose import PoseController
from octospar.estimation import AKFObserver, MeasuredState, NoObserver, UKFEstimator
from octospar.estimation.wrench import WrenchObserver
from octospar.model.vehicle import VehicleModel
from octospar.params import Belief

Factory = Callable[..., Any]

STATE_ESTIMATORS: dict[str, Factory] = {
    "ukf": lambda cfg, vehicle, dt: UKFEstimator(cfg.ukf, cfg.vehicle, dt, compiled=cfg.simulation.compiled),
    "none": lambda cfg, vehicle, dt: MeasuredState(),
}
DISTURBANCE_OBSERVERS: dict[str, Factory] = {
    "akf": lambda cfg, vehicle, dt: AKFObserver(
        cfg.akf, cfg.vehicle, cfg.rotor, vehicle, dt, compiled=cfg.simulation.compiled
    ),
    "wrench": lambda cfg, vehicle, dt: WrenchObserver(
        cfg.wrench_observer, cfg.vehicle, cfg.rotor, vehicle, dt, compiled=cfg.simulation.compiled
    ),
    "none": lambda cfg, vehicle, dt: NoObserver(),
}
CONTROLLERS: dict[str, Factory] = {
    "cascade": lambda cfg, vehicle, tick_s: CascadeController(cfg, vehicle, tick_s),
    "pose": lambda cfg, vehicle, tick_s: PoseController(cfg, vehicle, tick_s),
}
ALLOCATORS: dict[str, Factory] = {
    "pinv": lambda cfg, vehicle: Allocator(vehicle),
    "constrained": lambda cfg, vehicle: ConstrainedAllocator(vehicle, cfg.vehicle.hover_force_N, cfg.allocator),
}


def build(registry: dict[str, Factory], key: str, *args):
    """The block registered under ``key``."""
    return registry[key](*args)


def blocks_for(config: Belief, vehicle: VehicleModel, tick_s: float):
    """(state estimator, observer, controller, allocator) chosen by ``config.loop``."""
    loop, dt = config.loop, 1.0 / config.sensors.rate_hz
    observer = build(DISTURBANCE_OBSERVERS, loop.disturbance_estimator, config, vehicle, dt)
    if loop.state_estimator == "none":  # the AKF needs the UKF's estimate (as in the thesis's loop)
        observer = NoObserver()
    return (build(STATE_ESTIMATORS, loop.state_estimator, config, vehicle, dt), observer,
            build(CONTROLLERS, loop.controller, config, vehicle, tick_s), build(ALLOCATORS, loop.allocator, config, vehicle))  # fmt: skip

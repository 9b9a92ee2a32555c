"""The registry of loop blocks: one config key per implementation.

A new built-in estimator, observer, controller or allocator is one module with its class, one entry
here and its name in the ``loop`` section's choices (:class:`~octospar.params.LoopSettings`). A block
of one's own needs neither: pass it (or its factory) to the loop (``octospar.fly(..., controller=...)``).
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from typing import Any

from octospar.control.allocation import Allocator
from octospar.control.cascade import CascadeController
from octospar.control.constrained import ConstrainedAllocator
from octospar.control.pose import PoseController
from octospar.errors import InputError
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


#: the slots a block of one's own can fill, and the registry of each slot's built-in blocks
SLOTS: dict[str, dict[str, Factory]] = {"estimator": STATE_ESTIMATORS, "observer": DISTURBANCE_OBSERVERS,
                                        "controller": CONTROLLERS, "allocator": ALLOCATORS}  # fmt: skip


def is_factory(block: Any) -> bool:
    """Whether ``block`` is a factory to call (a class or a function), not a block object itself."""
    return isinstance(block, type) or inspect.isfunction(block) or inspect.ismethod(block)


def build(registry: dict[str, Factory], key: Any, *args):
    """The block registered under ``key``; a factory of one's own is called with ``args``, an object kept."""
    if isinstance(key, str):
        return registry[key](*args)
    return key(*args) if is_factory(key) else key


def blocks_for(config: Belief, vehicle: VehicleModel, tick_s: float, own: Mapping[str, Any] | None = None):
    """(state estimator, observer, controller, allocator) chosen by ``config.loop``, or given in ``own``.

    Parameters
    ----------
    own
        Blocks of one's own by slot (``estimator``, ``observer``, ``controller``, ``allocator``): an
        object with the slot's protocol (:mod:`octospar.model.blocks`) or a factory called as the
        built-ins are: ``(belief, vehicle, dt_s)``, ``(belief, vehicle, dt_s)``, ``(belief, vehicle,
        tick_s)``, ``(belief, vehicle)``.

    Raises
    ------
    InputError
        An unknown slot.
    """
    own = dict(own or {})
    unknown = sorted(set(own) - set(SLOTS))
    if unknown:
        raise InputError(f"unknown block slot {unknown[0]!r}; choose from {', '.join(SLOTS)}")
    loop, dt = config.loop, 1.0 / config.sensors.rate_hz
    observer = build(DISTURBANCE_OBSERVERS, own.get("observer", loop.disturbance_estimator), config, vehicle, dt)
    if loop.state_estimator == "none" and "observer" not in own:  # the AKF needs the UKF's estimate (as in the thesis)
        observer = NoObserver()
    return (build(STATE_ESTIMATORS, own.get("estimator", loop.state_estimator), config, vehicle, dt), observer,
            build(CONTROLLERS, own.get("controller", loop.controller), config, vehicle, tick_s),
            build(ALLOCATORS, own.get("allocator", loop.allocator), config, vehicle))  # fmt: skip

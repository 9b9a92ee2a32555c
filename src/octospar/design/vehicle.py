"""From a design to a flyable vehicle: the orientation search's result as a :class:`VehicleModel`."""

from __future__ import annotations

from functools import lru_cache

from octospar.design.orientation import search
from octospar.model.vehicle import VehicleModel
from octospar.params import Config, DesignSettings, Rotor, Vehicle


@lru_cache(maxsize=16)
def designed_vehicle(vehicle: Vehicle, rotor: Rotor, design: DesignSettings) -> VehicleModel:
    """The vehicle of the grid search for these settings, with the real rotor positions (E3).

    Parameters
    ----------
    vehicle, rotor, design
        Geometry, rotor coefficients and search settings; the search runs once per distinct
        triple in a process (the settings are frozen, so they key a cache).
    """
    result = search(vehicle, rotor, design)
    return VehicleModel(result.directions, vehicle.positions(), result.cam_real, rotor.K_F_N, rotor.kappa_m,
                        name=f"grid search, {design.levels} levels")  # fmt: skip


def vehicle_of(config: Config) -> VehicleModel:
    """The designed vehicle of a whole config (see :func:`designed_vehicle`)."""
    return designed_vehicle(config.vehicle, config.rotor, config.design)

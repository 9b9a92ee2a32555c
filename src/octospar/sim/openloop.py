"""Open-loop flights: a constant body wrench through the allocation (§3.4, Figs. 3.7-3.13, D.1-D.8)
and the ground/ceiling-effect demonstration (Fig. 3.16)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from octospar.errors import InputError
from octospar.model.vehicle import VehicleModel
from octospar.params import Config
from octospar.sim.result import SimResult
from octospar.sim.simulator import InitialState, Simulator


@dataclass(frozen=True)
class OpenLoopCase:
    """A named open-loop experiment of the thesis."""

    wrench: tuple[float, float, float, float, float, float]
    figure: str
    rotors_from_rest: bool = False


#: §3.4: hover thrust plus 0.1 N along a body axis or 1e-4 N m about one; "drop" starts the
#: rotors at rest with the hover command (Fig. 3.13). The thesis flies these without walls
#: or disturbances.
CASES = {
    "hover": OpenLoopCase((0, 0, 0, 0, 0, 0), "Figs. 3.7-3.8"),
    "force-x": OpenLoopCase((0.1, 0, 0, 0, 0, 0), "Figs. 3.9-3.10"),
    "force-y": OpenLoopCase((0, 0.1, 0, 0, 0, 0), "Figs. D.1-D.2"),
    "force-z": OpenLoopCase((0, 0, 0.1, 0, 0, 0), "Figs. D.3-D.4"),
    "roll": OpenLoopCase((0, 0, 0, 1e-4, 0, 0), "Figs. 3.11-3.12"),
    "pitch": OpenLoopCase((0, 0, 0, 0, 1e-4, 0), "Figs. D.5-D.6"),
    "yaw": OpenLoopCase((0, 0, 0, 0, 0, 1e-4), "Figs. D.7-D.8"),
    "drop": OpenLoopCase((0, 0, 0, 0, 0, 0), "Fig. 3.13", rotors_from_rest=True),
}


def with_options(config: Config, *, ideal: bool | None = None, disturbance: float | None = None,
                 walls: bool | None = None) -> Config:  # fmt: skip
    """Config with the open-loop switches applied (``disturbance`` 0 turns torques and ground effect off)."""
    sim, dist, ge = config.simulation, config.disturbance, config.ground_effect
    if ideal is not None:
        sim = dataclasses.replace(sim, ideal_rotors=ideal)
    if walls is not None:
        sim = dataclasses.replace(sim, collisions=walls)
    if disturbance is not None:
        if disturbance < 0:
            raise InputError(f"must be >= 0 (got {disturbance:g})", "disturbance")
        dist = dataclasses.replace(dist, multiplier=disturbance)
        ge = dataclasses.replace(ge, enabled=ge.enabled and disturbance > 0)
    return dataclasses.replace(config, simulation=sim, disturbance=dist, ground_effect=ge)


def run_openloop(config: Config, vehicle: VehicleModel, wrench, *, duration_s: float, hover: bool = True, y0: float = 0.0,
                 rotors_from_rest: bool = False, seed: int = 0) -> SimResult:  # fmt: skip
    """Fly with a constant body wrench (plus the hover force m g along body z unless ``hover`` is False).

    Parameters
    ----------
    vehicle
        The vehicle flown.
    wrench
        (F_x, F_y, F_z, M_x, M_y, M_z) in the body frame [N, N m].
    duration_s
        Flight time [s].
    y0
        Start depth in the blade [m].
    rotors_from_rest
        Start the rotors at zero force instead of at their command.
    """
    if duration_s <= 0:
        raise InputError(f"must be > 0 s (got {duration_s:g})", "duration_s")
    w = np.asarray(wrench, dtype=float)
    if w.shape != (6,) or not np.all(np.isfinite(w)):
        raise InputError("needs six finite numbers FX FY FZ MX MY MZ", "wrench")
    if hover:
        w = w + np.array([0, 0, config.vehicle.hover_force_N, 0, 0, 0])
    sim = Simulator(config, vehicle)
    u = vehicle.allocate(w)
    initial = InitialState.hover_at(y=y0, rotor_forces=np.zeros(vehicle.n_rotors) if rotors_from_rest else None)
    result = sim.run(duration_s, initial=initial, commands=u, seed=seed)
    saturated = int(np.sum(np.abs(u) > vehicle.K_F_N))
    result.info.update(wrench_body=w.tolist(), rotor_commands_N=u.tolist(), saturated_rotors=saturated)
    return result


def still_blade(config: Config, *, disturbance: float = 0.0) -> Config:
    """A still blade (z_ref = 0, as in §3.5.1 and §5.3), ground/ceiling effect on, torques x ``disturbance``."""
    if disturbance < 0:
        raise InputError(f"must be >= 0 (got {disturbance:g})", "disturbance")
    return dataclasses.replace(
        config,
        blade=dataclasses.replace(config.blade, deflection_x_m=0.0, deflection_z_m=0.0),
        ground_effect=dataclasses.replace(config.ground_effect, enabled=True),
        disturbance=dataclasses.replace(config.disturbance, multiplier=disturbance),
    )


#: Fig. 3.16 set-up: from y = 24.2 m, hover plus a small constant force along y that reaches the
#: effect zone (y = 24.79 m for the thesis walls) after about 18 s, as in the figure.
GROUND_EFFECT_DEMO = {"y0": 24.2, "force_y_N": 0.018, "duration_s": 40.0}


def ground_effect_demo(config: Config, vehicle: VehicleModel, seed: int = 0) -> tuple[SimResult, dict]:
    """Run Fig. 3.16 and summarise when the effect starts and how the flight ends."""
    cfg = still_blade(config)
    d = GROUND_EFFECT_DEMO
    result = run_openloop(
        cfg, vehicle, (0, d["force_y_N"], 0, 0, 0, 0), duration_s=d["duration_s"], y0=d["y0"], seed=seed
    )
    on = np.flatnonzero(np.abs(result.f_ext_z) > 1e-9)
    summary = {
        "effect_start_time_s": float(result.t[on[0]]) if on.size else None,
        "effect_start_y_m": float(result.x[on[0], 4]) if on.size else None,
        "thrust_before_N": float(result.thrust_z[1]),
        "thrust_max_N": float(np.max(result.thrust_z + result.f_ext_z)),
        "collided": result.collided,
        "events": [e.to_dict() for e in result.events],
    }
    return result, summary

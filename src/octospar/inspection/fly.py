"""Flying an inspection mission in closed loop, its metrics per leg, and its folder.

The mission's config is its ``base`` with the scenario's blade and torques (:func:`scenario_config`)
and the mission's obstacles added to the geometry's. The planner's reference
(:func:`~octospar.inspection.plan.plan`) is checked against the rotors first
(:func:`~octospar.inspection.attainable.check`), then flown by the configured loop. The flight ends
``completed`` when it flew to its end without touching a wall or an obstacle and, over its last second
(or the whole hover home, if shorter), the vehicle stayed within ``home_tolerance_m`` of where it
started at a mean speed below ``hover_speed_m_s`` (one sample's speed is noise); else
``collided``, ``diverged``, ``not home`` or ``unattainable`` (the check failed; nothing flew).

Metrics per leg and for the whole mission: the minimum clearance to walls and obstacles [m] (and, for
the whole, to the obstacles alone), the peak
position error from the reference [m], the peak attitude error [deg] (the angle between the attitude
and the reference's), the time [s] and the rotor energy [J] (the mechanical power Q ω of the HQ 5045
thrust-stand log, at each rotor's force, integrated).
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from octospar.design import vehicle_of
from octospar.environment import clearances
from octospar.environment.hull import hull_of
from octospar.errors import InputError
from octospar.inspection.attainable import Attainability, check
from octospar.inspection.plan import plan
from octospar.inspection.spec import MissionSpec
from octospar.inspection.trajectory import MissionTrajectory
from octospar.loop import ClosedLoop
from octospar.model.layout import STATE
from octospar.model.vehicle import VehicleModel
from octospar.params import Config, from_dict, to_dict, to_yaml
from octospar.sim.result import EndReason, SimResult
from octospar.sim.simulator import InitialState, Simulator
from octospar.studies.campaign.runs import base_layers, layered_config
from octospar.studies.campaign.spec import geometry_layer
from octospar.studies.flights import scenario_config

if TYPE_CHECKING:
    from octospar.inspection.coverage import Coverage
    from octospar.rotors.thrust_stand import ThrustStandData


def mission_config(spec: MissionSpec, base_dir: Path = Path("."), source: str = "mission",
                   base: Config | None = None) -> Config:  # fmt: skip
    """The config a mission flies: its base (or ``base``, in its place), the scenario's blade and torques,
    its obstacles added.

    Raises
    ------
    InputError
        The base or the geometry file is invalid (naming the field).
    """
    if base is None:
        name, layers = base_layers(spec, base_dir, source)
    else:
        name, layers = "octospar", [(f"{source}: base", to_dict(base))]  # a full config: the preset adds nothing
    flight, own = geometry_layer({"geometry": spec.geometry}, base_dir)
    if own is not None:
        layers.append((f"{source}: geometry", own))
    cfg = from_dict(layered_config(name, layers, source))
    cfg = scenario_config(cfg, spec.scenario, disturbance=spec.disturbance, geometry=flight["geometry"])
    return dataclasses.replace(
        cfg, blade=dataclasses.replace(cfg.blade, obstacles=cfg.blade.obstacles + spec.obstacles)
    )


@lru_cache(maxsize=1)
def _hq5045() -> ThrustStandData:
    from octospar.rotors.thrust_stand import read_thrust_stand_csv

    with resources.as_file(resources.files("octospar") / "data" / "rotors" / "hq-5045.csv") as path:
        return read_thrust_stand_csv(path)


def rotor_power_W(forces_N: np.ndarray) -> np.ndarray:
    """Mechanical power of each rotor at its force (the HQ 5045 log, :meth:`ThrustStandData.power_W`) [W]."""
    return _hq5045().power_W(forces_N)


@dataclass
class InspectionFlight:
    """A flown (or refused) mission: its reference, result, metrics per leg and for the whole, coverage."""

    spec: MissionSpec
    config: Config
    vehicle: VehicleModel
    trajectory: MissionTrajectory
    attainability: Attainability
    result: SimResult | None
    legs: list[dict[str, Any]]
    metrics: dict[str, Any]
    coverage: Coverage | None

    def save(self, folder: str | Path) -> Path:
        """Write the flight (a flight folder ``octospar replay`` reads) and ``inspection.json``; returns it."""
        return save_inspection(self, Path(folder))


def _angle_deg(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    dot = np.clip(np.abs(np.sum(q * q_ref, axis=-1)), 0.0, 1.0)
    return np.degrees(2 * np.arccos(dot))


def _leg_metrics(traj: MissionTrajectory, r: SimResult, clear: np.ndarray, err: np.ndarray, att: np.ndarray,
                 power: np.ndarray) -> list[dict[str, Any]]:  # fmt: skip
    out = []
    dt = np.diff(r.t, prepend=r.t[0])
    for leg in traj.legs:
        k = (r.t >= leg.t0_s) & (r.t < leg.t1_s)
        flown = bool(k.any())
        out.append({"kind": leg.kind, "name": leg.name, "t0_s": leg.t0_s, "t1_s": leg.t1_s, "station": leg.station,
                    "flown": flown, "time_s": float(dt[k].sum()),
                    "min_clearance_m": float(clear[k].min()) if flown else None,
                    "peak_pos_error_m": float(err[k].max()) if flown else None,
                    "peak_attitude_error_deg": float(att[k].max()) if flown else None,
                    "energy_J": float((power[k] * dt[k]).sum())})  # fmt: skip
    return out


#: the end of the hover home that judges "back at the start and hovers" (at most the hover) [s]
SETTLE_S = 1.0


def _status(spec: MissionSpec, r: SimResult, traj: MissionTrajectory) -> str:
    if r.end_reason is EndReason.COLLISION:
        return "collided"
    if r.end_reason is not EndReason.COMPLETED:
        return "diverged"
    last = r.t >= r.t[-1] - min(SETTLE_S, spec.hover_s)  # one sample's speed is noise: the mean judges
    p, v = r.x[last][:, STATE.slice("p")], r.x[last][:, STATE.slice("v")]
    home = np.linalg.norm(p - traj.position(r.t[-1]), axis=1).max() <= spec.home_tolerance_m
    still = np.linalg.norm(v, axis=1).mean() <= spec.hover_speed_m_s
    return "completed" if home and still else "not home"


def mission_vehicle(spec: MissionSpec, config: Config, base_dir: Path = Path(".")) -> VehicleModel:
    """The vehicle a mission flies: its ``vehicle`` file, else the config's design.

    Parameters
    ----------
    spec
        The mission (:func:`~octospar.inspection.spec.load_mission` makes its ``vehicle`` absolute).
    config
        The mission's config (:func:`mission_config`).
    base_dir
        What a relative ``vehicle`` is relative to (a spec given as a mapping).

    Raises
    ------
    InputError
        A vehicle file that cannot be read, naming it.
    """
    if spec.vehicle is None:
        return vehicle_of(config)
    return VehicleModel.load(base_dir / spec.vehicle)


def fly_inspection(spec: MissionSpec, *, base_dir: Path = Path("."), seed: int | None = None,
                   config: Config | None = None, vehicle: VehicleModel | None = None, progress=None,
                   with_coverage: bool = True) -> InspectionFlight:  # fmt: skip
    """Plan, check and fly a mission.

    Parameters
    ----------
    spec
        The mission (:func:`~octospar.inspection.spec.load_mission`).
    base_dir
        What the spec's files are relative to (its folder).
    seed
        The flight's seed (default the spec's).
    config, vehicle
        The config (default :func:`mission_config`) and vehicle (default :func:`mission_vehicle`) flown.
    with_coverage
        Compute the camera's coverage (a campaign's runs may skip it).

    Raises
    ------
    InputError
        The spec cannot be planned (a station beyond the geometry or too narrow, no path past the
        obstacles), naming the field.
    """
    cfg = mission_config(spec, base_dir) if config is None else config
    vehicle = mission_vehicle(spec, cfg, base_dir) if vehicle is None else vehicle
    traj = plan(cfg.blade, spec, hull_of(cfg))
    reach = check(cfg, vehicle, traj, spec.limits.tilt_deg)
    seed = spec.seed if seed is None else seed
    deepest = max(s.depth_m for s in spec.stations)
    base = {"name": spec.name, "seed": seed, "scenario": spec.scenario, "disturbance": spec.disturbance,
            "geometry": cfg.blade.geometry, "planned_duration_s": traj.duration_s,
            "deepest_station_m": deepest, "rotor_margin_N": reach.margin_N}  # fmt: skip
    if reach.margin_N < 0:
        metrics = {**base, "status": "unattainable", "completed": False, "unattainable_at_s": reach.time_s}
        return InspectionFlight(spec, cfg, vehicle, traj, reach, None, [], metrics, None)
    loop = ClosedLoop(cfg, vehicle, traj)
    wall0 = time.perf_counter()
    r = Simulator(cfg, vehicle).run(traj.duration_s, initial=InitialState.hover_at(), controller=loop, seed=seed,
                                    progress=progress, control_period_s=loop.tick_s)  # fmt: skip
    wall = time.perf_counter() - wall0
    r.events = sorted(r.events + loop.events, key=lambda e: e.time_s)
    r.extra.update(**loop.recorder.arrays(), ref_p=traj.position(r.t))
    p, q = r.x[:, STATE.slice("p")], r.x[:, STATE.slice("q")]
    gaps = clearances(cfg.blade, r.t, p[:, 0], p[:, 1], p[:, 2], q.T, hull_of(cfg))
    clear = np.min(np.vstack(list(gaps.values())), axis=0)
    solid = [g for name, g in gaps.items() if name.startswith("obstacle")]
    err = np.linalg.norm(p - r.extra["ref_p"], axis=1)
    att = _angle_deg(q, traj.attitude(r.t))
    power = rotor_power_W(r.rotor_forces).sum(axis=1)
    legs = _leg_metrics(traj, r, clear, err, att, power)
    status = _status(spec, r, traj)
    if with_coverage:
        from octospar.inspection.coverage import coverage
    cov = coverage(cfg.blade, spec.camera, r.t, p, q, (0.0, deepest)) if with_coverage else None
    hit = next((e for e in r.events if e.kind.value == "collision"), None)
    metrics = {**base, "status": status, "completed": status == "completed", "end_reason": r.end_reason.value,
               "collision": None if hit is None else {"time_s": hit.time_s, **hit.data},
               "deepest_m": float(p[:, 1].max()), "min_clearance_m": float(clear.min()),
               "min_obstacle_clearance_m": float(np.min(solid)) if solid else None,
               "peak_pos_error_m": float(err[r.t >= spec.start_s].max()) if r.t[-1] >= spec.start_s else 0.0,
               "peak_attitude_error_deg": float(att.max()), "time_s": float(r.t[-1]),
               "energy_J": float(sum(leg["energy_J"] for leg in legs)),
               "coverage_fraction": None if cov is None else cov.fraction,
               "wall_time_s": wall, "realtime_factor": float(r.t[-1] / wall) if wall > 0 else None,
               "mpc_pose": loop.controller.summary().get("mpc_pose", {})}  # fmt: skip
    return InspectionFlight(spec, cfg, vehicle, traj, reach, r, legs, metrics, cov)


def save_inspection(flight: InspectionFlight, folder: Path) -> Path:
    """Write a flown mission's folder: the time series, ``metrics.json``, ``config.yaml``,
    ``vehicle.json``, ``flight.json``, the spec (``mission.yaml``) and ``inspection.json``."""
    if flight.result is None:
        raise InputError(f"{flight.spec.name}: nothing flew ({flight.metrics['status']})")
    folder.mkdir(parents=True, exist_ok=True)
    flight.result.save(folder, formats=("npz",))
    traj, spec = flight.trajectory, flight.spec
    stations = []
    for leg in traj.legs:
        if leg.kind == "hold" and leg.station is not None:
            mid = (leg.t0_s + leg.t1_s) / 2
            stations.append({"index": leg.station + 1, "depth_m": leg.s0_m, "point_m": traj.position(mid).tolist(),
                             "look": spec.stations[leg.station].look})  # fmt: skip
    t = np.arange(0.0, traj.duration_s + 1e-9, 0.1)
    doc = {"name": spec.name, "stations": stations, "legs": flight.legs,
           "coverage": None if flight.coverage is None else flight.coverage.to_dict(),
           "camera": spec.camera.model_dump(), "planned": {"t": t.round(3).tolist(), "p": traj.position(t).round(4).tolist()},
           "metrics": flight.metrics, "attainability": flight.attainability.to_dict()}  # fmt: skip
    flight_spec = {"scenario": spec.scenario, "disturbance": spec.disturbance, "geometry": flight.config.blade.geometry,
                   "seed": flight.metrics["seed"], "duration_s": traj.duration_s, "own_blocks": {}, "inspection": True}  # fmt: skip
    files = {"metrics.json": json.dumps(flight.metrics, indent=2, default=float),
             "inspection.json": json.dumps(doc, default=float), "flight.json": json.dumps(flight_spec, indent=2),
             "config.yaml": to_yaml(flight.config),
             "mission.yaml": json.dumps(spec.model_dump(mode="json", by_alias=True), indent=2)}  # fmt: skip
    for name, text in files.items():
        (folder / name).write_text(text, encoding="utf-8")
    flight.vehicle.save(folder / "vehicle.json")
    return folder


def refly_inspection(folder: str | Path, progress=None) -> InspectionFlight:
    """Fly a saved mission folder again from its files alone (the spec, config, vehicle and seed).

    Raises
    ------
    InputError
        A file is missing or malformed.
    """
    from octospar.inspection.spec import parse_mission
    from octospar.params import load_config

    folder = Path(folder)
    for name in ("mission.yaml", "config.yaml", "vehicle.json", "flight.json"):
        if not (folder / name).is_file():
            raise InputError(f"{folder}: not a mission folder ({name} missing)")
    try:
        seed = int(json.loads((folder / "flight.json").read_text(encoding="utf-8"))["seed"])
        spec = parse_mission(
            json.loads((folder / "mission.yaml").read_text(encoding="utf-8")), str(folder / "mission.yaml")
        )
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{folder}: malformed ({exc})") from None
    cfg, vehicle = load_config(folder / "config.yaml"), VehicleModel.load(folder / "vehicle.json")
    return fly_inspection(spec, config=cfg, vehicle=vehicle, seed=seed, progress=progress)

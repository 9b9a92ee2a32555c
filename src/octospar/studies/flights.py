"""The thesis's closed-loop flights (§7.4) and their metrics (defined in ``docs/guides/fly.md#metrics``).

Scenarios: ``stabilization`` (hover at the origin), ``normal`` (wind 5 m/s: 1.0 m / -0.3 m of
deflection, 0.3495 Hz, 1.5 m/s into the blade) and ``worst-case`` (wind 12 m/s: 6 m / -0.8 m,
0.699 Hz, 1 m/s), each with the random torques x10 or x30 (Table 7.7), in a geometry: ``thesis``,
``spar``, ``duct``, ``pipe`` or a geometry file (:mod:`octospar.environment.geometries`). Ground/ceiling
effect is on in all of them.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from octospar.design import vehicle_of
from octospar.environment import carry_geometry, centre_line, geometry_of, use_geometry
from octospar.errors import InputError
from octospar.loop import ClosedLoop, Reference
from octospar.model.layout import STATE
from octospar.model.quaternion import error as quat_error
from octospar.model.vehicle import VehicleModel
from octospar.params import Config, load_config, to_yaml
from octospar.sim.events import EventKind
from octospar.sim.result import SimResult
from octospar.sim.simulator import InitialState, Simulator


@dataclass(frozen=True)
class Scenario:
    """Blade motion and travel speed of a §7.4 flight, with the thesis's result for comparison."""

    deflection_x_m: float
    deflection_z_m: float
    frequency_hz: float
    speed_y_m_s: float
    thesis: dict


SCENARIOS = {
    "stabilization": Scenario(0.0, 0.0, 0.699, 0.0, {
        10: {"pos_dev_m": 0.06, "peak_q_error": 0.1}, 30: {"pos_dev_m": 0.2, "peak_q_error": 0.4}}),
    "normal": Scenario(1.0, -0.3, 0.3495, 1.5, {
        10: {"distance_m": 45, "collision_time_s": 33, "peak_q_error": 0.12},
        30: {"distance_m": 39, "collision_time_s": 30, "peak_q_error": 0.35}}),
    "worst-case": Scenario(6.0, -0.8, 0.699, 1.0, {
        10: {"distance_m": 30, "collision_time_s": 31, "peak_q_error": 0.15},
        30: {"distance_m": 24, "collision_time_s": 26, "peak_q_error": 0.3}}),
}  # fmt: skip


def scenario_config(config: Config, name: str, *, disturbance: float, geometry: str | Path | None = None) -> Config:
    """``config`` with the scenario's blade, the torque multiplier and the ground effect on.

    ``geometry`` is a built-in's name, a geometry file or None (the config's); where the geometry sets
    the blade's motion (a still lab pipe), that replaces the scenario's.
    """
    if name not in SCENARIOS:
        raise InputError(f"unknown scenario {name!r}; choose one of: {', '.join(SCENARIOS)}")
    if disturbance < 0:
        raise InputError(f"must be >= 0 (got {disturbance:g})", "disturbance")
    s = SCENARIOS[name]
    blade = use_geometry(config.blade, geometry)
    own = geometry_of(blade).motion
    motion = {k: getattr(s, k) if own is None or getattr(own, k) is None else getattr(own, k)
              for k in ("deflection_x_m", "deflection_z_m", "frequency_hz")}  # fmt: skip
    blade = dataclasses.replace(blade, **motion)
    return dataclasses.replace(
        config,
        blade=blade,
        disturbance=dataclasses.replace(config.disturbance, multiplier=disturbance),
        ground_effect=dataclasses.replace(config.ground_effect, enabled=True),
    )


@dataclass
class Flight:
    """A closed-loop flight: its result, its loop (blocks, recorder), reference and metrics, and what
    flew it (the config as given, the vehicle, the flight time), so that :meth:`save` can write a folder
    that ``octospar replay`` and ``octospar refly`` read."""

    scenario: str
    result: SimResult
    loop: ClosedLoop
    reference: Reference
    metrics: dict
    summary: FlightMetrics
    config: Config | None = None
    vehicle: VehicleModel | None = None
    duration_s: float = 0.0

    def save(self, folder: str | Path, *, formats: tuple[str, ...] = ("npz",)) -> Path:
        """Write the flight's time series, metrics, config, vehicle and settings into ``folder``; returns it.

        Parameters
        ----------
        formats
            Time-series formats: any of ``npz`` (what replay and refly read), ``csv``, ``mat``.
        """
        if self.config is None or self.vehicle is None:
            raise ValueError("this Flight does not know its config and vehicle (fly it with octospar.fly)")
        folder = Path(folder)
        save_flight(self, folder, self.config, self.vehicle, duration_s=self.duration_s, formats=formats)
        return folder


def fly(config: Config, name: str, *, disturbance: float = 10.0, geometry: str | None = None, seed: int = 0,
        duration_s: float = 60.0, progress=None, vehicle: VehicleModel | None = None,
        instrument=None, blocks: dict[str, Any] | None = None) -> Flight:  # fmt: skip
    """Fly a scenario in closed loop and compute its metrics.

    Parameters
    ----------
    vehicle
        The vehicle flown; by default the one the design stage finds for ``config``.
    instrument
        Optional callable(loop) run before the flight (e.g. to wrap a solver and record its problems).
    blocks
        Blocks of one's own by slot (:class:`~octospar.loop.ClosedLoop`'s ``blocks``).
    """
    if duration_s <= 0:
        raise InputError(f"must be > 0 s (got {duration_s:g})", "duration_s")
    cfg = scenario_config(config, name, disturbance=disturbance, geometry=geometry)
    s = SCENARIOS[name]
    r = cfg.reference
    reference = Reference(cfg.blade, s.speed_y_m_s, r.start_time_s, r.follow, r.velocity)
    vehicle = vehicle_of(cfg) if vehicle is None else vehicle
    loop = ClosedLoop(cfg, vehicle, reference, blocks)
    if instrument is not None:
        instrument(loop)
    sim = Simulator(cfg, vehicle)
    wall0 = time.perf_counter()
    result = sim.run(duration_s, initial=InitialState.hover_at(), controller=loop, seed=seed,
                     progress=progress, control_period_s=loop.tick_s)  # fmt: skip
    wall = time.perf_counter() - wall0
    assert isinstance(loop.trajectory, Reference)  # the reference as flown: its ramp waited through drop-outs
    reference = loop.trajectory
    result.events = sorted(result.events + loop.events, key=lambda e: e.time_s)
    result.extra.update(**loop.recorder.arrays(), ref_p=reference.position(result.t))
    summary = flight_metrics(cfg, result, reference, loop)
    summary.scenario, summary.disturbance, summary.seed = name, disturbance, seed
    summary.wall_time_s = wall
    summary.realtime_factor = float(result.t[-1] / wall) if wall > 0 else None
    summary.thesis = s.thesis.get(int(disturbance))
    summary.own_blocks = {slot: _qualified(b) for slot, b in (blocks or {}).items()}
    return Flight(name, result, loop, reference, summary.to_dict(), summary, config, vehicle, duration_s)


def _qualified(block: Any) -> str:
    """``module.QualName`` of a block of one's own (of its class, for an object)."""
    kind = block if isinstance(block, type) or callable(block) and hasattr(block, "__qualname__") else type(block)
    return f"{kind.__module__}.{kind.__qualname__}"


def _own_blocks(names: dict[str, str], folder: Path) -> dict[str, Any]:
    """The blocks of one's own a saved flight names, imported again (``module.QualName``)."""
    import importlib

    out = {}
    for slot, name in names.items():
        module, _, qualname = name.rpartition(".")
        try:
            obj: Any = importlib.import_module(module)
            for part in qualname.split("."):
                obj = getattr(obj, part)
        except (ImportError, AttributeError):
            raise InputError(f"{folder}: flown with a {slot} of one's own, {name}, which cannot be imported here; "
                             f"refly it from Python with octospar.fly(..., {slot}=...)") from None  # fmt: skip
        out[slot] = obj
    return out


@dataclass
class FlightMetrics:
    """The metrics of a flight (defined in ``docs/guides/fly.md#metrics``), and the thesis's own quantities beside ours.

    ``peak_pos_error_m`` is the norm of the true position error (ours); §7.4.1 quotes the
    per-axis peak of the *estimated* position's deviation, ``peak_est_axis_error_m``.
    """

    end_reason: str
    collided: bool
    collision_time_s: float | None
    distance_m: float
    peak_q_error: float
    rms_q_error: float
    peak_pos_error_m: float
    rms_pos_error_m: float
    peak_est_axis_error_m: float
    sse: float
    rotor_sign_changes: int
    slow_reversal_rotor_s: float
    allocator: dict
    mpc_att: dict
    mpc_pos: dict
    mpc_pose: dict
    torque_bound_Nm: float | None
    force_bound_dev_N: float | None
    sim_time_s: float
    geometry: str
    events: list
    fault_time_s: float | None = None
    fault_detection_time_s: float | None = None
    fault_detected_rotor: int | None = None
    fault_detected_at_s: float | None = None
    peak_pos_error_after_fault_m: float | None = None
    scenario: str = ""
    disturbance: float = 0.0
    seed: int = 0
    wall_time_s: float = 0.0
    realtime_factor: float | None = None
    thesis: dict | None = None
    own_blocks: dict = dataclasses.field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready metrics (the keys of ``metrics.json``)."""
        d = dataclasses.asdict(self)
        d["saturations"] = self.allocator.get("saturations")
        return d


def _reference_at(cfg: Config, reference: Reference, t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """p_ref of the position-error metrics: the ramp in y, the centre line at the vehicle's own depth in x and z."""
    p_ref = reference.position(t)
    cx, cz = centre_line(cfg.blade, y, t)
    p_ref[:, 0] = np.where(t >= reference.t_wait_s, cx, 0.0)
    p_ref[:, 2] = np.where(t >= reference.t_wait_s, cz, 0.0)
    return p_ref


def flight_metrics(cfg: Config, r: SimResult, reference: Reference, loop: ClosedLoop) -> FlightMetrics:
    """The metrics of a finished flight."""
    t, x = r.t, r.x
    q_err = quat_error(x[:, STATE.slice("q")], np.array([1.0, 0, 0, 0]))
    after = t >= 1.0
    p = x[:, STATE.slice("p")]
    pos_err = np.linalg.norm(p - _reference_at(cfg, reference, t, p[:, 1]), axis=1)[after]
    est_t, est_p = r.extra["est_t"], r.extra["est_pq"][:, :3]
    est_after = est_t >= 1.0
    est_err = np.abs(est_p - _reference_at(cfg, reference, est_t, est_p[:, 1]))[est_after]
    hit = r.first(EventKind.COLLISION)
    assert r.since_reversal is not None  # the simulator always records it
    slow = r.since_reversal < cfg.rotor.reversal_duration_s
    dt = cfg.simulation.dt_s
    ctrl = loop.controller.summary()
    fault, found = r.first(EventKind.ROTOR_FAULT), r.first(EventKind.FAULT_DETECTED)
    err_after = (
        np.linalg.norm(p - _reference_at(cfg, reference, t, p[:, 1]), axis=1)[t >= fault.time_s] if fault else None
    )
    return FlightMetrics(
        end_reason=r.end_reason.value,
        collided=hit is not None,
        collision_time_s=hit.time_s if hit else None,
        distance_m=float(np.max(p[:, 1])),
        peak_q_error=float(np.max(np.abs(q_err))),
        rms_q_error=float(np.sqrt(np.mean(np.sum(q_err**2, axis=1)))),
        peak_pos_error_m=float(pos_err.max()) if pos_err.size else 0.0,
        rms_pos_error_m=float(np.sqrt(np.mean(pos_err**2))) if pos_err.size else 0.0,
        peak_est_axis_error_m=float(est_err.max()) if est_err.size else 0.0,
        sse=float(np.sum(q_err**2)),
        rotor_sign_changes=r.rotor_sign_changes(),
        slow_reversal_rotor_s=float(slow[1:].sum() * dt),
        allocator=loop.allocator.summary(),
        mpc_att=ctrl.get("mpc_att", {}),
        mpc_pos=ctrl.get("mpc_pos", {}),
        mpc_pose=ctrl.get("mpc_pose", {}),
        torque_bound_Nm=ctrl.get("torque_bound_Nm"),
        force_bound_dev_N=ctrl.get("force_bound_dev_N"),
        sim_time_s=float(t[-1]),
        geometry=cfg.blade.geometry,
        events=[e.to_dict() for e in r.events],
        fault_time_s=fault.time_s if fault else None,
        fault_detection_time_s=found.time_s - fault.time_s
        if fault and found and found.time_s >= fault.time_s
        else None,
        fault_detected_at_s=found.time_s if found else None,
        fault_detected_rotor=int(found.data["rotor"]) if found else None,
        peak_pos_error_after_fault_m=float(err_after.max()) if err_after is not None and err_after.size else None,
    )


#: what a flight folder needs to be flown again
RUN_FILES = ("config.yaml", "vehicle.json", "flight.json")


def save_flight(flight: Flight, folder: Path, config: Config, vehicle: VehicleModel, *, duration_s: float,
                formats: tuple[str, ...] = ("npz", "csv", "mat"), every: int = 1) -> list[Path]:  # fmt: skip
    """Write a flight's time series, metrics, and the config, vehicle and settings that re-fly it."""
    folder = Path(folder)
    # the geometry as flown goes into config.yaml (a geometry file's sections too): the folder flies without it
    config = dataclasses.replace(config, blade=carry_geometry(config.blade, flight.reference.blade))
    paths = flight.result.save(folder, formats=formats, every=every)
    m = flight.summary
    spec = {"scenario": m.scenario, "disturbance": m.disturbance, "geometry": m.geometry, "seed": m.seed,
            "duration_s": duration_s, "own_blocks": m.own_blocks}  # fmt: skip
    for name, text in (("metrics.json", json.dumps(flight.metrics, indent=2, default=float)),
                       ("config.yaml", to_yaml(config)), ("flight.json", json.dumps(spec, indent=2))):  # fmt: skip
        (folder / name).write_text(text, encoding="utf-8")
        paths.append(folder / name)
    paths.append(vehicle.save(folder / "vehicle.json"))
    return paths


def read_flight_folder(folder: Path) -> tuple[Config, VehicleModel, str, dict[str, Any]]:
    """What a saved flight was flown with: the config, the vehicle, the scenario and :func:`fly`'s
    keyword arguments (disturbance, geometry, seed, duration_s; ``own_blocks``, the ``module.QualName`` of
    each block of one's own it was flown with, where there were any).

    Raises
    ------
    InputError
        A file is missing or malformed.
    """
    folder = Path(folder)
    for name in RUN_FILES:
        if not (folder / name).is_file():
            raise InputError(f"{folder}: not a flight folder ({name} missing)")
    try:
        spec = json.loads((folder / "flight.json").read_text(encoding="utf-8"))
        args: dict[str, Any] = dict(disturbance=float(spec["disturbance"]), geometry=str(spec["geometry"]),
                                    seed=int(spec["seed"]), duration_s=float(spec["duration_s"]))  # fmt: skip
        scenario = str(spec["scenario"])
        own = {str(k): str(v) for k, v in dict(spec.get("own_blocks") or {}).items()}
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{folder / 'flight.json'}: malformed ({exc})") from None
    if own:
        args["own_blocks"] = own
    return load_config(folder / "config.yaml"), VehicleModel.load(folder / "vehicle.json"), scenario, args


def refly(folder: Path, progress=None) -> Flight:
    """Fly a saved flight again from its folder alone (config, vehicle, scenario, seed).

    Raises
    ------
    InputError
        A file is missing or malformed.
    """
    cfg, vehicle, scenario, args = read_flight_folder(folder)
    own = args.pop("own_blocks", None)
    blocks = _own_blocks(own, Path(folder)) if own else None
    return fly(cfg, scenario, vehicle=vehicle, progress=progress, blocks=blocks, **args)

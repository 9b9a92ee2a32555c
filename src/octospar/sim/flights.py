"""The thesis's closed-loop flights (§7.4, SPEC.md §3) and their metrics.

Scenarios: ``stabilization`` (hover at the origin), ``normal`` (wind 5 m/s: 1.0 m / -0.3 m of
deflection, 0.3495 Hz, 1.5 m/s into the blade) and ``worst-case`` (wind 12 m/s: 6 m / -0.8 m,
0.699 Hz, 1 m/s), each with the random torques x10 or x30 (Table 7.7) and geometry ``thesis`` or
``spar``. Ground/ceiling effect is on in all of them.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from octospar.control.flight import FlightController, control_period
from octospar.control.reference import Reference
from octospar.environment import centre_line
from octospar.errors import InputError
from octospar.model.quaternion import error as quat_error
from octospar.params import Config
from octospar.sim.result import SimResult
from octospar.sim.simulator import InitialState, Simulator, vehicle_cam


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


def scenario_config(config: Config, name: str, *, disturbance: float, geometry: str | None = None) -> Config:
    """``config`` with the scenario's blade, the torque multiplier and the ground effect on."""
    if name not in SCENARIOS:
        raise InputError(f"unknown scenario {name!r}; choose one of: {', '.join(SCENARIOS)}")
    if disturbance < 0:
        raise InputError(f"--disturbance: must be >= 0 (got {disturbance:g})")
    if geometry not in (None, "thesis", "spar"):
        raise InputError(f"--geometry: must be thesis or spar (got {geometry!r})")
    s = SCENARIOS[name]
    blade = dataclasses.replace(config.blade, deflection_x_m=s.deflection_x_m, deflection_z_m=s.deflection_z_m,
                                frequency_hz=s.frequency_hz, geometry=geometry or config.blade.geometry)  # fmt: skip
    return dataclasses.replace(
        config,
        blade=blade,
        disturbance=dataclasses.replace(config.disturbance, multiplier=disturbance),
        ground_effect=dataclasses.replace(config.ground_effect, enabled=True),
    )


@dataclass
class Flight:
    """A closed-loop flight: its result, its controller (estimates, MPC statistics) and metrics."""

    scenario: str
    result: SimResult
    controller: FlightController
    reference: Reference
    metrics: dict


def fly(config: Config, name: str, *, disturbance: float = 10.0, geometry: str | None = None, seed: int = 0,
        duration_s: float = 60.0, progress=None, record_problems: bool = False) -> Flight:  # fmt: skip
    """Fly a scenario in closed loop and compute its metrics.

    ``record_problems`` keeps every attitude OCP's parameters and warm start on
    ``flight.controller.att.horizon.record`` (for the SLSQP comparison of the benchmark).
    """
    if duration_s <= 0:
        raise InputError(f"--duration: must be > 0 s (got {duration_s:g})")
    cfg = scenario_config(config, name, disturbance=disturbance, geometry=geometry)
    s = SCENARIOS[name]
    reference = Reference(cfg.blade, s.speed_y_m_s, cfg.blade.phase_time_s)
    cam = vehicle_cam(cfg.vehicle, cfg.rotor, cfg.design)
    controller = FlightController(cfg, cam, reference)
    if record_problems:
        controller.att.horizon.record = []
    sim = Simulator(cfg, cam)
    wall0 = time.perf_counter()
    result = sim.run(duration_s, initial=InitialState.hover_at(), controller=controller, seed=seed,
                     progress=progress, control_period_s=control_period(cfg))  # fmt: skip
    wall = time.perf_counter() - wall0
    result.events.extend(controller.events)
    result.extra.update(
        est_t=np.array(controller.log_t), est_pq=np.array(controller.log_est), est_f_ext_z=np.array(controller.log_f),
        wrench_cmd=np.array(controller.log_u), ref_p=reference.position(result.t),
    )  # fmt: skip
    m = flight_metrics(cfg, result, reference, controller)
    m.update(scenario=name, disturbance=disturbance, seed=seed, geometry=cfg.blade.geometry, wall_time_s=wall,
             realtime_factor=float(result.t[-1] / wall) if wall > 0 else None, thesis=s.thesis.get(int(disturbance)))
    return Flight(name, result, controller, reference, m)


def flight_metrics(cfg: Config, r: SimResult, reference: Reference, controller: FlightController) -> dict:
    """The metrics of SPEC.md §3 (definitions there)."""
    t, x = r.t, r.x
    q_err = quat_error(x[:, 9:13], np.array([1.0, 0, 0, 0]))
    p_ref = reference.position(t)
    cx, cz = centre_line(cfg.blade, x[:, 4], t)
    p_ref[:, 0] = np.where(t >= reference.t_wait_s, cx, 0.0)
    p_ref[:, 2] = np.where(t >= reference.t_wait_s, cz, 0.0)
    after = t >= 1.0
    pos_err = np.linalg.norm(x[:, 3:6] - p_ref, axis=1)[after]
    hit = next((e for e in r.events if e["type"] == "collision"), None)
    slow = r.since_reversal < cfg.rotor.reversal_duration_s
    dt = cfg.simulation.dt_s
    return {
        "collided": hit is not None,
        "collision_time_s": hit["time_s"] if hit else None,
        "distance_m": float(np.max(x[:, 4])),
        "peak_q_error": float(np.max(np.abs(q_err))),
        "rms_q_error": float(np.sqrt(np.mean(np.sum(q_err**2, axis=1)))),
        "peak_pos_error_m": float(pos_err.max()) if pos_err.size else 0.0,
        "rms_pos_error_m": float(np.sqrt(np.mean(pos_err**2))) if pos_err.size else 0.0,
        "sse": float(np.sum(q_err**2)),
        "rotor_sign_changes": r.rotor_sign_changes(),
        "slow_reversal_rotor_s": float(slow[1:].sum() * dt),
        "saturations": controller.alloc.saturations,
        "mpc_att": controller.att.horizon.stats.summary(),
        "mpc_pos": controller.pos.horizon.stats.summary(),
        "torque_bound_Nm": controller.att.horizon.solver.ub[0],
        "force_bound_dev_N": controller.bounds.force_dev_N,
        "sim_time_s": float(t[-1]),
        "events": r.events,
    }

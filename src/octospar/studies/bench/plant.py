"""Benchmark of the plant: a 60 s open-loop flight at 1 kHz."""

from __future__ import annotations

import dataclasses
import statistics
from typing import Any

from octospar.design import vehicle_of
from octospar.sim.openloop import run_openloop
from octospar.studies.bench.source import config_of


def plant_case(compiled: bool, repeats: int, config: str = "thesis") -> dict[str, Any]:
    """Rotor model, random torques (x1) and ground effect on, on ``config`` (a preset or a config file).

    Walls are off and the ground-effect factor capped so that the tumbling open-loop vehicle
    flies the whole minute (the cost of a step does not depend on these values).
    """
    cfg = config_of(config)
    cfg = dataclasses.replace(
        cfg,
        simulation=dataclasses.replace(cfg.simulation, compiled=compiled, collisions=False),
        ground_effect=dataclasses.replace(cfg.ground_effect, max_factor=2.0),
    )
    vehicle = vehicle_of(cfg)
    run_openloop(cfg, vehicle, (0,) * 6, duration_s=1.0, y0=24.0)  # build (and compile) once
    times, steps, r = [], 0, None
    for seed in range(repeats):
        r = run_openloop(cfg, vehicle, (0,) * 6, duration_s=60.0, y0=24.0, seed=seed)
        times.append(r.info["wall_time_s"])
        steps = len(r.t) - 1
    median = statistics.median(times)
    return {"flight_s": 60.0, "median_s": median, "repeats": repeats, "steps": steps,
            "compiled": r.info["compiled"] if r else None, "steps_per_s": steps / median}  # fmt: skip

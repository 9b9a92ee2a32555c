"""Benchmark of one UKF predict+update and one AKF step, compiled and numpy."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from octospar.design import vehicle_of
from octospar.estimation import AKF, UKF
from octospar.studies.bench.source import config_of


def filters_case(n: int, config: str = "thesis") -> dict[str, Any]:
    """Median step times [us] over ``n`` steps of the filters of ``config`` (a preset or a config file)."""
    cfg = config_of(config)
    vehicle = vehicle_of(cfg)
    rng = np.random.default_rng(0)
    out = {}
    for compiled in (True, False):
        x0 = np.array([0, 24.75, 0, 1, 0, 0, 0.0])
        ukf = UKF(cfg.ukf, cfg.vehicle, 0.01, x0, compiled=compiled)
        f = np.ones(vehicle.n_rotors)
        akf = AKF(cfg.akf, cfg.vehicle, cfg.rotor, vehicle.cam, 0.01, f0=f, compiled=compiled)
        v, w, F = rng.normal(size=(3, 3)) * 0.05
        F = F + np.array([0, 0.01, 8.25])
        z = x0 + rng.normal(size=7) * 0.02
        q = np.array([1.0, 0, 0, 0])
        tu, ta = [], []
        for _ in range(n):
            t0 = time.perf_counter()
            ukf.predict_update(v, w, F, z[:3], z[3:])  # what a flight's sample with a position fix does
            tu.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            akf.step(q, f, 0.0, 0.0)
            ta.append(time.perf_counter() - t0)
        key = "compiled" if compiled else "numpy"
        out[f"ukf_{key}_p50_us"] = float(np.median(tu) * 1e6)
        out[f"akf_{key}_p50_us"] = float(np.median(ta) * 1e6)
    return out

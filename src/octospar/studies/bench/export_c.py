"""Benchmark of the attitude NMPC exported as standalone C against the in-process Python step."""

from __future__ import annotations

import json
import math
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from octospar.control.cascade import CascadeController
from octospar.design import vehicle_of
from octospar.export import export_c
from octospar.export.c_code import DEMO_RETILT, DEMO_TILT_RAD, attitude_plant
from octospar.params import preset


def export_c_case(preset_name: str = "thesis", calls: int = 2000) -> dict[str, Any]:
    """Step times [us] of the exported C attitude controller (``example --bench``) and of
    :meth:`~octospar.control.attitude.AttitudeMPC.step` in Python, on the same states.

    Both run the example's demo loop: from a tilt of ``DEMO_TILT_RAD`` about x (again every
    ``DEMO_RETILT`` steps), the MPC's own prediction model as the plant; only the steps are timed.

    Parameters
    ----------
    preset_name
        The config preset exported and flown.
    calls
        Steps timed in each language.

    Returns
    -------
    dict
        ``c_p50_us``, ``c_p99_us``, ``python_p50_us``, ``python_p99_us`` (median and 99th percentile
        of one step [us]) and ``calls``.
    """
    cfg = preset(preset_name)
    with tempfile.TemporaryDirectory() as tmp:
        result = export_c("attitude", cfg, Path(tmp))
        if result.library is None:
            raise RuntimeError("the exported C needs `make` and `cc` on PATH")
        proc = subprocess.run([str(result.example), "--bench", str(calls)], capture_output=True, text=True, check=True)
        c = json.loads(proc.stdout.strip().splitlines()[-1])
    att = CascadeController(cfg.belief(), vehicle_of(cfg), cfg.attitude_mpc.sample_time_s).att
    plant = attitude_plant(cfg)
    times = np.empty(calls)
    w, q = np.zeros(3), np.zeros(4)
    for k in range(calls):
        if k % DEMO_RETILT == 0:
            w, q = np.zeros(3), np.array([math.cos(DEMO_TILT_RAD / 2), math.sin(DEMO_TILT_RAD / 2), 0.0, 0.0])
        t0 = time.perf_counter()
        att.step(w, q)
        times[k] = time.perf_counter() - t0
        w1, q1 = plant(w, q, att.m1)
        w, q = np.ravel(w1.full()), np.ravel(q1.full())
    us = times * 1e6
    return {"c_p50_us": c["p50_us"], "c_p99_us": c["p99_us"], "python_p50_us": float(np.median(us)),
            "python_p99_us": float(np.percentile(us, 99)), "calls": calls}  # fmt: skip


def export_pose_case(calls: int = 2000) -> dict[str, Any]:
    """Solve times [us] of the default preset's pose NMPC exported as C (``example --bench``: the demo problem
    solved ``calls`` times from its own warm start).

    Returns
    -------
    dict
        ``c_p50_us``, ``c_p99_us`` and ``calls``.
    """
    with tempfile.TemporaryDirectory() as tmp:
        result = export_c("pose", preset("octospar"), Path(tmp))
        if result.library is None:
            raise RuntimeError("the exported C needs `make` and `cc` on PATH")
        proc = subprocess.run([str(result.example), "--bench", str(calls)], capture_output=True, text=True, check=True)
        c = json.loads(proc.stdout.strip().splitlines()[-1])
    return {"c_p50_us": c["p50_us"], "c_p99_us": c["p99_us"], "calls": calls}

"""Missions flown many times: runs of a mission (or of one station of it) on the campaign machinery.

A mission campaign is a list of :class:`~octospar.studies.campaign.runs.Run`: run k flies seed
``spec.seed + k`` and, where the spec has a ``mismatch``, the k-th draw of each of its random axes
(common random numbers across depths). Runs are stored in ``results.sqlite`` as a campaign's are, so a
killed campaign resumes where it stopped and Dask flies them in parallel. A run succeeds when its
mission is ``completed``; its ``end_reason`` is the mission's status, so the campaign statistics
name why the others failed.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from octospar.inspection.spec import MissionSpec, Station
from octospar.params import from_dict
from octospar.studies.campaign import store
from octospar.studies.campaign.runner import describe, result_row
from octospar.studies.campaign.runs import Run, layered_config, nested, run_key, sample
from octospar.studies.campaign.spec import Draw

#: what every mission run keeps
KEPT = ("end_reason", "distance_m", "min_clearance_m", "min_obstacle_clearance_m", "peak_pos_error_m", "peak_attitude_error_deg", "time_s",
        "energy_J", "wall_time_s", "collision", "rotor_margin_N")  # fmt: skip


def draw(axis: str, spec: Draw, seed: int, k: int) -> Any:
    """The k-th value of a random axis, reproducible from the campaign's seed and the axis's name."""
    return sample(spec, np.random.default_rng([seed, zlib.crc32(axis.encode()), k]))


def to_depth(spec: MissionSpec, depth_m: float) -> MissionSpec:
    """The mission to one station at ``depth_m`` (the spec's last station's hold and look) and back."""
    last = spec.stations[-1]
    return spec.model_copy(update={"stations": [Station(depth_m=depth_m, hold_s=last.hold_s, look=last.look)]})


def mission_runs(spec: MissionSpec, config: dict[str, Any], runs: int, *, first: int = 0) -> list[Run]:
    """Runs ``first`` .. ``first + runs - 1`` of a mission over the spec's seeds and model mismatch.

    Parameters
    ----------
    config
        The mission's full config dict (:func:`~octospar.inspection.fly.mission_config`, as a dict).
    """
    mission = spec.model_dump(mode="json", by_alias=True)
    out = []
    for k in range(first, first + runs):
        drawn = {axis: draw(axis, d, spec.seed, k) for axis, d in spec.mismatch.items()}
        layers = [(f"mismatch.{axis}", nested(axis, v)) for axis, v in drawn.items()]
        cfg = layered_config(str(config.get("preset", "octospar")), [("mission", config), *layers], "mismatch")
        seed = spec.seed + k
        flight = {"mission": mission}
        out.append(Run(k, run_key(cfg, flight, seed), {"depth_m": spec.stations[-1].depth_m}, drawn, seed, flight,
                       cfg))  # fmt: skip
    return out


def execute_mission(run: Run, db: str, metrics: Sequence[str] = ()) -> dict[str, Any]:
    """Fly one mission run and store its row in ``db`` (the flight's exceptions become a failed run)."""
    from octospar.inspection.fly import fly_inspection
    from octospar.inspection.spec import parse_mission

    t0 = time.perf_counter()
    try:
        spec = parse_mission(run.flight["mission"])
        f = fly_inspection(spec, config=from_dict(run.config), seed=run.seed, with_coverage=False)
        m = {**f.metrics, "end_reason": f.metrics["status"], "distance_m": f.metrics.get("deepest_m")}
        row = result_row(run, metrics={k: m.get(k) for k in dict.fromkeys((*KEPT, *metrics))},
                         wall_s=time.perf_counter() - t0)  # fmt: skip
    except Exception as exc:
        row = result_row(run, error=describe(exc), wall_s=time.perf_counter() - t0)
    store.record(db, row)
    return row


def run_missions(runs: list[Run], folder: Path, *, workers: int | None = None, on_result=None):
    """Fly the runs without a result in ``folder`` (:func:`~octospar.studies.campaign.run_campaign`)."""
    from octospar.studies.campaign import run_campaign

    return run_campaign(runs, folder, workers=workers, run_fn=execute_mission, on_result=on_result)

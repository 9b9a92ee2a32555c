"""Stable, JSON-ready dictionaries of the pipeline's results (the ``--json`` output)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from octospar.design import DesignResult, FeasibilityRow, Refinement, SizingResult
from octospar.rotors import Candidate, Ranking


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def design_dict(result: DesignResult, refinement: Refinement | None = None) -> dict[str, Any]:
    """The ``design`` JSON object (normalised and real CAM, counts, hover forces, timing)."""
    out = {
        "cam": result.cam,
        "cam_real": result.cam_real,
        "directions": result.directions,
        "objective": result.objective,
        "condition_number": result.condition_number,
        "hover_forces_N": result.hover_forces_N,
        "hover_force_mean_N": float(np.mean(np.abs(result.hover_forces_N))),
        "candidates": result.counts.candidates,
        "feasible": result.counts.feasible,
        "rejected": {
            "rows": result.counts.rejected_rows,
            "condition": result.counts.rejected_condition,
            "hover": result.counts.rejected_hover,
        },
        "ties_at_best": result.counts.ties_at_best,
        "grid_index": list(result.grid_index),
        "elapsed_s": result.elapsed_s,
    }
    if refinement is not None:
        out["refinement"] = {
            "grid_objective": refinement.grid_objective,
            "objective": refinement.objective,
            "improved": refinement.improved,
            "message": refinement.message,
            "cam": refinement.result.cam,
            "condition_number": refinement.result.condition_number,
            "hover_forces_N": refinement.result.hover_forces_N,
        }
    return _plain(out)


def feasibility_list(rows: list[FeasibilityRow]) -> list[dict[str, float]]:
    """The ``feasibility`` JSON list (one object per angle)."""
    return [dataclasses.asdict(r) for r in rows]


def rotors_dict(candidates: list[Candidate], ranking: Ranking) -> dict[str, Any]:
    """The ``rotors`` JSON object: per-candidate fits and the chosen candidate."""
    items = []
    for c in candidates:
        item = {"id": c.id, "name": c.name, **dataclasses.asdict(c.fit)}
        item.update(
            motor_efficiency_pct=c.motor_efficiency_pct,
            total_efficiency_pct=c.total_efficiency_pct,
            printed_hover_rpm=c.printed_hover_rpm,
            printed_hover_rpm_matches=c.printed_hover_rpm_matches,
            rank_score=ranking.scores.get(c.id),
            ranks=ranking.ranks.get(c.id),
            details=c.details,
        )
        items.append(item)
    chosen = next(c for c in candidates if c.id == ranking.chosen)
    e4 = [c.id for c in candidates if c.printed_hover_rpm_matches is False]
    return _plain(
        {
            "hover_force_N": chosen.fit.hover_force_N,
            "candidates": items,
            "chosen": {"id": chosen.id, "name": chosen.name},
            "excluded": list(ranking.excluded),
            "e4_mismatched_hover_rpm": e4,
        }
    )


def sizing_dict(result: SizingResult) -> dict[str, Any]:
    """The ``sizing`` JSON object."""
    return _plain(dataclasses.asdict(result))

"""The Pareto front of a co-design study: ``pareto.md`` (a table) and ``pareto.png`` (two or three panels).

The front is the flown trials that passed every screen and that no other such trial dominates
(at least as far, as small an error after a rotor-out, as little hover power, as deep a mission where
the study has one, and better in one).
The base's design (trial 0) is listed beside it, marked, whether or not it is on the front.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import optuna
from optuna.trial import FrozenTrial, TrialState

from octospar.codesign.space import CONTINUOUS


def _values(t: FrozenTrial) -> tuple[float, ...]:
    """reach [m], rotor-out error [m], hover power [W] (and mission depth [m])."""
    return tuple(float(v) for v in t.values)


def _costs(values: list[tuple[float, ...]]) -> np.ndarray:
    """Every objective as a cost (smaller is better): reach and mission depth negated."""
    v = np.array(values, dtype=float).reshape(len(values), -1)
    v[:, 0] *= -1
    if v.shape[1] > 3:
        v[:, 3] *= -1
    return v


def point_row(t: FrozenTrial) -> dict:
    """A trial's point for a table: a free point's means of c and b beside its D_max and rotor."""
    return {**(t.user_attrs.get("means") or {}), **t.user_attrs.get("point", {})}


def flown(study: optuna.Study) -> list[FrozenTrial]:
    """The complete trials (flown, every objective known), without the twins that took a flown point's numbers
    and the screened trials told as infeasible (``screens.as_constraints``)."""
    return [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
            if t.values is not None and "same_as" not in t.user_attrs and "screened" not in t.user_attrs]  # fmt: skip


def front(study: optuna.Study) -> list[FrozenTrial]:
    """The non-dominated flown trials among those that passed every screen, by trial number."""
    ok = [t for t in flown(study) if not t.user_attrs.get("screen_failed")]
    cost = _costs([_values(t) for t in ok])
    keep = []
    for i, t in enumerate(ok):
        dominated = np.any(np.all(cost <= cost[i], axis=1) & np.any(cost < cost[i], axis=1))
        if not dominated:
            keep.append(t)
    return keep


def _row(t: FrozenTrial, mark: str) -> str:
    p, s = point_row(t), t.user_attrs.get("screen", {})
    reach, surv, power, *mission = _values(t)
    cells = [f"{t.number}{mark}", *(f"{p.get(k, math.nan):.3f}" for k in CONTINUOUS), str(p.get("rotor", "")),
             f"{reach:.2f}", "inf" if math.isinf(surv) else f"{surv:.3f}", f"{power:.1f}",
             *(f"{m:.1f}" for m in mission),
             f"{t.user_attrs.get('hover_time_min', math.nan):.1f}",
             f"{s.get('sum_abs_V', math.nan):.3f}", f"`{t.user_attrs.get('folder', '')}`"]  # fmt: skip
    return "| " + " | ".join(cells) + " |"


def write_pareto(study: optuna.Study, folder: Path) -> tuple[Path, Path | None]:
    """Write ``pareto.md`` and (with at least one flown trial) ``pareto.png`` in ``folder``; returns their paths."""
    on_front = front(study)
    numbers = {t.number for t in on_front}
    thesis = [t for t in flown(study) if t.user_attrs.get("thesis")]
    trials = study.get_trials(deepcopy=False)
    screened = [t for t in trials if t.user_attrs.get("screened")]
    head = [
        "trial",
        *CONTINUOUS,
        "rotor",
        "reach [m]",
        "rotor-out error [m]",
        "hover power [W]",
        *(["mission depth [m]"] if len(study.directions) > 3 else []),
        "hover time [min]",
        "Σ\\|V\\|",
        "folder",
    ]
    lines = [f"# Pareto front of {study.study_name}", "",
             f"{len(trials)} trials: {len(flown(study))} flown, {len(screened)} screened out; "
             f"{len(on_front)} on the front (* the base's own design, † on the front)."
             + (" c_top, c_bottom and b_frac of a point with a c and b per pair or rotor are their means (its "
                "trial's metrics.json has each)." if any(t.user_attrs.get("means") for t in trials) else ""), "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]  # fmt: skip
    for t in thesis:
        lines.append(_row(t, "*" + ("†" if t.number in numbers else "")))
        if t.user_attrs.get("screen_failed"):
            lines.append(f"\nThe base's design fails a screen and was flown as the reference: "
                         f"{t.user_attrs['screen_failed']}.\n")  # fmt: skip
    lines += [_row(t, "†") for t in on_front if t.number not in {x.number for x in thesis}]
    runs = study.user_attrs.get("runs", [])
    if runs:
        lines += ["", "## Cost", "", "| invocation | workers | flown | screened | flights | wall time [s] |",
                  "|---|---|---|---|---|---|"]  # fmt: skip
        lines += [f"| {k + 1} | {r['scheduler'] or r['workers']} | {r['flown']} | {r['screened']} | {r['flights']} | "
                  f"{r['wall_time_s']:.1f} |" for k, r in enumerate(runs)]  # fmt: skip
    reasons: dict[str, list[str]] = {}  # by the reason with its numbers as #, with one example
    for t in screened:
        text = str(t.user_attrs.get("screened", ""))
        reasons.setdefault(re.sub(r"-?\d+(\.\d+)?(e[+-]?\d+)?", "#", text), []).append(text)
    if reasons:
        lines += ["", "## Screened out", ""]
        lines += [f"- {len(v)} x {k} (e.g. {v[0]})" for k, v in sorted(reasons.items(), key=lambda x: -len(x[1]))]
    md = folder / "pareto.md"
    md.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return md, _figure(flown(study), numbers, folder / "pareto.png")


def _figure(trials: list[FrozenTrial], numbers: set[int], path: Path) -> Path | None:
    if not trials:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    v = np.array([_values(t) for t in trials])
    surv = np.where(np.isfinite(v[:, 1]), v[:, 1], np.nan)
    on = np.array([t.number in numbers for t in trials])
    base = np.array([bool(t.user_attrs.get("thesis")) for t in trials])
    panels = [(v[:, 0], surv, "reach [m]", "rotor-out error [m]"), (v[:, 0], v[:, 2], "reach [m]", "hover power [W]")]
    if v.shape[1] > 3:
        panels.append((v[:, 0], v[:, 3], "reach [m]", "mission depth [m]"))
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4), constrained_layout=True)
    for ax, (x, y, xl, yl) in zip(axes, panels):
        ax.scatter(x[~on], y[~on], c="0.7", s=18, label="flown")
        ax.scatter(x[on], y[on], c="C0", s=30, label="Pareto front")
        ax.scatter(x[base], y[base], marker="*", c="C3", s=120, label="base design (trial 0)")
        ax.set(xlabel=xl, ylabel=yl)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


#: the box the hypervolume is measured in: reach from 35 to 45 m, rotor-out error from 0.3 to 0 m and hover
#: power from 1200 to 0 W (and the mission depth from 25 to 45 m), each scaled to [0, 1] (a point outside it
#: on the bad side adds nothing)
HV_BOX = ((35.0, 45.0), (0.3, 0.0), (1200.0, 0.0))
HV_BOX_MISSION = (*HV_BOX, (25.0, 45.0))


def hypervolume(values: np.ndarray, box=HV_BOX) -> float:
    """The share of ``box`` that the points (n, d) of (reach [m], rotor-out error [m], hover power [W], and with
    a 4-d box the mission depth [m]) dominate (exact: the cells between the points' coordinates) [-]."""
    d = len(box)
    v = np.asarray(values, dtype=float).reshape(-1, d)
    goods = np.column_stack([(v[:, k] - worst) / (best - worst) for k, (worst, best) in enumerate(box)])
    goods = np.clip(goods[np.all(np.isfinite(goods), axis=1)], 0.0, 1.0)  # larger is better on every axis
    if goods.size == 0:
        return 0.0
    beaten = [np.any(np.all(goods >= g, axis=1) & np.any(goods > g, axis=1)) for g in goods]
    goods = np.unique(goods[~np.array(beaten)], axis=0)  # the non-dominated points alone span the volume
    edges = [np.unique(np.r_[0.0, goods[:, k]]) for k in range(d)]
    lo = np.stack(np.meshgrid(*(e[:-1] for e in edges), indexing="ij"), axis=-1).reshape(-1, d)
    size = np.prod(np.stack(np.meshgrid(*(np.diff(e) for e in edges), indexing="ij"), axis=-1).reshape(-1, d), axis=1)
    covered = np.zeros(len(lo), dtype=bool)
    for g in goods:  # a cell is dominated when some point is at least its upper corner on every axis
        covered |= np.all(g[None, :] > lo, axis=1)
    return float(size[covered].sum())


def hypervolume_history(study: optuna.Study) -> list[tuple[int, float]]:
    """(trials so far, :func:`hypervolume` of the flown trials that passed every screen) after each trial."""
    out, good = [], []
    box = HV_BOX_MISSION if len(study.directions) > 3 else HV_BOX
    for t in sorted(study.get_trials(deepcopy=False), key=lambda t: t.number):
        told = t.state == TrialState.COMPLETE and t.values is not None and "screened" not in t.user_attrs
        if told and not t.user_attrs.get("screen_failed"):
            good.append(_values(t))
        out.append((t.number + 1, hypervolume(np.array(good), box) if good else 0.0))
    return out


def plot_hypervolumes(histories: dict[str, list[tuple[int, float]]], path: Path) -> Path:
    """One line per study of :func:`hypervolume_history` (label -> history), written to ``path`` (PNG); labels
    that share the part before a comma (``"tpe, seed 1"``) share a colour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5), constrained_layout=True)
    groups = list(dict.fromkeys(label.split(",")[0] for label in histories))
    for label, hist in histories.items():
        n, hv = zip(*hist, strict=True) if hist else ((), ())
        ax.step(n, hv, where="post", label=label, color=f"C{groups.index(label.split(',')[0])}", alpha=0.8)
    ax.set(xlabel="trials", ylabel="hypervolume of the front [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

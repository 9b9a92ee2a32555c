"""A tuning folder's plots (Optuna's, as HTML and PNG), comparison figure, ``summary.md`` and ``report.html``."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from octospar.report.figures import _save, plt
from octospar.report.html import write_report

PLOTS = ("convergence", "importance", "parallel")


def _plotters() -> dict[str, tuple[Callable[..., Any], Callable[..., Any]]]:
    from optuna import visualization as vis
    from optuna.visualization import matplotlib as mvis

    return {"convergence": (vis.plot_optimization_history, mvis.plot_optimization_history),
            "importance": (vis.plot_param_importances, mvis.plot_param_importances),
            "parallel": (vis.plot_parallel_coordinate, mvis.plot_parallel_coordinate)}  # fmt: skip


def write_plots(study: Any, folder: Path) -> tuple[list[str], dict[str, str]]:
    """Convergence (value and best so far against trial), parameter importance (fANOVA) and parallel
    coordinates, each as ``NAME.html`` (plotly.js beside it, offline) and ``NAME.png``.

    Returns
    -------
    written, skipped
        File names written; plots that could not be drawn, with the reason (e.g. too few trials).
    """
    from octospar.studies.campaign.runner import describe

    folder.mkdir(parents=True, exist_ok=True)
    written: list[str] = []
    skipped: dict[str, str] = {}
    for name, (html_plot, png_plot) in _plotters().items():
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # optuna's matplotlib plots are "experimental"
                html_plot(study).write_html(folder / f"{name}.html", include_plotlyjs="directory")
                ax = png_plot(study)
                fig = (ax.flat[0] if isinstance(ax, np.ndarray) else ax).figure
                fig.set_size_inches(9, 5)
                _save(fig, folder, f"{name}.png")
            written += [f"{name}.html", f"{name}.png"]
        except Exception as exc:  # e.g. importance with fewer than two finished trials
            skipped[name] = describe(exc)
            plt.close("all")
    return written, skipped


def best_so_far(values: list[float | None]) -> list[float]:
    """Running minimum of trial values (failed trials, None, keep the previous best; NaN before any)."""
    out, best = [], float("nan")
    for v in values:
        if v is not None and v == v and not (best == best and v >= best):
            best = v
        out.append(best)
    return out


def comparison_figure(curves: dict[str, list[list[float]]], path: Path, ylabel: str) -> str:
    """Best value so far against trial for each sampler: median of the repeats, band from min to max."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, (sampler, runs) in enumerate(curves.items()):
        n = max(len(r) for r in runs)
        a = np.array([r + [r[-1]] * (n - len(r)) for r in runs], dtype=float)
        x = np.arange(1, n + 1)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns before a first feasible trial
            ax.plot(x, np.nanmedian(a, axis=0), color=f"C{i}", label=f"{sampler} (median of {len(runs)})")
            ax.fill_between(x, np.nanmin(a, axis=0), np.nanmax(a, axis=0), color=f"C{i}", alpha=0.2)
    ax.set(xlabel="trial", ylabel=ylabel, title="Best value so far: same budget, each sampler repeated")
    if ylabel.startswith("log"):
        ax.set_yscale("log")
    ax.grid(True)
    ax.legend()
    return _save(fig, path.parent, path.name).name


def summary_markdown(info: dict[str, Any]) -> str:
    """The tuning run's ``summary.md``: what was tuned, the best trial, its parameters and the plots."""
    lines = [f"# Tuning: {info['name']}", "",
             f"- controller: `{info['controller']}`, mode: `{info['mode']}`, sampler: `{info['sampler']}`",
             f"- objective: `{info['objective']['kind']}`, {info['objective']['scenario']} x"
             f"{', x'.join(f'{d:g}' for d in info['objective']['disturbance'])}, {info['objective']['duration_s']:g} s, "
             f"seeds {info['objective']['seeds']}, k = {info['objective']['k']:g}, "
             f"constraint {info['objective']['constraint']}",
             f"- trials: {info['complete']} complete, {info['failed']} failed, {info['interrupted']} interrupted "
             f"(queued again); this run flew {info['executed']} in {info['wall_time_s']:.1f} s",
             f"- storage: `{info['storage']}`", ""]  # fmt: skip
    lines += [f"- note: {n}" for n in info.get("notes", [])]
    best = info.get("best")
    if best is None:
        lines += ["", "No feasible trial yet."]
    else:
        lines += ["", f"## Best: trial {best['number']}, value {best['value']:.6g}", "",
                  "| parameter | value | config |", "|---|---|---|"]  # fmt: skip
        lines += [f"| {k} | {v:.6g} | `{best['paths'][k]}` |" for k, v in best["params"].items()]
        lines += ["", f"Config: [`best.yaml`](best.yaml) (`octospar fly --config {info['best_config']}`)."]
    sur = info.get("surrogate")
    if sur:
        lines += ["", "## Surrogate (the thesis's method)", "",
                  f"{len(sur['kept'])} training flights kept, {len(sur['dropped'])} removed (threshold "
                  f"{sur['threshold']:.4g}); GP length scale {sur['length_scale']:.3g} (unit cube), noise sd "
                  f"{sur['noise_sd']:.4g}; {len(sur['history'])} BO steps on the prediction; predicted "
                  f"{sur['predicted']:.6g}, flown {sur.get('flown', float('nan')):.6g}."]  # fmt: skip
    val = info.get("validation")
    if val:
        lines += ["", f"## Validation on seeds {val['seeds']}: value {val['value']:.6g}", "",
                  "| seed | disturbance | value | end | peak pos err [m] | peak q err | reach [m] |",
                  "|---|---|---|---|---|---|---|"]  # fmt: skip
        lines += [f"| {f['seed']} | {f['disturbance']:g} | {f['value']:.5g} | {f['end_reason']} | "
                  f"{f['peak_pos_error_m']:.4f} | {f['peak_q_error']:.4f} | {f['distance_m']:.2f} |"
                  for f in val["flights"]]  # fmt: skip
    if info.get("plots"):
        lines += ["", "## Plots", ""] + [f"![{p}]({p})" for p in info["plots"] if p.endswith(".png")]
        lines += ["", " · ".join(f"[{p}]({p})" for p in info["plots"] if p.endswith(".html"))]
    for name, why in info.get("skipped_plots", {}).items():
        lines.append(f"- {name} not drawn: {why}")
    return "\n".join(lines) + "\n"


def write_tuning_report(folder: Path, info: dict[str, Any]) -> Path:
    """Write ``summary.md`` and ``report.html`` of a tuning folder; returns the report's path."""
    md = summary_markdown(info)
    (folder / "summary.md").write_text(md, encoding="utf-8")
    return write_report(folder, f"octospar tune: {info['name']}", md, files=("best.yaml", "spec.yaml"))

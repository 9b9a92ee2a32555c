"""A campaign folder's ``summary.md``, figures and ``report.html`` (from :func:`octospar.studies.campaign.summarize`)."""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Any

from octospar.report import figures
from octospar.report.figures import plt
from octospar.report.html import write_report


def _save(fig: Any, path: Path) -> str:
    return figures._save(fig, path.parent, path.name).name


def _cell_height(cells: list[dict[str, Any]]) -> float:
    return 1.2 + 0.32 * len(cells)


def success_figure(cells: list[dict[str, Any]], path: Path) -> str:
    """Success rate per cell with its Wilson 95 % interval."""
    fig, ax = plt.subplots(figsize=(7, _cell_height(cells)))
    y = range(len(cells))
    rate = [c["success_rate"] if c["success_rate"] is not None else float("nan") for c in cells]
    err = [[max(0.0, r - c["ci95"][0]) if r == r else 0 for r, c in zip(rate, cells)],
           [max(0.0, c["ci95"][1] - r) if r == r else 0 for r, c in zip(rate, cells)]]  # fmt: skip
    ax.errorbar(rate, list(y), xerr=err, fmt="o", capsize=3)
    ax.set(yticks=list(y), yticklabels=[c["label"] for c in cells], xlim=(-0.02, 1.02), xlabel="success rate [-]",
           title="Success rate per cell (Wilson 95 % interval)")  # fmt: skip
    ax.set_ylim(len(cells) - 0.5, -0.5)
    ax.grid(True, axis="x")
    return _save(fig, path)


def reach_figure(cells: list[dict[str, Any]], path: Path) -> str:
    """Reach percentiles per cell: p5-p95 whiskers, p25-p75 box, p50 mark."""
    fig, ax = plt.subplots(figsize=(7, _cell_height(cells)))
    for i, c in enumerate(cells):
        p = c["reach_percentiles"]
        if p is None:
            continue
        ax.plot([p["p5"], p["p95"]], [i, i], color="C0", lw=1)
        ax.plot([p["p25"], p["p75"]], [i, i], color="C0", lw=6, solid_capstyle="butt")
        ax.plot(p["p50"], i, "k|", ms=12)
    ax.set(yticks=list(range(len(cells))), yticklabels=[c["label"] for c in cells], xlabel="reach (max y) [m]",
           title="Reach per cell: p5 / p25 / p50 / p75 / p95")  # fmt: skip
    ax.set_ylim(len(cells) - 0.5, -0.5)
    ax.grid(True, axis="x")
    return _save(fig, path)


def survival_figure(survival: dict[str, list[float]], path: Path) -> str:
    """Fraction of the runs still flying against depth (Kaplan-Meier)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    depth, frac = survival["depth_m"], survival["fraction"]
    ax.step(depth + [max(depth[-1] * 1.05, depth[-1] + 0.1)], frac + [frac[-1]], where="post")
    ax.set(xlabel="depth y [m]", ylabel="still flying [-]", ylim=(-0.02, 1.02), title="Survival against depth")
    ax.grid(True)
    return _save(fig, path)


def detection_figure(times_s: list[float], path: Path) -> str:
    """Histogram of the fault detection times."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.hist(times_s, bins=min(30, max(5, len(times_s) // 3)))
    ax.set(xlabel="fault detection time [s]", ylabel="runs", title=f"Fault detection time ({len(times_s)} runs)")
    ax.grid(True)
    return _save(fig, path)


def _fmt(v: Any, spec: str = ".3g") -> str:
    return "-" if v is None else format(v, spec)


#: what a success is, by outcome rule (:mod:`octospar.studies.campaign.outcome`)
RULES = {"completed": "completed their flight",
         "named": "completed their flight and, where a rotor failed, named that rotor"}  # fmt: skip


def _interval(ci: list[float]) -> str:
    return f"{ci[0]:.3f} to {ci[1]:.3f}"


def summary_markdown(name: str, s: dict[str, Any], figures: list[str]) -> str:
    """The campaign's ``summary.md``: overall result, false alarms, per-cell table, failure modes, figures."""
    lo, hi = s["ci95"]
    alarms = s.get("false_alarms", 0)
    lines = [f"# Campaign `{name}`", "",
             f"{s['finished']} of {s['runs']} runs finished ({s['failed']} failed to fly); **{s['successes']}** "
             f"{RULES[s.get('outcome', 'completed')]}: success rate {_fmt(s['success_rate'], '.1%')} "
             f"(Wilson 95 % {lo:.1%} to {hi:.1%}).", "",
             f"False alarms (a rotor named before any fault): **{alarms}**, rate "
             f"{_fmt(s.get('false_alarm_rate'), '.1%')} (Wilson 95 % {_interval(s.get('false_alarm_ci95', [0, 1]))}).",
             ""]  # fmt: skip
    if s.get("fault_runs"):
        lines += [f"The failed rotor was named, at or after the fault, in **{s['rotor_named']}** of {s['fault_runs']} "
                  "runs with a rotor fault (whatever became of the flight).", ""]  # fmt: skip
    lines += ["## Cells", ""]
    metrics = list(s["cells"][0]["medians"]) if s["cells"] else []
    head = ["cell", "runs", "done", "success", "95 % CI", "false alarms", "95 % CI", "rotor named", "reach p5 [m]",
            "p25", "p50", "p75", "p95"]  # fmt: skip
    lines += [
        "| " + " | ".join(head + [f"median {m}" for m in metrics]) + " |",
        "|" + "---|" * (len(head) + len(metrics)),
    ]
    for c in s["cells"]:
        p = c["reach_percentiles"] or {}
        row = [c["label"], str(c["runs"]), str(c["finished"]), _fmt(c["success_rate"], ".1%"), _interval(c["ci95"]),
               str(c.get("false_alarms", 0)), _interval(c.get("false_alarm_ci95", [0, 1])),
               f"{c['rotor_named']} of {c['fault_runs']}" if c.get("fault_runs") else "-",
               *(_fmt(p.get(f"p{q}")) for q in (5, 25, 50, 75, 95)),
               *(_fmt(c["medians"][m]) for m in metrics)]  # fmt: skip
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", "## Failure modes", ""]
    if s["failure_modes"]:
        lines += ["| cause | runs |", "|---|---|"] + [f"| {k} | {n} |" for k, n in s["failure_modes"].items()]
    else:
        lines.append("Every finished run succeeded.")
    surv = s["survival"]
    lines += ["", "## Survival against depth", "", "Kaplan-Meier: a flight that ended early (collision, divergence, ...) "
              "ends at its reach; a completed one is censored there.", ""]  # fmt: skip
    if len(surv["depth_m"]) == 1:
        lines.append("No flight ended early.")
    else:
        lines += ["| depth y [m] | still flying |", "|---|---|"]
        steps = list(zip(surv["depth_m"], surv["fraction"]))
        lines += [f"| {d:.2f} | {f:.1%} |" for d, f in steps[:40]]
        lines += [f"| ... | (the figure has all {len(steps)} steps) |"] if len(steps) > 40 else []
    det = s["fault_detection_time_s"]
    if det:
        lines += ["", f"Fault detected at or after the fault in {len(det)} runs; median {statistics.median(det):.3f} s "
                  "after it."]  # fmt: skip
    lines += ["", "## Figures", ""] + [f"![{f.removesuffix('.png')}]({f})" for f in figures]
    lines += ["", "Results: `results.sqlite` (one row per run key); spec: `spec.yaml`.", ""]
    return "\n".join(lines)


def write_campaign_report(folder: Path, name: str, summary: dict[str, Any]) -> Path:
    """Write the figures, ``summary.md`` and ``report.html`` of a campaign folder; returns the page's path.

    Parameters
    ----------
    folder
        The campaign folder (it holds ``spec.yaml`` and ``results.sqlite``).
    name
        The campaign's name.
    summary
        The statistics of :func:`octospar.studies.campaign.summarize`.
    """
    folder = Path(folder)
    figures = [success_figure(summary["cells"], folder / "success_rate.png")] if summary["cells"] else []
    if any(c["reach_percentiles"] for c in summary["cells"]):
        figures.append(reach_figure(summary["cells"], folder / "reach.png"))
    figures.append(survival_figure(summary["survival"], folder / "survival.png"))
    if summary["fault_detection_time_s"]:
        figures.append(detection_figure(summary["fault_detection_time_s"], folder / "detection_time.png"))
    markdown = summary_markdown(name, summary, figures)
    (folder / "summary.md").write_text(markdown, encoding="utf-8")
    return write_report(folder, f"campaign {name}", markdown, files=("spec.yaml",))

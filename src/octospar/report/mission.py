"""``octospar mission``: run the whole pipeline and write a run folder.

A run folder is new every time (a suffix is added rather than overwriting), and holds
``results.json``, ``summary.md`` and ``report.html``, the ``config.yaml`` and ``vehicle.json``
that produced it, the figures, and one folder per flight with its replay (the replays share one
copy of plotly.js, ``plotly.min.js``, in the run folder).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
from pathlib import Path
from typing import Any

from plotly.offline import get_plotlyjs

from octospar import __version__
from octospar.design import vehicle_of
from octospar.environment import use_geometry
from octospar.params import Config, to_dict, to_yaml
from octospar.report import figures
from octospar.report.html import write_report
from octospar.report.serialize import design_dict, feasibility_list, rotors_dict, sizing_dict
from octospar.report.summary import mission_markdown
from octospar.studies.design_pipeline import run_design, run_feasibility, run_rotors, run_sizing


def new_run_folder(root: Path, label: str) -> Path:
    """Create and return a fresh folder ``root/YYYYmmdd-HHMMSS-label[-k]`` that did not exist."""
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    root.mkdir(parents=True, exist_ok=True)
    for k in range(1, 1000):
        path = root / (f"{stamp}-{label}" + (f"-{k}" if k > 1 else ""))
        try:
            path.mkdir()
            return path
        except FileExistsError:
            continue
    raise RuntimeError(f"could not create a new run folder under {root}")


def design_results(config: Config, data: list[str] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """Run the design pipeline; return the JSON-ready results and the objects for plotting."""
    run = run_design(config)
    rows = run_feasibility(config, run.grid)
    candidates, ranking = run_rotors(config, run.grid, data)
    sizing = run_sizing(config)
    results = {
        "design": design_dict(run.grid, run.refinement),
        "feasibility": feasibility_list(rows),
        "rotors": rotors_dict(candidates, ranking),
        "sizing": sizing_dict(sizing),
    }
    return results, {"run": run, "rows": rows, "candidates": candidates, "ranking": ranking}


#: the one copy of plotly.js that a mission's replays load (they open offline from the folder)
PLOTLY_JS = "plotly.min.js"

FLIGHTS = [(s, d) for s in ("stabilization", "normal", "worst-case") for d in (10.0, 30.0)]


def run_flights(config: Config, folder: Path, duration_s: float, progress=None, label: str = "",
                geometry: str | None = None) -> list[dict]:  # fmt: skip
    """The six thesis flights; each gets a subfolder with its metrics, time series and figures."""
    from octospar.report.flight_figures import flight_figures
    from octospar.report.replay import write_replay
    from octospar.studies.flights import fly, save_flight

    rows = []
    vehicle = vehicle_of(config)
    for k, (scenario, mult) in enumerate(FLIGHTS):
        flight = fly(config, scenario, disturbance=mult, duration_s=duration_s, seed=0, vehicle=vehicle,
                     geometry=geometry)  # fmt: skip
        sub = folder / "flights" / f"{label}{scenario}_x{mult:g}"
        # 100 Hz, compressed: the mission keeps a minute per flight small; `octospar fly --out` writes it all
        save_flight(flight, sub, config, vehicle, duration_s=duration_s, formats=("npz",), every=10)
        flight_figures(flight, sub)
        # 5 frames per flight-second: 30 replays of a minute add about 27 MB to the folder, not 54
        write_replay(sub, plotlyjs=os.path.relpath(folder / PLOTLY_JS, sub), fps=5.0)
        rows.append(flight.metrics)
        if progress is not None:
            progress((k + 1) / len(FLIGHTS))
    return rows


def run_mission(config: Config, out_root: Path, *, preset_name: str = "thesis", flights: bool = True,
                flight_duration_s: float = 60.0, progress=None,
                compare: list[tuple[str, Config, str]] | None = None) -> Path:  # fmt: skip
    """Run the mission and write its folder; returns the folder.

    The six flights are flown with ``config`` in the thesis geometry, then once per ``compare``
    entry (label, config, geometry: e.g. another preset, or the spar), all into one reproduction table.
    """
    results, objs = design_results(config)
    folder = new_run_folder(out_root, "mission")
    fig_dir = folder / "figures"
    grid = objs["run"].grid
    paths = figures.thrust_vectors(grid.directions, config.vehicle.positions(normalised=True), fig_dir)
    paths.append(figures.feasibility_plot(objs["rows"], fig_dir))
    paths.append(figures.force_fits(objs["candidates"], fig_dir))
    chosen = next(c for c in objs["candidates"] if c.id == objs["ranking"].chosen)
    paths.append(figures.coefficient_fits(chosen, fig_dir))
    results = {"version": __version__, "preset": preset_name, "config": to_dict(config), **results}
    (folder / "config.yaml").write_text(to_yaml(config), encoding="utf-8")
    vehicle_of(config).save(folder / "vehicle.json")
    rel = [str(p.relative_to(folder)) for p in paths]
    table = None
    if flights:
        from octospar.report.flight_figures import reproduction_table

        home = "thesis"  # the six flights of §7.4 fly the thesis's tube
        sets = [(preset_name, config, home), *(compare or [])]
        (folder / PLOTLY_JS).write_text(get_plotlyjs(), encoding="utf-8")
        parts = []
        for k, (label, cfg, geometry) in enumerate(sets):
            share = (lambda f, k=k: progress((k + f) / len(sets))) if progress else None
            name = use_geometry(cfg.blade, geometry).geometry  # a geometry file's own name
            key = "flights" if k == 0 else f"flights_{label}" + ("" if geometry == home else f"_{name}")
            prefix = "" if k == 0 else key.removeprefix("flights_") + "_"
            rows = run_flights(cfg, folder, flight_duration_s, share, label=prefix, geometry=geometry)
            results[key] = rows
            parts.append(f"### Preset `{label}`, geometry `{name}`: octospar (thesis)\n\n{reproduction_table(rows)}")
        table = "\n\n".join(parts)
        (folder / "reproduction.md").write_text(f"# Six thesis flights per preset and geometry\n\n{table}\n")
    (folder / "results.json").write_text(json.dumps(results, indent=2, default=float), encoding="utf-8")
    summary = mission_markdown(results, rel, table)
    (folder / "summary.md").write_text(summary, encoding="utf-8")
    flight_dirs = sorted(p.parent for p in folder.glob("flights/*/flight.json"))
    write_report(folder, f"octospar mission {folder.name}", summary, flight_dirs=flight_dirs)
    return folder

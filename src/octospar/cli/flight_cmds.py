"""Commands of the closed loop: fly."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Optional

import typer

from octospar.cli.app import ConfigOpt, JsonOpt, app, console, emit
from octospar.errors import InputError
from octospar.params import load_config


@app.command()
def fly(
    scenario: Annotated[str, typer.Argument(help="stabilization, normal or worst-case")],
    config: ConfigOpt = None,
    disturbance: Annotated[float, typer.Option("--disturbance", help="Torque variance multiplier.")] = 10.0,
    geometry: Annotated[Optional[str], typer.Option("--geometry", help="thesis or spar")] = None,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    duration: Annotated[float, typer.Option("--duration", help="Flight time [s].")] = 60.0,
    json_out: JsonOpt = False,
    out: Annotated[Optional[Path], typer.Option("--out", help="Save metrics, time series and figures here.")] = None,
) -> None:
    """Fly a §7.4 scenario in closed loop (UKF + AKF + attitude and position NMPC)."""
    from octospar.sim.flights import fly as fly_scenario
    from octospar.sim.flights import scenario_config

    cfg = load_config(config)
    scenario_config(cfg, scenario, disturbance=disturbance, geometry=geometry)  # validate before any output
    if duration <= 0:
        raise InputError(f"--duration: must be > 0 s (got {duration:g})")
    if json_out:
        flight = fly_scenario(cfg, scenario, disturbance=disturbance, geometry=geometry, seed=seed, duration_s=duration)
    else:
        from rich.progress import Progress

        with Progress(console=console, transient=True) as bar:
            task = bar.add_task(f"{scenario} x{disturbance:g}", total=1.0)
            flight = fly_scenario(cfg, scenario, disturbance=disturbance, geometry=geometry, seed=seed,
                                  duration_s=duration, progress=lambda f: bar.update(task, completed=f))  # fmt: skip
    m = flight.metrics
    if out is not None:
        from octospar.report.flight_figures import flight_figures

        flight.result.save(out)
        (out / "metrics.json").write_text(json.dumps(m, indent=2, default=float))
        flight_figures(flight, out)
    if json_out:
        emit(m)
        return
    end = f"collided at {m['collision_time_s']:.2f} s" if m["collided"] else f"flew {m['sim_time_s']:.1f} s"
    console.print(f"{scenario} x{disturbance:g} ({m['geometry']}): {end}, reached y = {m['distance_m']:.1f} m")
    console.print(f"peak / rms quaternion error {m['peak_q_error']:.3f} / {m['rms_q_error']:.3f}; "
                  f"position error {m['peak_pos_error_m']:.3f} / {m['rms_pos_error_m']:.3f} m")  # fmt: skip
    a, p = m["mpc_att"], m["mpc_pos"]
    console.print(f"attitude MPC p50 {a['p50_ms']:.3f} ms, p99 {a['p99_ms']:.3f} ms, {a['failures']} failures; "
                  f"position MPC p50 {p['p50_ms']:.3f} ms; {m['realtime_factor']:.1f}x real time")  # fmt: skip
    for e in m["events"]:
        console.print(f"event: {e}")

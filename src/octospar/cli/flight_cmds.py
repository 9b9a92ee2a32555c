"""Commands of the closed loop: fly, refly, replay."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Literal

import typer

from octospar.cli.app import (
    ConfigOpt,
    JsonOpt,
    PresetOpt,
    SeedOpt,
    VehicleOpt,
    app,
    choice,
    config_for,
    console,
    emit,
    multiplier,
    out_file,
    vehicle_for,
)
from octospar.errors import InputError
from octospar.params.environment import GEOMETRY_HELP

#: the §7.4 scenarios (:data:`octospar.studies.flights.SCENARIOS`), and the spellings the docs use
SCENARIO_NAMES = ("stabilization", "normal", "worst-case")
Scenario = Literal["stabilization", "normal", "worst-case"]
SCENARIO_ALIASES = {"stabilisation": "stabilization", "worst_case": "worst-case", "worstcase": "worst-case"}


@app.command()
def fly(
    scenario: Annotated[
        Scenario,
        typer.Argument(
            metavar="SCENARIO",
            parser=choice(SCENARIO_NAMES, "scenario", SCENARIO_ALIASES),
            help="The §7.4 scenario (stabilisation is read as stabilization).",
        ),
    ],
    config: ConfigOpt = None,
    preset: PresetOpt = None,
    disturbance: Annotated[
        float,
        typer.Option(
            "--disturbance",
            metavar="X",
            parser=multiplier,
            help="Torque variance multiplier (Table 7.7: 10 or 30; x10 is read as 10).",
        ),
    ] = 10.0,
    geometry: Annotated[str | None, typer.Option("--geometry", help=GEOMETRY_HELP)] = None,
    seed: SeedOpt = 0,
    duration: Annotated[float, typer.Option("--duration", metavar="SECONDS", help="Flight time [s].")] = 60.0,
    json_out: JsonOpt = False,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="DIR",
            help="Save metrics, time series, figures and the replay into this "
            "folder (`octospar refly DIR` flies it again).",
        ),
    ] = None,
    vehicle: VehicleOpt = None,
) -> None:
    """Fly a §7.4 scenario in closed loop (by default preset `octospar`; `thesis` flies App. G as flown)."""
    from octospar.studies.flights import fly as fly_scenario
    from octospar.studies.flights import scenario_config

    cfg = config_for(config, preset)
    scenario_config(cfg, scenario, disturbance=disturbance, geometry=geometry)  # validate before any output
    if duration <= 0:
        raise InputError(f"--duration: must be > 0 s (got {duration:g})")
    model = vehicle_for(vehicle, cfg)
    kwargs = dict(disturbance=disturbance, geometry=geometry, seed=seed, duration_s=duration, vehicle=model)
    flight = with_progress(lambda p: fly_scenario(cfg, scenario, progress=p, **kwargs), f"{scenario} x{disturbance:g}",
                            json_out)  # fmt: skip
    _report(flight, cfg, model, out, duration, json_out)


@app.command()
def refly(
    run_dir: Annotated[
        Path,
        typer.Argument(
            metavar="RUN_DIR",
            help="A flight folder written by `fly --out` or by the mission: its "
            "config.yaml and vehicle.json are what flies (so refly takes no --config).",
        ),
    ],
    json_out: JsonOpt = False,
) -> None:
    """Fly a saved flight again from its folder alone and compare with the saved metrics."""
    from octospar.studies.flights import refly as refly_folder

    mission = (run_dir / "inspection.json").is_file()
    if mission:  # a mission's folder (octospar inspect): its mission flies again
        from octospar.inspection.fly import refly_inspection

        refly_folder = refly_inspection  # type: ignore[assignment]
    flight = with_progress(lambda p: refly_folder(run_dir, progress=p), f"re-fly {run_dir}", json_out)
    saved = json.loads((run_dir / "metrics.json").read_text()) if (run_dir / "metrics.json").is_file() else {}
    keys = ("distance_m", "collision_time_s", "peak_q_error", "peak_pos_error_m", "rms_pos_error_m", "sse")
    if mission:
        keys = ("status", "deepest_m", "min_clearance_m", "peak_pos_error_m", "peak_attitude_error_deg", "energy_J")
    same = {k: saved.get(k) == flight.metrics[k] for k in keys if k in saved}
    if json_out:
        emit({"metrics": flight.metrics, "same_as_saved": same})
        return
    console.print(f"re-flown: reached y = {flight.metrics['deepest_m' if mission else 'distance_m']:.3f} m; "
                  f"{'identical' if all(same.values()) else 'DIFFERENT'} metrics to the saved ones ({len(same)} compared)")  # fmt: skip


@app.command()
def replay(
    run_dir: Annotated[
        Path, typer.Argument(metavar="RUN_DIR", help="A flight folder written by `fly --out` or by the mission.")
    ],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="DIR",
            help="Write DIR/replay.html (default RUN_DIR/replay.html); a path ending in .html is the file itself.",
        ),
    ] = None,
    fps: Annotated[
        float,
        typer.Option("--fps", metavar="HZ", help="Animation frames per second of flight time.", min=0.5, max=50),
    ] = 10.0,
    json_out: JsonOpt = False,
) -> None:
    """Write a 3D replay of a saved flight inside the blade: one HTML file that opens offline."""
    from octospar.report.replay import write_replay

    path = write_replay(run_dir, out_file(out, "replay.html"), fps=fps)
    if json_out:
        emit({"html": str(path), "bytes": path.stat().st_size})
    else:
        console.print(f"replay written to {path} ({path.stat().st_size / 1e6:.1f} MB)")


def with_progress(run, label: str, quiet: bool):
    """``run(progress)`` under a transient progress bar labelled ``label`` (no bar when ``quiet``)."""
    if quiet:
        return run(None)
    from rich.progress import Progress

    with Progress(console=console, transient=True) as bar:
        task = bar.add_task(label, total=1.0)
        return run(lambda f: bar.update(task, completed=f))


def _report(flight, cfg, model, out, duration, json_out) -> None:
    m = flight.metrics
    if out is not None:
        from octospar.report.flight_figures import flight_figures
        from octospar.report.replay import write_replay
        from octospar.studies.flights import save_flight

        save_flight(flight, out, cfg, model, duration_s=duration)
        flight_figures(flight, out)
        write_replay(out)
    if json_out:
        emit(m)
        return
    end = f"collided at {m['collision_time_s']:.2f} s" if m["collided"] else f"flew {m['sim_time_s']:.1f} s"
    console.print(
        f"{m['scenario']} x{m['disturbance']:g} ({m['geometry']}): {end}, reached y = {m['distance_m']:.1f} m"
    )
    console.print(f"peak / rms quaternion error {m['peak_q_error']:.3f} / {m['rms_q_error']:.3f}; "
                  f"position error {m['peak_pos_error_m']:.3f} / {m['rms_pos_error_m']:.3f} m")  # fmt: skip
    if m["mpc_pose"]:
        pose = m["mpc_pose"]
        console.print(f"pose MPC p50 {pose['p50_ms']:.3f} ms, p99 {pose['p99_ms']:.3f} ms, {pose['failures']} failures; "
                      f"{m['realtime_factor']:.1f}x real time")  # fmt: skip
    else:
        a, p = m["mpc_att"], m["mpc_pos"]
        console.print(f"attitude MPC p50 {a['p50_ms']:.3f} ms, p99 {a['p99_ms']:.3f} ms, {a['failures']} failures; "
                      f"position MPC p50 {p['p50_ms']:.3f} ms; {m['realtime_factor']:.1f}x real time")  # fmt: skip
    for e in m["events"]:
        console.print(f"event: {e}")

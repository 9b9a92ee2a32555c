"""Commands on the plant: openloop, ground-effect-demo, bandwidth, fault-recovery."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import typer

from octospar.cli.app import (
    ConfigOpt,
    JsonOpt,
    PlotsOpt,
    PresetOpt,
    SeedOpt,
    VehicleOpt,
    app,
    choice,
    config_for,
    console,
    emit,
    multiplier,
    vehicle_for,
)
from octospar.errors import InputError

OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out", metavar="DIR", help="Save the time series (.npz, .csv, .mat), config and vehicle into this folder."
    ),
]
#: the open-loop cases of §3.4 (:data:`octospar.sim.openloop.CASES`)
CASE_NAMES = ("hover", "force-x", "force-y", "force-z", "roll", "pitch", "yaw", "drop")
Case = Literal["hover", "force-x", "force-y", "force-z", "roll", "pitch", "yaw", "drop"]


@app.command()
def openloop(
    config: ConfigOpt = None,
    preset_name: PresetOpt = None,
    wrench: Annotated[
        tuple[float, float, float, float, float, float] | None,
        typer.Option("--wrench", metavar="FX FY FZ MX MY MZ", help="Body wrench [N, N m], added to the hover force."),
    ] = None,
    case: Annotated[
        Case | None,
        typer.Option("--case", parser=choice(CASE_NAMES, "case"), help="A case of §3.4 (excludes --wrench)."),
    ] = None,
    duration: Annotated[float, typer.Option("--duration", metavar="SECONDS", help="Flight time [s].")] = 10.0,
    ideal: Annotated[bool, typer.Option("--ideal", help="Inputs act instantly (no rotor model).")] = False,
    disturbance: Annotated[
        float,
        typer.Option(
            "--disturbance", metavar="X", parser=multiplier, help="Torque variance multiplier (10 or x10); 0: none."
        ),
    ] = 0.0,
    no_hover: Annotated[bool, typer.Option("--no-hover", help="Do not add the hover force m g.")] = False,
    walls: Annotated[bool | None, typer.Option("--walls/--no-walls", help="End the flight at a wall.")] = None,
    y0: Annotated[float, typer.Option("--y0", metavar="METRES", help="Start depth in the blade [m].")] = 0.0,
    seed: SeedOpt = 0,
    json_out: JsonOpt = False,
    plots: PlotsOpt = None,
    out: OutOpt = None,
    vehicle: VehicleOpt = None,
) -> None:
    """Open-loop flight with a constant body wrench (§3.4)."""
    from octospar.report import plant_figures
    from octospar.sim.openloop import CASES, run_openloop, with_options

    if case is not None and wrench is not None:
        raise InputError("--case and --wrench exclude each other")
    spec = CASES.get(case) if case else None
    cfg = with_options(config_for(config, preset_name), ideal=ideal, disturbance=disturbance,
                       walls=walls if walls is not None else spec is None)  # fmt: skip
    w = spec.wrench if spec else (wrench or (0, 0, 0, 0, 0, 0))
    kwargs: dict[str, Any] = dict(duration_s=duration, hover=not no_hover, y0=y0, seed=seed)
    model = vehicle_for(vehicle, cfg)
    result = run_openloop(cfg, model, w, rotors_from_rest=bool(spec and spec.rotors_from_rest), **kwargs)
    if plots:
        stem = case or "openloop"
        plant_figures.flight_states(result, plots, stem, stem)
        plant_figures.rotor_forces(result, plots, stem)
        if case == "drop":
            ideal_cfg = with_options(cfg, ideal=True)
            plant_figures.drop_comparison(
                run_openloop(ideal_cfg, model, w, rotors_from_rest=True, **kwargs), result, plots
            )
    if out:
        result.save(out)
        _keep_inputs(out, cfg, model)
    summary = {
        "case": case,
        "final_state": result.final_state,
        "end_reason": result.end_reason.value,
        "events": [e.to_dict() for e in result.events],
        "elapsed_s": result.info["wall_time_s"],
        "sim_time_s": float(result.t[-1]),
        "compiled": result.info["compiled"],
        "saturated_rotors": result.info["saturated_rotors"],
        "rotor_sign_changes": result.rotor_sign_changes(),
    }
    if json_out:
        emit(summary)
        return
    fs = result.final_state
    console.print(f"flew {summary['sim_time_s']:.3f} s in {summary['elapsed_s'] * 1e3:.1f} ms "
                  f"({'compiled' if summary['compiled'] else 'CasADi VM'})")  # fmt: skip
    console.print("final position [m]: " + ", ".join(f"{k} {fs[k]:+.4f}" for k in "xyz"))
    console.print("final quaternion: " + ", ".join(f"{fs[k]:+.5f}" for k in ("q0", "q1", "q2", "q3")))
    for e in result.events:
        console.print(f"event: {e.to_dict()}")


@app.command("ground-effect-demo")
def ground_effect_demo(
    config: ConfigOpt = None,
    preset_name: PresetOpt = None,
    seed: SeedOpt = 0,
    json_out: JsonOpt = False,
    plots: PlotsOpt = None,
    out: OutOpt = None,
    vehicle: VehicleOpt = None,
) -> None:
    """Fly into the ground/ceiling-effect zone with a constant force along y (Fig. 3.16)."""
    from octospar.report import plant_figures
    from octospar.sim.openloop import ground_effect_demo as demo

    cfg = config_for(config, preset_name)
    model = vehicle_for(vehicle, cfg)
    result, summary = demo(cfg, model, seed=seed)
    if plots:
        plant_figures.ground_effect(result, plots)
    if out:
        result.save(out)
        _keep_inputs(out, cfg, model)
    if json_out:
        emit(summary)
        return
    console.print(
        f"effect starts at t = {summary['effect_start_time_s']:.2f} s, y = {summary['effect_start_y_m']:.3f} m"
    )
    console.print(f"thrust before {summary['thrust_before_N']:.3f} N, peak {summary['thrust_max_N']:.3f} N")
    for e in summary["events"]:
        console.print(f"event: {e}")


@app.command()
def bandwidth(config: ConfigOpt = None, preset_name: PresetOpt = None, json_out: JsonOpt = False) -> None:
    """Closed-loop bandwidths from the linearised model (§4.5, Table 4.2, E7)."""
    from octospar.analysis import bandwidths

    r = bandwidths(config_for(config, preset_name))
    if json_out:
        clean = {o: {i: (None if not np.isfinite(v) else v) for i, v in row.items()} for o, row in r.pairs.items()}
        emit({**{k: v for k, v in dataclasses.asdict(r).items() if k != "pairs"}, "pairs": clean})
        return
    console.print(f"translational (x from F_x): {r.translational_rad_s:.2f} rad/s   (Table 4.2: 1.6)")
    console.print(f"rotational (roll angle from M_x): {r.rotational_rad_s:.2f} rad/s   (Table 4.2: 29.4)")
    console.print(f"rotational (quaternion q1 from M_x): {r.rotational_quaternion_rad_s:.2f} rad/s   (E7)")
    console.print(f"blade oscillation: {r.blade_rad_s:.2f} rad/s   (Eq. 4.18 prints 4.49, E7)")


@app.command("fault-recovery")
def fault_recovery_cmd(
    config: ConfigOpt = None,
    preset_name: PresetOpt = None,
    rotor: Annotated[
        list[int] | None, typer.Option("--rotor", metavar="N", help="Rotor lost (1-based; repeat; default all).")
    ] = None,
    detected_after: Annotated[
        float,
        typer.Option("--detected-after", metavar="SECONDS", help="When the controller knows, after the failure [s]."),
    ] = 0.0,
    max_rotation: Annotated[
        float | None,
        typer.Option("--max-rotation", metavar="DEGREES", help="Bound on the rotation from hover [deg]; default none."),
    ] = None,
    horizon: Annotated[float, typer.Option("--horizon", metavar="SECONDS", help="Horizon, ending at rest [s].")] = 1.2,
    step: Annotated[float, typer.Option("--step", metavar="SECONDS", help="Grid step [s].")] = 0.01,
    json_out: JsonOpt = False,
    vehicle: VehicleOpt = None,
) -> None:
    """Best recovery an optimiser finds after losing a rotor, known late: an achievable peak (docs/faults.md)."""
    from octospar.analysis import best_recovery

    cfg = config_for(config, preset_name)
    model = vehicle_for(vehicle, cfg)
    rows = [dataclasses.asdict(best_recovery(cfg, model, r, detected_after_s=detected_after,
                                           max_rotation_deg=max_rotation, horizon_s=horizon, step_s=step))
            for r in (rotor or range(1, model.n_rotors + 1))]  # fmt: skip
    if json_out:
        emit(rows)
        return
    bound = "none" if max_rotation is None else f"{max_rotation:g} deg"
    console.print(f"known {detected_after:g} s after the failure, rotation bound {bound}; best recovery found:")
    for b in rows:
        if b["peak_m"] is None:
            console.print(f"rotor {b['rotor']}: no recovery found ({b['status']})")
        else:
            console.print(f"rotor {b['rotor']}: peak {b['peak_m']:.4f} m at {b['peak_time_s']:.2f} s; rotation "
                          f"{b['rotation_max_deg']:.1f} deg at most, {b['rotation_end_deg']:.1f} deg at the end")  # fmt: skip


def _keep_inputs(out, cfg, model) -> None:
    """A run folder holds the config and the vehicle it flew."""
    from octospar.params import to_yaml

    (out / "config.yaml").write_text(to_yaml(cfg), encoding="utf-8")
    model.save(out / "vehicle.json")

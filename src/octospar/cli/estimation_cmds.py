"""Commands of the estimators: estimate, tune-ukf."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated

import typer
import yaml

from octospar.cli.app import (
    ConfigOpt,
    JsonOpt,
    PlotsOpt,
    PresetOpt,
    SeedOpt,
    app,
    config_for,
    console,
    emit,
    multiplier,
    out_file,
    with_options,
)
from octospar.errors import InputError
from octospar.params import to_dict

TABLE_5_2 = {"Q_T": 1.6, "Q_R": -0.7, "R_T": 0.0, "R_R": 2.0}


@app.command()
def estimate(
    config: ConfigOpt = None,
    preset_name: PresetOpt = None,
    duration: Annotated[float, typer.Option("--duration", metavar="SECONDS", help="Run length [s].")] = 5.0,
    seed: SeedOpt = 0,
    disturbance: Annotated[
        float,
        typer.Option("--disturbance", metavar="X", parser=multiplier, help="Torque variance multiplier (10 or x10)."),
    ] = 0.0,
    dropout: Annotated[
        tuple[float, float] | None,
        typer.Option("--dropout", metavar="T0 DURATION", help="A window with no measurements: start and length [s]."),
    ] = None,
    json_out: JsonOpt = False,
    plots: PlotsOpt = None,
) -> None:
    """UKF and AKF on the §5.3 run: hover + 0.01 N along y from y = 24.75 m into the ground effect.

    The filters are the preset's: `--preset thesis` gives §5.3's Tables 5.2-5.3, the default (octospar) the
    filters matched to the sensor noise."""
    from octospar.studies.estimation_experiment import fly_setup, metrics, run_estimators, setup_config

    if duration <= 0:
        raise InputError(f"--duration: must be > 0 s (got {duration:g})")
    if dropout is not None and (dropout[0] < 0 or dropout[1] <= 0):
        raise InputError(f"--dropout: need T0 >= 0 and DURATION > 0 (got {dropout[0]:g} {dropout[1]:g})")
    cfg = setup_config(config_for(config, preset_name), disturbance=disturbance, dropout=dropout)
    series = run_estimators(cfg, fly_setup(cfg, duration, seed))
    out = metrics(series)
    if plots:
        from octospar.report import estimation_figures

        estimation_figures.ukf_states(series, plots)
        estimation_figures.akf_force(series, plots)
    if json_out:
        emit(out)
        return
    console.print(f"position RMSE: measured {out['rmse_meas_p_m']:.4f} m, UKF {out['rmse_est_p_m']:.4f} m")
    console.print(f"quaternion RMSE: measured {out['rmse_meas_q']:.4f}, UKF {out['rmse_est_q']:.4f}")
    lo, hi = out["nis_band"]
    console.print(f"mean NIS {out['nis_mean']:.4g} (95 % band for 7 dof: {lo:.3f} .. {hi:.3f})")
    console.print(f"AKF force RMSE {out['akf_rmse_N']:.4f} N; NaN count {out['nan_count']}")


@app.command("tune-ukf")
def tune_ukf_cmd(
    config: ConfigOpt = None,
    preset_name: PresetOpt = None,
    levels: Annotated[
        int | None, typer.Option("--levels", metavar="N", help="Grid points per parameter and level.")
    ] = None,
    resolutions: Annotated[
        list[float] | None,
        typer.Option("--resolution", metavar="DECADES", help="Spacing of a grid level [decades]; repeat per level."),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            metavar="N",
            min=0,
            help="Filter runs at once, each in a worker process (0 or 1: "
            "one after another); default the config's ukf_tuning.workers.",
        ),
    ] = None,
    seed: Annotated[
        int,
        typer.Option(
            "--seed", min=0, metavar="N", help="Seed of the recorded flight tuned on (from 10,000: reserved)."
        ),
    ] = 0,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            metavar="DIR",
            help="Write the tuned config into DIR/ukf.yaml; a path ending in .yaml is the file itself.",
        ),
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Grid-search the UKF's Q/R diagonal (§5.3, App. G.5.3); the result is a config file."""
    from octospar.params.seeds import reserved_message
    from octospar.studies.ukf_tuning import tune_ukf

    reserved = reserved_message([seed])
    if reserved is not None:
        raise InputError(f"--seed: {reserved}")
    options = {"--levels": ("levels", levels), "--resolution": ("resolutions", resolutions or None),
               "--workers": ("workers", None if workers is None else max(workers, 1))}  # fmt: skip
    cfg = with_options(config_for(config, preset_name), "ukf_tuning", options)
    path = out_file(out, "ukf.yaml")
    if path is not None and path.exists():
        raise InputError(f"--out: {path} exists; not overwriting it")
    r = tune_ukf(cfg, seed=seed)
    tuned = dataclasses.replace(cfg, ukf=r.settings)
    if path is not None:
        path.write_text(yaml.safe_dump({"ukf": to_dict(tuned)["ukf"]}, sort_keys=False))
    result = {
        "log10": r.exponents,
        "ukf": to_dict(tuned)["ukf"],
        "sse": r.sse,
        "sse_with_config_ukf": r.baseline_sse,
        "held_out_seed": r.held_out_seed,
        "held_out_sse": r.held_out_sse,
        "held_out_sse_with_config_ukf": r.held_out_baseline_sse,
        "table_5_2_log10": TABLE_5_2,
        "evaluations": r.evaluations,
        "elapsed_s": r.elapsed_s,
        "levels": r.levels,
        "config_file": str(path) if path else None,
    }
    if json_out:
        emit(result)
        return
    for name, e in r.exponents.items():
        console.print(f"{name}: 10^{e:+.2f}   (Table 5.2: 10^{TABLE_5_2[name]:+.2f})")
    console.print(f"SSE {r.sse:.4f} (with the config's UKF: {r.baseline_sse:.4f}); "
                  f"{r.evaluations} evaluations in {r.elapsed_s:.1f} s")  # fmt: skip
    console.print(f"held out (seed {r.held_out_seed}): SSE {r.held_out_sse:.4f} "
                  f"(with the config's UKF: {r.held_out_baseline_sse:.4f})")  # fmt: skip
    if path:
        console.print(f"tuned config written to {path}")

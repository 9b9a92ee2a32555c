"""Commands of the estimators: estimate, tune-ukf."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated

import typer
import yaml

from octospar.cli.app import ConfigOpt, JsonOpt, PlotsOpt, app, console, emit
from octospar.errors import InputError
from octospar.params import load_config, to_dict

TABLE_5_2 = {"Q_T": 1.6, "Q_R": -0.7, "R_T": 0.0, "R_R": 2.0}


@app.command()
def estimate(
    config: ConfigOpt = None,
    duration: Annotated[float, typer.Option("--duration", help="Run length [s].")] = 5.0,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    disturbance: Annotated[float, typer.Option("--disturbance", help="Torque variance multiplier.")] = 0.0,
    dropout: Annotated[
        tuple[float, float] | None, typer.Option("--dropout", help="T0 DURATION [s] with no measurements.")
    ] = None,
    json_out: JsonOpt = False,
    plots: PlotsOpt = None,
) -> None:
    """UKF and AKF on the §5.3 run: hover + 0.01 N along y from y = 24.75 m into the ground effect."""
    from octospar.studies.estimation_experiment import fly_setup, metrics, run_estimators, setup_config

    if duration <= 0:
        raise InputError(f"--duration: must be > 0 s (got {duration:g})")
    if dropout is not None and (dropout[0] < 0 or dropout[1] <= 0):
        raise InputError(f"--dropout: need T0 >= 0 and DURATION > 0 (got {dropout[0]:g} {dropout[1]:g})")
    cfg = setup_config(load_config(config), disturbance=disturbance, dropout=dropout)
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
    levels: Annotated[int | None, typer.Option("--levels", help="Grid points per parameter and level.")] = None,
    resolutions: Annotated[
        list[float] | None, typer.Option("--resolution", help="Spacing of a grid level [decades]; repeat.")
    ] = None,
    workers: Annotated[int | None, typer.Option("--workers", help="Parallel processes.")] = None,
    seed: Annotated[
        int, typer.Option("--seed", min=0, help="Seed of the recorded flight tuned on (below 10,000: reserved).")
    ] = 0,
    out: Annotated[Path | None, typer.Option("--out", help="Write the tuned config (YAML) here.")] = None,
    json_out: JsonOpt = False,
) -> None:
    """Grid-search the UKF's Q/R diagonal (§5.3, App. G.5.3); the result is a config file."""
    from octospar.params import from_dict
    from octospar.params.seeds import reserved_message
    from octospar.studies.ukf_tuning import tune_ukf

    reserved = reserved_message([seed])
    if reserved is not None:
        raise InputError(f"--seed: {reserved}")
    cfg = load_config(config)
    changes = {k: v for k, v in (("levels", levels), ("resolutions", resolutions), ("workers", workers)) if v}
    if changes:
        base = to_dict(cfg)
        cfg = from_dict({**base, "ukf_tuning": {**base["ukf_tuning"], **changes}}, source="options")
    if out is not None and out.exists():
        raise InputError(f"--out: {out} exists; not overwriting it")
    r = tune_ukf(cfg, seed=seed)
    tuned = dataclasses.replace(cfg, ukf=r.settings)
    if out is not None:
        out.write_text(yaml.safe_dump({"ukf": to_dict(tuned)["ukf"]}, sort_keys=False))
    result = {
        "log10": r.exponents,
        "ukf": to_dict(tuned)["ukf"],
        "sse": r.sse,
        "sse_with_config_ukf": r.baseline_sse,
        "table_5_2_log10": TABLE_5_2,
        "evaluations": r.evaluations,
        "elapsed_s": r.elapsed_s,
        "levels": r.levels,
        "config_file": str(out) if out else None,
    }
    if json_out:
        emit(result)
        return
    for name, e in r.exponents.items():
        console.print(f"{name}: 10^{e:+.2f}   (Table 5.2: 10^{TABLE_5_2[name]:+.2f})")
    console.print(f"SSE {r.sse:.4f} (with the config's UKF: {r.baseline_sse:.4f}); "
                  f"{r.evaluations} evaluations in {r.elapsed_s:.1f} s")  # fmt: skip
    if out:
        console.print(f"tuned config written to {out}")

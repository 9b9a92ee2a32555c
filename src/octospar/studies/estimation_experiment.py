"""The §5.3 estimation experiment, and running the estimators over a recorded flight.

Set-up (§5.3, Fig. 5.4): start at y = 24.75 m, just short of the ground/ceiling-effect zone,
hover plus 0.01 N along body y open loop, ground/ceiling effect on, no random torques, a still
blade (z_ref = 0). The flight is open loop, so it is simulated once and the filters are run
over its measurements afterwards: tuning the UKF never re-simulates the plant.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from octospar.design import vehicle_of
from octospar.errors import InputError
from octospar.estimation import AKFObserver, NoObserver, UKFEstimator
from octospar.model.blocks import Measurement
from octospar.model.layout import MEASUREMENT, STATE
from octospar.model.quaternion import error as quat_error
from octospar.model.vehicle import VehicleModel
from octospar.params import Config, UKFSettings
from octospar.sim.openloop import run_openloop, still_blade
from octospar.sim.result import SimResult

SETUP = {"y0": 24.75, "force_y_N": 0.01}


def setup_config(config: Config, *, disturbance: float = 0.0, dropout=None) -> Config:
    """The §5.3 configuration: still blade, ground effect on, torques x ``disturbance``."""
    cfg = still_blade(config, disturbance=disturbance)
    return dataclasses.replace(cfg, sensors=dataclasses.replace(cfg.sensors, dropout=dropout))


def fly_setup(config: Config, duration_s: float, seed: int = 0, vehicle: VehicleModel | None = None) -> SimResult:
    """Simulate the §5.3 flight (``config`` from :func:`setup_config`)."""
    d = config.sensors.dropout
    if d is not None and d[0] + d[1] > duration_s:
        raise InputError(f"the window {d[0]:g}..{d[0] + d[1]:g} s ends after the run ({duration_s:g} s)", "dropout")
    vehicle = vehicle_of(config) if vehicle is None else vehicle
    return run_openloop(config, vehicle, (0, SETUP["force_y_N"], 0, 0, 0, 0), duration_s=duration_s,
                        y0=SETUP["y0"], seed=seed)  # fmt: skip


@dataclass(frozen=True)
class EstimateSeries:
    """Estimates at the sensor times.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times (m,) [s].
    truth, ukf : numpy.ndarray
        True and estimated [x y z q0 q1 q2 q3], (m, 7).
    akf_force, true_force : numpy.ndarray
        Estimated and true ground/ceiling-effect force (m,) [N].
    nis : numpy.ndarray
        UKF normalised innovation squared per sample (nan where no update) (m,).
    """

    t: np.ndarray
    truth: np.ndarray
    measured: np.ndarray
    ukf: np.ndarray
    akf_force: np.ndarray
    true_force: np.ndarray
    nis: np.ndarray
    valid: np.ndarray

    def sse(self) -> float:
        """Sum over samples of the squared errors of all 7 outputs (§5.3's tuning score)."""
        return float(np.nansum((self.ukf - self.truth) ** 2))


def run_estimators(config: Config, result: SimResult, ukf_settings: UKFSettings | None = None,
                   vehicle: VehicleModel | None = None, with_akf: bool = True) -> EstimateSeries:  # fmt: skip
    """Run the UKF (and the AKF) over a flight's measurements (open-loop commands from ``result.info``).

    The filters are the closed loop's own blocks (:mod:`octospar.estimation.blocks`), driven the
    same way, sample by sample.
    """
    vehicle = vehicle_of(config) if vehicle is None else vehicle
    dt = 1.0 / config.sensors.rate_hz
    idx = np.rint(result.t_meas / config.simulation.dt_s).astype(int)
    truth = np.hstack([result.x[idx, STATE.slice("p")], result.x[idx, STATE.slice("q")]])
    y, valid = result.y_meas, result.meas_valid
    u = np.asarray(result.info["rotor_commands_N"])
    force_body = vehicle.cam[:3] @ u
    estimator = UKFEstimator(ukf_settings or config.ukf, config.vehicle, dt)
    observer = AKFObserver(config.akf, config.vehicle, config.rotor, vehicle, dt) if with_akf else NoObserver()
    m = len(idx)
    est, F, nis = np.full((m, 7), np.nan), np.full(m, np.nan), np.full(m, np.nan)
    started = False
    for k in range(m):
        sample = Measurement.from_vector(float(result.t_meas[k]), y[k], bool(valid[k]))
        e = estimator.step(sample, force_body)
        if e is None:
            continue
        if started and valid[k]:
            nis[k] = estimator.nis
        started = True
        F[k] = observer.step(e, sample, u)[2] if with_akf else np.nan
        est[k] = np.concatenate([e.p, e.q])
    return EstimateSeries(result.t_meas, truth, np.hstack([y[:, MEASUREMENT.slice("p")], y[:, MEASUREMENT.slice("q")]]), est, F,
                          result.f_ext_z[idx], nis, valid)  # fmt: skip


def metrics(series: EstimateSeries) -> dict:
    """The ``estimate`` JSON: RMS errors of measurements and estimates, AKF error, NIS and NaNs."""
    ok = series.valid & np.all(np.isfinite(series.ukf), axis=1)
    p_meas = np.linalg.norm(series.measured[ok, :3] - series.truth[ok, :3], axis=1)
    p_est = np.linalg.norm(series.ukf[ok, :3] - series.truth[ok, :3], axis=1)
    q_meas = np.linalg.norm(quat_error(series.measured[ok, 3:], series.truth[ok, 3:]), axis=1)
    q_est = np.linalg.norm(quat_error(series.ukf[ok, 3:], series.truth[ok, 3:]), axis=1)
    nis = series.nis[np.isfinite(series.nis)]
    start = int(np.argmax(series.valid)) if series.valid.any() else len(series.t)  # nothing is estimated before
    n = max(len(nis), 1)
    band = [float(chi2.ppf(0.025, 7 * n) / n), float(chi2.ppf(0.975, 7 * n) / n)]
    rms = lambda a: float(np.sqrt(np.mean(a**2))) if a.size else float("nan")  # noqa: E731
    return {
        "rmse_meas_p_m": rms(p_meas),
        "rmse_est_p_m": rms(p_est),
        "rmse_meas_q": rms(q_meas),
        "rmse_est_q": rms(q_est),
        "akf_rmse_N": rms(series.akf_force - series.true_force),
        "nis_mean": float(np.mean(nis)) if nis.size else float("nan"),
        "nis_band": band,
        "nan_count": int(np.isnan(series.ukf[start:]).sum() + np.isnan(series.akf_force[start:]).sum()),
        "sse": series.sse(),
        "samples": int(len(series.t)),
    }

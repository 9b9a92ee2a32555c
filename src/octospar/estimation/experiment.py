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

from octospar.errors import InputError
from octospar.estimation.akf import AKF
from octospar.estimation.ukf import UKF
from octospar.model.quaternion import error as quat_error
from octospar.params import Config, UKFSettings
from octospar.sim.openloop import run_openloop, still_blade
from octospar.sim.result import SimResult

SETUP = {"y0": 24.75, "force_y_N": 0.01}


def setup_config(config: Config, *, disturbance: float = 0.0, dropout=None) -> Config:
    """The §5.3 configuration: still blade, ground effect on, torques x ``disturbance``."""
    cfg = still_blade(config, disturbance=disturbance)
    return dataclasses.replace(cfg, sensors=dataclasses.replace(cfg.sensors, dropout=dropout))


def fly_setup(config: Config, duration_s: float, seed: int = 0) -> SimResult:
    """Simulate the §5.3 flight (``config`` from :func:`setup_config`)."""
    d = config.sensors.dropout
    if d is not None and d[0] + d[1] > duration_s:
        raise InputError(f"--dropout: the window {d[0]:g}..{d[0] + d[1]:g} s ends after the run ({duration_s:g} s)")
    return run_openloop(config, (0, SETUP["force_y_N"], 0, 0, 0, 0), duration_s=duration_s, y0=SETUP["y0"],
                        seed=seed)  # fmt: skip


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
                   cam_real: np.ndarray | None = None, with_akf: bool = True) -> EstimateSeries:  # fmt: skip
    """Run the UKF (and the AKF) over a flight's measurements (open-loop commands from ``result.info``)."""
    from octospar.sim.simulator import vehicle_cam

    cam = vehicle_cam(config.vehicle, config.rotor, config.design) if cam_real is None else cam_real
    dt = 1.0 / config.sensors.rate_hz
    idx = np.rint(result.t_meas / config.simulation.dt_s).astype(int)
    truth = np.hstack([result.x[idx, 3:6], result.x[idx, 9:13]])
    y = result.y_meas
    valid = result.meas_valid
    u = np.asarray(result.info["rotor_commands_N"])
    force_body = cam[:3] @ u
    first = np.flatnonzero(valid)[0]
    x0 = np.concatenate([y[first, 0:3], y[first, 12:16] / np.linalg.norm(y[first, 12:16])])
    ukf = UKF(ukf_settings or config.ukf, config.vehicle, dt, x0)
    akf = AKF(config.akf, config.vehicle, config.rotor, cam, dt, x0=(y[first, 5], y[first, 2], 0.0), f0=u)
    m = len(idx)
    est, F, nis = np.full((m, 7), np.nan), np.full(m, np.nan), np.full(m, np.nan)
    last_v, last_w = y[first, 3:6], y[first, 9:12]
    for k in range(first, m):
        if k > first:
            ukf.predict(last_v, last_w, force_body)
        if valid[k]:
            ukf.update(np.concatenate([y[k, 0:3], y[k, 12:16]]))
            nis[k] = ukf.nis
            last_v, last_w = y[k, 3:6], y[k, 9:12]
        if not with_akf:
            pass
        elif k > first:
            akf.step(ukf.x[3:], u, y[k, 5], ukf.x[2], measured=bool(valid[k]))
        else:
            akf.update(y[k, 5], ukf.x[2])
        est[k], F[k] = ukf.x, akf.force
    return EstimateSeries(result.t_meas, truth, np.hstack([y[:, 0:3], y[:, 12:16]]), est, F,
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

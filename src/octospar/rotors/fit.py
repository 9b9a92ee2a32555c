"""Static rotor characteristics from thrust-stand data (Eq. 2.25-2.26, Eq. 3.1-3.3).

* Eq. 2.26: thrust as a quadratic in RPM through the origin, f = a RPM^2 + b RPM (least squares).
* Eq. 3.1-3.2: with the speed squared normalised by its largest value, u = (RPM/RPM_max)^2,
  K_F and K_tau are the slopes of the regressions of thrust and torque on u through the
  origin, so K_F is the thrust the rotor gives at full command u = 1.
* Eq. 3.3: kappa = K_tau / K_F.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from octospar.rotors.thrust_stand import ThrustStandData


@dataclass(frozen=True)
class RotorFit:
    """Fitted static characteristics of one motor/propeller set.

    Attributes
    ----------
    fit_a, fit_b : float
        Eq. 2.26 coefficients: thrust [N] = fit_a RPM^2 + fit_b RPM (units N/RPM^2, N/RPM).
    fit_r2 : float
        Coefficient of determination of that fit [-].
    K_F_N, K_tau_Nm : float
        Force and torque coefficients (Eq. 3.1-3.2) [N], [N m].
    kappa_m : float
        K_tau / K_F [m].
    hover_force_N : float
        Force per rotor the hover RPM was computed for [N].
    hover_rpm : float
        Speed at which the quadratic fit gives ``hover_force_N`` [RPM] (nan if it never does).
    max_force_N, max_torque_Nm, max_rpm : float
        Largest measured thrust [N], torque [N m] and speed [RPM].
    """

    fit_a: float
    fit_b: float
    fit_r2: float
    K_F_N: float
    K_tau_Nm: float
    kappa_m: float
    hover_force_N: float
    hover_rpm: float
    max_force_N: float
    max_torque_Nm: float
    max_rpm: float


def quadratic_through_origin(rpm: np.ndarray, thrust_N: np.ndarray) -> tuple[float, float, float]:
    """Least-squares f = a RPM^2 + b RPM (Eq. 2.26); returns (a, b, R^2)."""
    A = np.column_stack([rpm**2, rpm])
    (a, b), *_ = np.linalg.lstsq(A, thrust_N, rcond=None)
    resid = thrust_N - A @ np.array([a, b])
    ss_tot = float(np.sum((thrust_N - thrust_N.mean()) ** 2))
    r2 = 1.0 - float(resid @ resid) / ss_tot if ss_tot > 0 else float("nan")
    return float(a), float(b), r2


def speed_for_force(a: float, b: float, force_N: float) -> float:
    """Positive root of a r^2 + b r = force [RPM]; nan if the fit never reaches it."""
    if a <= 0:
        return float("nan")
    return float((-b + np.sqrt(b * b + 4 * a * force_N)) / (2 * a))


def fit_rotor(data: ThrustStandData, hover_force_N: float) -> RotorFit:
    """Fit Eq. 2.26 and Eq. 3.1-3.3 to thrust-stand data.

    Parameters
    ----------
    data
        Measurements, sorted by speed.
    hover_force_N
        Mean rotor force in hover (Eq. 2.24) [N].
    """
    a, b, r2 = quadratic_through_origin(data.rpm, data.thrust_N)
    u = (data.rpm / data.rpm.max()) ** 2
    K_F = float(u @ data.thrust_N / (u @ u))
    K_tau = float(u @ data.torque_Nm / (u @ u))
    return RotorFit(
        fit_a=a,
        fit_b=b,
        fit_r2=r2,
        K_F_N=K_F,
        K_tau_Nm=K_tau,
        kappa_m=K_tau / K_F,
        hover_force_N=hover_force_N,
        hover_rpm=speed_for_force(a, b, hover_force_N),
        max_force_N=float(data.thrust_N.max()),
        max_torque_Nm=float(data.torque_Nm.max()),
        max_rpm=float(data.rpm.max()),
    )

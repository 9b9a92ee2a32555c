"""Unscented Kalman filter on position and attitude (§5.2-5.3, Table 5.2, App. G.5).

States [x y z q0 q1 q2 q3] (L = 7, 2L + 1 = 15 sigma points). The measured velocity and body
rates enter the prediction as known inputs; the acceleration comes from the commanded body
force through the same equations as the plant (Eq. 3.55):
p+ = p + v T + a T^2 / 2 with a = Q(q) F_b / m - g e - C_d v / m, and q+ = q (x) exp(w T / 2).
The measurement is the state itself (noisy p and q), so the update is the linear Kalman update
with the unscented prediction covariance. A measured quaternion is first moved to the
hemisphere of the estimate (q and -q are the same attitude), and the estimate is renormalised.

Differences from App. G.5, on purpose: the weighted sums are taken about the central sigma
point, which avoids the cancellation that W_0 = 1 - 1/alpha^2 = -1e8 otherwise causes; the
matrix square root is a Cholesky factor with an eigen-decomposition fallback (the thesis
uses eig throughout); and the gain uses the predicted covariance including Q (App. G.5.2
leaves Q out of the cross-covariance, so Q acts one step late).
"""

from __future__ import annotations

import math

import numpy as np

from octospar.estimation.symbolic import ukf_step_function, ukf_update_function
from octospar.model.codegen import FastFunction
from octospar.params import UKFSettings, Vehicle

L = 7


def sqrt_psd(A: np.ndarray) -> np.ndarray:
    """A lower-triangular S with S S^T = A; falls back to a symmetric root of the PSD part of A."""
    try:
        return np.linalg.cholesky(A)
    except np.linalg.LinAlgError:
        w, V = np.linalg.eigh(0.5 * (A + A.T))
        return V * np.sqrt(np.clip(w, 0.0, None))


def _rotate(q: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Q(q) F for rows of q (n, 4), Eq. 3.56 (valid for unnormalised q as in the thesis)."""
    q0, q1, q2, q3 = q.T
    Fx, Fy, Fz = F
    return np.column_stack([
        (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3) * Fx + 2 * (q1 * q2 - q0 * q3) * Fy + 2 * (q0 * q2 + q1 * q3) * Fz,
        2 * (q1 * q2 + q0 * q3) * Fx + (q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3) * Fy + 2 * (q2 * q3 - q0 * q1) * Fz,
        2 * (q1 * q3 - q0 * q2) * Fx + 2 * (q0 * q1 + q2 * q3) * Fy + (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3) * Fz,
    ])  # fmt: skip


def _right_multiplier(w: np.ndarray, T: float) -> np.ndarray:
    """Matrix M with q (x) exp(w T / 2) = M q (a rotation at constant body rate w for T seconds)."""
    n = float(np.linalg.norm(w))
    half = 0.5 * n * T
    s = np.sin(half) / n if n > 1e-12 else 0.5 * T
    a, (b, c, d) = np.cos(half), s * w
    return np.array([[a, -b, -c, -d], [b, a, d, -c], [c, -d, a, b], [d, c, -b, a]])


class UKF:
    """Predict/update UKF with its diagnostics kept on the object.

    Parameters
    ----------
    settings
        alpha, beta, kappa, the Q/R diagonal and the initial variance.
    vehicle
        Mass, gravity and drag used in the prediction.
    dt
        Sample time T [s].
    x0
        Initial estimate [x y z q0 q1 q2 q3].

    Attributes
    ----------
    x, P : numpy.ndarray
        Estimate (7,) and its covariance (7, 7).
    innovation, S, nis : numpy.ndarray, numpy.ndarray, float
        Last update's innovation (7,), its covariance (7, 7) and normalised innovation squared.
    """

    def __init__(self, settings: UKFSettings, vehicle: Vehicle, dt: float, x0: np.ndarray, *, compiled: bool = True):
        self.dt = dt
        self.m, self.g, self.cd = vehicle.mass_kg, vehicle.gravity_m_s2, vehicle.drag_N_s_m
        lam = settings.alpha**2 * (L + settings.kappa) - L
        self.c = L + lam
        self.Wm = np.full(2 * L + 1, 1 / (2 * self.c))
        self.Wm[0] = lam / self.c
        self.Wc = self.Wm.copy()
        self.Wc[0] += 1 - settings.alpha**2 + settings.beta
        self.Q = np.diag([settings.Q_T] * 3 + [settings.Q_R] * 4)
        self.R = np.diag([settings.R_T] * 3 + [settings.R_R] * 4)
        self.x = np.asarray(x0, dtype=float).copy()
        self.P = np.eye(L) * settings.P0
        self.innovation = np.zeros(L)
        self.S = self.R.copy()
        self.nis = float("nan")
        self.fallbacks = 0  # steps the numpy reference code had to take over
        self._p = np.array([self.c, self.Wm[0], self.Wm[1], self.Wc[0], self.Wc[1], self.m, self.g, self.cd, dt])
        self._qd, self._rd = np.diag(self.Q).copy(), np.diag(self.R).copy()
        self._step: FastFunction | None = None  # the prediction, and the update where asked, in one call
        self._update: FastFunction | None = None  # the update alone, built at its first use
        self._compiled = compiled
        if compiled:
            self._step = step = FastFunction(ukf_step_function(), kind="estimation")
            # the constant inputs stay in their buffers: the calls pass None for them
            step.inputs[5][...], step.inputs[6][...], step.inputs[9][...] = self._qd, self._p, self._rd

    def sigma_points(self) -> np.ndarray:
        """The 2L + 1 sigma points about the estimate, shape (15, 7)."""
        root = sqrt_psd(self.c * self.P).T  # rows are the columns of sqrt(c P)
        return np.vstack([self.x, self.x + root, self.x - root])

    def predict(self, velocity: np.ndarray, rates: np.ndarray, force_body: np.ndarray) -> None:
        """Propagate one sample with measured velocity [m/s] and body rates [rad/s] and the
        commanded body force [N]."""
        if self._step is not None:  # None: Q, p and R as set; the update runs on the last measurement, unused
            x, P = self._step(self.x, self.P, velocity, rates, force_body, None, None, None, None, None, 0.0)[:2]
            if math.isfinite(x.sum() + P.sum()):
                self.x, self.P = x.copy(), P.copy()
                return
            self.fallbacks += 1
        self._predict_numpy(velocity, rates, force_body)

    def _predict_numpy(self, velocity: np.ndarray, rates: np.ndarray, force_body: np.ndarray) -> None:
        X = self.sigma_points()
        T = self.dt
        acc = _rotate(X[:, 3:], force_body) / self.m - self.cd * velocity / self.m
        acc[:, 2] -= self.g
        Y = np.empty_like(X)
        Y[:, :3] = X[:, :3] + velocity * T + 0.5 * T * T * acc
        Y[:, 3:] = X[:, 3:] @ _right_multiplier(rates, T).T
        D = Y - Y[0]
        mean = Y[0] + self.Wm @ D
        E = Y - mean
        self.x = mean
        self.P = (E.T * self.Wc) @ E + self.Q
        self._normalise()

    def update(self, measured: np.ndarray) -> None:
        """Correct with a measurement of [x y z q0 q1 q2 q3]."""
        if self._compiled and self._update is None:
            self._update = FastFunction(ukf_update_function(), kind="estimation")
            self._update.inputs[3][...] = self._rd  # constant: the calls pass None for it
        if self._update is not None:
            x, P, nu, S, nis = self._update(self.x, self.P, measured, None)  # None: R as set
            if math.isfinite(x.sum() + P.sum()):
                self.x, self.P, self.innovation, self.S = x.copy(), P.copy(), nu.copy(), S.copy()
                self.nis = float(nis[0])
                return
            self.fallbacks += 1
        self._update_numpy(measured)

    def predict_update(self, velocity: np.ndarray, rates: np.ndarray, force_body: np.ndarray, position: np.ndarray,
                       attitude: np.ndarray) -> None:  # fmt: skip
        """:meth:`predict`, then :meth:`update` with the measured position [m] and attitude quaternion (one
        native call where compiled; the two steps one by one where it gives non-finite numbers)."""
        if self._step is not None:  # None: Q, p and R as set
            x, P, nu, S, nis = self._step(self.x, self.P, velocity, rates, force_body, None, None, position, attitude,
                                          None, 1.0)  # fmt: skip
            if math.isfinite(x.sum() + P.sum()):
                self.x, self.P, self.innovation, self.S = x.copy(), P.copy(), nu.copy(), S.copy()
                self.nis = float(nis[0])
                return
        self.predict(velocity, rates, force_body)
        self.update(np.concatenate([position, attitude]))

    def _update_numpy(self, measured: np.ndarray) -> None:
        z = np.array(measured, dtype=float)
        if z[3:] @ self.x[3:] < 0:
            z[3:] = -z[3:]
        nu = z - self.x
        S = self.P + self.R
        K = np.linalg.solve(S, self.P).T  # P S^-1 (both symmetric)
        self.x = self.x + K @ nu
        self.P = self.P - K @ S @ K.T
        self.P = 0.5 * (self.P + self.P.T)
        self.innovation, self.S = nu, S
        self.nis = float(nu @ np.linalg.solve(S, nu))
        self._normalise()

    def _normalise(self) -> None:
        self.x[3:] /= np.linalg.norm(self.x[3:])

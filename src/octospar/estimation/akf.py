"""Augmented Kalman filter for the ground/ceiling-effect force (§5.4, Eq. 5.35-5.44, Table 5.3).

States [z', z, F_ext,z]; the disturbance is a random walk (Eq. 5.40). The prediction uses the
z row of Eq. 3.55 with the rotor forces from the discrete rotor model of Eq. 3.8 (E8):
f_p(n) = b0 f_des(n) + a1 f_p(n-1) + a2 f_p(n-2), and forward-Euler discretisation
(Eq. 5.31-5.33). B therefore changes every step with q and the rotor history; the part that
does not multiply f_des (gravity, the rotor history) enters as a known offset.

``variant``: ``thesis`` takes only the body-z force F_z = V_z f_p rotated by Q_33(q) (Eq. 5.35);
``full`` uses the whole rotated force, Q_3:(q) V_F f_p, which is what the plant does.
"""

from __future__ import annotations

import numpy as np

from octospar.estimation.symbolic import akf_step_function
from octospar.model.codegen import FastFunction
from octospar.model.rotors import second_order_coefficients
from octospar.params import AKFSettings, Rotor, Vehicle

C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


class AKF:
    """Predict/update AKF.

    Parameters
    ----------
    settings
        M, N, variant and the initial variance.
    vehicle, rotor
        Mass, gravity, drag; the discrete rotor model's zeta and omega_n.
    cam_real
        Real CAM (6, N): its force rows turn rotor forces into the body force.
    dt
        Sample time [s].
    x0
        Initial [z', z, F_ext,z].
    f0
        Rotor forces at the start (the discrete rotor model's history) [N].
    """

    def __init__(self, settings: AKFSettings, vehicle: Vehicle, rotor: Rotor, cam_real: np.ndarray,
                 dt: float, x0=(0.0, 0.0, 0.0), f0=None, *, compiled: bool = True):  # fmt: skip
        m, cd = vehicle.mass_kg, vehicle.drag_N_s_m
        self.dt, self.m, self.g = dt, m, vehicle.gravity_m_s2
        self.A = np.eye(3) + dt * np.array([[-cd / m, 0, 1 / m], [1, 0, 0], [0, 0, 0]])
        self.M, self.N = np.diag(settings.M), np.diag(settings.N)
        self.full = settings.variant == "full"
        self.VF = np.asarray(cam_real)[:3]
        c = second_order_coefficients(rotor, dt)
        self.b0, self.a1, self.a2 = c.b0, c.a1, c.a2
        self.x = np.asarray(x0, dtype=float).copy()
        self.P = np.eye(3) * settings.P0
        f0 = np.zeros(self.VF.shape[1]) if f0 is None else np.asarray(f0, dtype=float)
        self.f1, self.f2 = f0.copy(), f0.copy()
        self.innovation = np.zeros(2)
        self.nis = float("nan")
        self._p = np.array([m, cd, self.g, dt, c.b0, c.a1, c.a2, float(self.full), *settings.M, *settings.N])
        self._fast = FastFunction(akf_step_function(self.VF.shape[1]), kind="estimation") if compiled else None
        if self._fast is not None:  # the constant inputs stay in their buffers: the calls pass None for them
            self._fast.inputs[6][...], self._fast.inputs[10][...] = self.VF, self._p

    def step(self, q: np.ndarray, f_des: np.ndarray, z_rate: float, z: float, measured: bool = True) -> None:
        """:meth:`predict` then, if ``measured``, :meth:`update`, in one native call."""
        if self._fast is None:
            self.predict(q, f_des)
            if measured:
                self.update(z_rate, z)
            return
        x, P, f_p, nu, nis = self._fast(self.x, self.P, q, f_des, self.f1, self.f2, None, z_rate, z,
                                        1.0 if measured else 0.0, None)  # fmt: skip
        self.f2, self.f1 = self.f1, f_p.copy()
        self.x, self.P = x.copy(), P.copy()
        if measured:
            self.innovation, self.nis = nu.copy(), float(nis[0])

    def predict(self, q: np.ndarray, f_des: np.ndarray) -> None:
        """One step with attitude q and the rotor commands f_des [N]."""
        f_p = self.b0 * f_des + self.a1 * self.f1 + self.a2 * self.f2
        self.f2, self.f1 = self.f1, f_p
        q0, q1, q2, q3 = q
        if self.full:
            row = np.array([2 * (q1 * q3 - q0 * q2), 2 * (q0 * q1 + q2 * q3), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3])
            fz = row @ (self.VF @ f_p)
        else:
            fz = (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3) * (self.VF[2] @ f_p)
        self.x = self.A @ self.x
        self.x[0] += self.dt * (fz / self.m - self.g)
        self.P = self.A @ self.P @ self.A.T + self.M

    def update(self, z_rate: float, z: float) -> None:
        """Correct with measured z' [m/s] and z [m]."""
        nu = np.array([z_rate, z]) - self.x[:2]
        S = self.P[:2, :2] + self.N
        K = np.linalg.solve(S, self.P[:2, :]).T  # P C^T S^-1
        self.x = self.x + K @ nu
        self.P = self.P - K @ C @ self.P
        self.innovation = nu
        self.nis = float(nu @ np.linalg.solve(S, nu))

    @property
    def force(self) -> float:
        """Estimated extra global-z force F_ext,z [N]."""
        return float(self.x[2])

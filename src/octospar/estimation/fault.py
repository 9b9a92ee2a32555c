"""Detection of a failed or degraded rotor from the IMU: the realised wrench against the commanded one.

Every sample, the body wrench the IMU shows (m (a + g e_z) + C_d v in body axes, J w' + w x J w with
w' differenced between samples) is compared with the wrench the rotor commands give through the
rotors' own lag and dead time and the CAM. When rotor i stops giving (part of) its modelled force
f_i, the residual r is -V_i of the missing force, with no observer lag in between: 30 ms after a
failure the missing force moves the vehicle by 1.3-1.7 m/s^2 against an accelerometer noise of
0.1 m/s^2.

r is taken against a slow baseline of itself (time constant ``baseline_s``), so that what is carried
for seconds (a heavier vehicle, rotors a few percent weak, a wall's ground effect) is not read as a
rotor lost now, and divided, entry by entry, by its own running standard deviation (both robust: a
sample far out moves them by at most 3 sigma). The whitened residual, averaged over ``window_s``, is
compared with every rotor's whitened signature -V_i f_i: the share of it that s_i explains is cos^2
of their angle (the angle below 90 degrees: a rotor that gives more than asked is not a lost one). A
rotor is declared faulty when the residual's norm exceeds ``threshold`` (in standard deviations), one
signature explains at least ``min_explained`` of it, and explains more than every other signature
by ``separation``^2 (sigma^2: the log-likelihood ratio of the two, doubled), the same rotor, for
``persistence_s``. The separation matters for the pairs of rotors whose loss takes away the same
force (rotors 1 and 6, 2 and 5, 3 and 8, 4 and 7 of the default design, one pushing where the other
pulls): only their torques, which the random body torques blur, tell them apart.
The baseline and the spread are learnt from ``arm_after_s`` / 2 on (the attitude estimate's own
start-up moves the residual by up to 1.8 N in the first 0.2 s), and the watch starts at ``arm_after_s``.
A drop-out of every sensor starts that clock again (the attitude estimate must find itself anew) and
empties the window and the candidate: what the detector saw before it counts for nothing after it.
"""

from __future__ import annotations

import math

import numpy as np

from octospar.estimation.blocks import RotorResponse
from octospar.estimation.symbolic import residual_function, residual_statistics_function
from octospar.model.blocks import Estimate, Measurement, all_finite
from octospar.model.codegen import FastFunction
from octospar.model.quaternion import rotation_np
from octospar.params import FaultDetection, Rotor, Vehicle


def _body_torque(J: tuple[float, float, float], w: np.ndarray, w_prev: np.ndarray, dt: float) -> np.ndarray:
    """J w' + w x J w [N m] for a diagonal J [kg m^2], w' = (w - w_prev) / dt and w x J w at their mean [rad/s].

    In Python floats, each entry by the same operations in the same order as the numpy expression
    ``J * (w - w_prev) / dt + np.cross(m, J * m)`` with ``m = 0.5 * (w + w_prev)``, so the same bits, without
    a numpy call per 3-vector.
    """
    (a0, a1, a2), (b0, b1, b2) = w.tolist(), w_prev.tolist()
    J0, J1, J2 = J
    m0, m1, m2 = 0.5 * (a0 + b0), 0.5 * (a1 + b1), 0.5 * (a2 + b2)
    h0, h1, h2 = J0 * m0, J1 * m1, J2 * m2
    return np.array([J0 * (a0 - b0) / dt + (m1 * h2 - m2 * h1),
                     J1 * (a1 - b1) / dt + (m2 * h0 - m0 * h2),
                     J2 * (a2 - b2) / dt + (m0 * h1 - m1 * h0)])  # fmt: skip


def _window_mean(rows: np.ndarray) -> np.ndarray:
    """The mean of the rows, summed in order as np.mean(rows, axis=0) sums them (the same bits, without
    numpy's pairwise summation)."""
    total = rows[0]
    for row in rows[1:]:
        total = total + row
    return total / len(rows)


class WrenchResidual:
    """The body wrench an IMU sample shows, less the wrench the rotor commands give.

    Parameters
    ----------
    vehicle, rotor
        Believed mass, inertia, drag, gravity; the rotors' time constant and dead time.
    cam
        The CAM (6, N) [-, m].
    dt
        Sensor period [s].
    compiled
        Compute the residual in one native call (CasADi-generated C) instead of numpy.
    """

    def __init__(self, vehicle: Vehicle, rotor: Rotor, cam: np.ndarray, dt: float, *, compiled: bool = True):
        self.m, self.drag = vehicle.mass_kg, vehicle.drag_N_s_m
        self.g = np.array([0.0, 0.0, vehicle.gravity_m_s2])
        self.J = np.asarray(vehicle.inertia_kg_m2, dtype=float)
        self._J = tuple(self.J.tolist())
        self.cam, self.dt = np.asarray(cam, dtype=float), dt
        self._cam_force, self._cam_torque = self.cam[:3], self.cam[3:]
        self.rotors = RotorResponse(rotor, dt)
        self._w: np.ndarray | None = None
        self._fast = FastFunction(residual_function(self.cam.shape[1]), kind="estimation") if compiled else None
        if self._fast is not None:  # the constant inputs stay in their buffers: the calls pass None for them
            self._fast.inputs[7][...] = self.cam
            self._fast.inputs[8][...] = [self.m, self.drag, vehicle.gravity_m_s2, dt, self.rotors.a, *self._J]

    @property
    def forces(self) -> np.ndarray | None:
        """The rotor forces the commands give now [N] (None before the first sample)."""
        return self.rotors.forces

    def step(self, m: Measurement, estimate: Estimate, commands: np.ndarray) -> np.ndarray | None:
        """Residual wrench [body force N, body torque N m] of this sample (None where there is none).

        Parameters
        ----------
        m
            The sample (its a [m/s^2, inertial] and w [rad/s]).
        estimate
            The state estimate (its attitude q and velocity v [m/s], for the drag).
        commands
            Rotor force commands acting from this sample on [N].
        """
        w_prev, self._w = self._w, (m.w.copy() if m.valid else None)
        rotors = self.rotors
        if self._fast is not None and rotors.forces is not None and w_prev is not None and m.valid:
            before = rotors.forces  # the rotors' lag in the same native call
            forces, r = self._fast(m.a, estimate.v, estimate.q, m.w, w_prev, before, rotors.push(commands), None, None)
            rotors.forces = forces.copy()
            return r.copy()
        step = rotors.step(commands)
        if step is None or w_prev is None or not m.valid:
            return None
        before, forces = step
        world = self.m * (m.a + self.g) + self.drag * estimate.v
        force = rotation_np(estimate.q).T @ world
        torque = _body_torque(self._J, m.w, w_prev, self.dt)
        out = np.empty(6)
        out[:3] = force - self._cam_force @ forces
        out[3:] = torque - self._cam_torque @ (0.5 * (before + forces))
        return out


class FaultDetector:
    """Watches the IMU residual and names the faulty rotor once.

    Parameters
    ----------
    settings
        Threshold, explained share, persistence, baseline, window.
    vehicle, rotor
        Believed vehicle and rotor parameters (for :class:`WrenchResidual`).
    cam
        The CAM (6, N) the controller believes [-, m].
    dt
        Sensor period [s].
    compiled
        Compute the residual and its statistics in native calls (CasADi-generated C) instead of numpy.
    """

    def __init__(self, settings: FaultDetection, vehicle: Vehicle, rotor: Rotor, cam: np.ndarray, dt: float, *,
                 compiled: bool = True):  # fmt: skip
        self.settings = settings
        self.cam = np.asarray(cam, dtype=float)
        self.residual = WrenchResidual(vehicle, rotor, cam, dt, compiled=compiled)
        self._stats = FastFunction(residual_statistics_function(), kind="estimation") if compiled else None
        self.rotor: int | None = None  #: the faulty rotor (0-based), once detected
        self.time_s: float | None = None  #: when it was detected [s]
        self.remaining_N = 0.0  #: the force the rotor still gave then, estimated [N]
        self._candidate: int | None = None
        self._since = 0.0
        self._mean: np.ndarray | None = None
        self._var = np.zeros(6)
        self._count = 0
        self._window = np.zeros((max(1, round(settings.window_s / dt)), 6))  # the newest row last
        self._filled = 0  # the rows of the window in use (the last ones)
        self._start = 0.0  # the start, or the end of the last drop-out of the IMU [s]

    def statistics_inputs(self) -> tuple[float, float]:
        """The baseline's weight alpha and the robust flag (1 or 0) that the next residual's statistics take: a
        plain mean at first, and the deviation bounded by 3 sigma once there is a spread to bound it by."""
        count = self._count + 1
        return max(1.0 / count, self.residual.dt / self.settings.baseline_s), 1.0 if count > 10 else 0.0

    def step(self, m: Measurement, estimate: Estimate, commands: np.ndarray) -> int | None:
        """The faulty rotor (0-based) at the sample it is detected, else None.

        Parameters
        ----------
        m
            The sample.
        estimate
            The state estimate (attitude, velocity).
        commands
            Rotor force commands acting from this sample on [N].
        """
        r = self.residual.step(m, estimate, commands)
        if not m.valid:  # re-arm: nothing from before the drop-out may complete a detection after it
            self._start = m.t
            self._filled = 0
            self._candidate = None
        since = m.t - self._start
        if r is None or self.rotor is not None or not all_finite(r) or since < self.settings.arm_after_s / 2:
            return None
        if self._mean is None:
            self._mean = r.copy()
        alpha, robust = self.statistics_inputs()
        self._count += 1
        if self._stats is not None:  # the same operations in one native call
            d, sigma, mean, var, z = self._stats(r, self._mean, self._var, alpha, robust)
            d, sigma, z_now, self._mean[:], self._var[:] = d.copy(), sigma.copy(), z.copy(), mean, var
        else:
            d = r - self._mean
            sigma = np.sqrt(self._var)
            bound = 3 * sigma if robust else np.abs(d)
            self._mean += alpha * np.minimum(np.maximum(d, -bound), bound)  # np.clip's values, without its cost
            self._var += alpha * (np.minimum(d**2, bound**2) - self._var)
            z_now = None
        if since < self.settings.arm_after_s or any(s <= 0 for s in sigma.tolist()):
            return None
        window = self._window
        window[:-1] = window[1:]
        window[-1] = d / sigma if z_now is None else z_now
        self._filled = k = min(self._filled + 1, len(window))
        z = _window_mean(window[len(window) - k :]) * math.sqrt(k)
        forces = self.residual.forces
        assert forces is not None  # set by the first sample, which gives no residual
        return self.judge(m.t, z, d, sigma, forces)

    def judge(self, t: float, z: np.ndarray, d: np.ndarray, sigma: np.ndarray, forces: np.ndarray, *,
              below: bool = False) -> int | None:  # fmt: skip
        """The faulty rotor (0-based) if the window's whitened residual z names one for long enough, else None.

        Parameters
        ----------
        t
            Time of the sample [s].
        z
            The window's whitened mean times the square root of its length [-].
        d, sigma
            The sample's residual less the baseline, and the spread [N, N m].
        forces
            The rotor forces the commands give now [N].
        below
            z is known to be well within the threshold (no rotor to look for).
        """
        best = None if below or float(z @ z) <= self.settings.threshold**2 else self._best(z, sigma, forces)
        if best != self._candidate:
            self._candidate, self._since = best, t
        if best is None:
            return None
        if t - self._since >= self.settings.persistence_s - 1e-9:
            self.rotor, self.time_s = best, t
            sig = -self.cam[:, best] / sigma
            missing = float(sig @ (d / sigma)) / float(sig @ sig)  # least squares on the latest sample
            f = forces[best]  # it gives between nothing and its modelled force (which may be negative)
            self.remaining_N = float(np.clip(f - missing, min(f, 0.0), max(f, 0.0)))
            return best
        return None

    def _best(self, z: np.ndarray, sigma: np.ndarray, forces: np.ndarray) -> int | None:
        """The rotor whose whitened signature explains the whitened residual z, if one does enough."""
        norm2 = float(z @ z)
        sig = -(self.cam * forces) / sigma[:, None]
        dots, sizes = sig.T @ z, np.einsum("ij,ij->j", sig, sig)
        fit = np.where((sizes > 0) & (dots > 0), dots**2 / np.maximum(sizes, 1e-300), 0.0)  # explained, sigma^2
        j, second = np.argsort(fit)[::-1][:2]
        if fit[j] < self.settings.min_explained * norm2 or fit[j] - fit[second] < self.settings.separation**2:
            return None
        return int(j)

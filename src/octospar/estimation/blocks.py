"""The estimators as loop blocks: :class:`~octospar.model.blocks.StateEstimator` and
:class:`~octospar.model.blocks.DisturbanceObserver` implementations.

The same objects run in the closed loop and over a recorded flight (the §5.3 experiment, the
UKF grid search), so both drive the filters the same way:

* the UKF starts at the first valid measurement (its p and normalised q), predicts every
  sample with the last measured velocity and rates and the commanded body force, and
  updates when the sample is valid;
* the AKF starts at the same sample from the measured z' and z and the rotor commands, then
  predicts and (when valid) updates every sample with the UKF's q and z and the measured z'.

:class:`ModelPrediction` is what the loop flies on while no sensor delivers (``loop.dropout_mode:
predict``): the one rigid-body model, believed, on the loop's own rotor commands.
"""

from __future__ import annotations

import collections
import functools
import math

import casadi as ca
import numpy as np

from octospar.estimation.akf import AKF
from octospar.estimation.ukf import UKF
from octospar.model.blocks import Estimate, Measurement
from octospar.model.codegen import FastFunction
from octospar.model.rigid_body import rhs
from octospar.model.vehicle import VehicleModel
from octospar.params import AKFSettings, Rotor, UKFSettings, Vehicle


class UKFEstimator:
    """UKF on [p, q] with the measured velocity and rates passed through (§5.2).

    Parameters
    ----------
    settings, vehicle
        Table 5.2's tuning; mass, gravity and drag for the prediction.
    dt
        Sensor period [s].
    """

    def __init__(self, settings: UKFSettings, vehicle: Vehicle, dt: float, *, compiled: bool = True):
        self.settings, self.vehicle, self.dt, self.compiled = settings, vehicle, dt, compiled
        self.ukf: UKF | None = None
        self.v = np.zeros(3)
        self.w = np.zeros(3)

    def reset(self) -> None:
        """Start again at the next valid measurement."""
        self.ukf = None

    @property
    def nis(self) -> float:
        """NIS of the last update (nan before the first)."""
        return self.ukf.nis if self.ukf is not None else float("nan")

    def step(self, m: Measurement, body_force: np.ndarray) -> Estimate | None:
        """Predict with the last measured v, w and ``body_force`` [N]; update if ``m`` has its position fix
        (without it, v is integrated from the measured acceleration and w taken as measured)."""
        if self.ukf is None:
            if not m.position_valid:
                return None
            x0 = np.concatenate([m.p, m.q / np.linalg.norm(m.q)])
            self.ukf = UKF(self.settings, self.vehicle, self.dt, x0, compiled=self.compiled)
            self.v, self.w = m.v, m.w
        elif m.position_valid:
            self.ukf.predict_update(self.v, self.w, body_force, m.p, m.q)
            self.v, self.w = m.v, m.w
        else:
            self.ukf.predict(self.v, self.w, body_force)
            if m.valid:  # no position fix, the IMU still there: dead-reckon v on the measured acceleration
                self.v, self.w = self.v + m.a * self.dt, m.w
        x = self.ukf.x
        return Estimate(m.t, x[:3], self.v, x[3:], self.w, covariance=self.ukf.P)


class MeasuredState:
    """No filter: the raw measurement (quaternion normalised), held through invalid samples."""

    def __init__(self) -> None:
        self.last: Estimate | None = None

    def reset(self) -> None:
        """Forget the held sample."""
        self.last = None

    def step(self, m: Measurement, body_force: np.ndarray) -> Estimate | None:
        """The measurement as an estimate, or the last valid one (dead-reckoned on the IMU without a fix)."""
        if m.position_valid:
            self.last = Estimate(m.t, m.p, m.v, m.q / np.linalg.norm(m.q), m.w)
        elif m.valid and self.last is not None:
            dt = m.t - self.last.t
            self.last = Estimate(m.t, self.last.p + self.last.v * dt, self.last.v + m.a * dt,
                                 m.q / np.linalg.norm(m.q), m.w)  # fmt: skip
        return self.last


class AKFObserver:
    """The AKF's F_ext,z as a 6-vector external wrench [0, 0, F_ext,z, 0, 0, 0] (§5.4).

    Parameters
    ----------
    settings, vehicle, rotor
        Table 5.3's tuning; mass, gravity, drag; the discrete rotor model.
    model
        The vehicle (its CAM's force rows).
    dt
        Sensor period [s].
    """

    def __init__(self, settings: AKFSettings, vehicle: Vehicle, rotor: Rotor, model: VehicleModel, dt: float,
                 *, compiled: bool = True):  # fmt: skip
        self.args = (settings, vehicle, rotor, model.cam, dt)
        self.compiled = compiled
        self.akf: AKF | None = None

    def reset(self) -> None:
        """Start again at the next call."""
        self.akf = None

    def rotor_lost(self, index: int, remaining_N: float) -> None:
        """Start again: the filter's force state carried the lost rotor's share."""
        self.reset()

    def step(self, estimate: Estimate, m: Measurement, rotor_forces: np.ndarray) -> np.ndarray:
        """External wrench after this sample [N, N m]."""
        if self.akf is None:
            self.akf = AKF(*self.args, x0=(m.v[2], m.p[2], 0.0), f0=rotor_forces, compiled=self.compiled)
        else:
            self.akf.step(estimate.q, rotor_forces, estimate.v[2], estimate.p[2], measured=m.position_valid)
        w = np.zeros(6)
        w[2] = self.akf.force
        return w


class NoObserver:
    """No disturbance estimate: the external wrench is zero."""

    def reset(self) -> None:
        """Nothing to forget."""

    def rotor_lost(self, index: int, remaining_N: float) -> None:
        """Nothing to correct."""

    def step(self, estimate: Estimate, m: Measurement, rotor_forces: np.ndarray) -> np.ndarray:
        """Zero wrench."""
        return np.zeros(6)


class RotorResponse:
    """The rotor forces that commands give through the rotors' lag and dead time, sample by sample.

    Parameters
    ----------
    rotor
        Believed time constant and dead time.
    dt
        Sample period [s].
    """

    def __init__(self, rotor: Rotor, dt: float):
        self.a = math.exp(-dt / rotor.time_constant_s)
        self._b = 1 - self.a  # the step's weight of the command acting
        self.delay = round(rotor.dead_time_s / dt)
        self.forces: np.ndarray | None = None  #: the rotor forces now [N]
        self._queue: collections.deque = collections.deque()

    def step(self, commands: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The forces at the last sample and at this one [N] (None at the first call, which starts the
        model at ``commands``).

        Parameters
        ----------
        commands
            Rotor force commands acting from this sample on [N].
        """
        commands = np.asarray(commands, dtype=float)
        if self.forces is None:
            self.forces = commands.copy()
            self._queue.extend([commands.copy()] * self.delay)
            return None
        before = self.forces
        self.forces = self.a * before + self._b * self.push(commands)
        return before, self.forces

    def acting(self, commands: np.ndarray) -> np.ndarray:
        """The commands that :meth:`push` of ``commands`` would return [N], without queueing them."""
        return self._queue[0] if self._queue else commands

    def push(self, commands: np.ndarray) -> np.ndarray:
        """Queue the commands and return the one acting now, for a caller that advances :attr:`forces` itself.

        Parameters
        ----------
        commands
            Rotor force commands of this sample [N].

        Returns
        -------
        numpy.ndarray
            The commands queued the dead time ago, acting from this sample on [N].

        Raises
        ------
        RuntimeError
            Before the first :meth:`step`, which fills the queue.
        """
        if self.forces is None:
            raise RuntimeError("RotorResponse.push before the first step: the dead time's queue is empty")
        self._queue.append(np.array(commands, dtype=float))
        return self._queue.popleft()


def _rigid_body_step(vehicle: Vehicle, cam: np.ndarray, dt: float) -> ca.Function:
    """(x, rotor forces at the start and the end, external wrench) -> x after ``dt`` [s]: RK4 on
    :func:`~octospar.model.rigid_body.rhs`, the forces linear in between."""
    return _built_rigid_body_step(vehicle, tuple(map(tuple, cam.tolist())), dt)


@functools.lru_cache(maxsize=16)
def _built_rigid_body_step(vehicle: Vehicle, rows: tuple[tuple[float, ...], ...], dt: float) -> ca.Function:
    """:func:`_rigid_body_step` for the CAM of these rows (built once per process and arguments)."""
    cam = np.array(rows, dtype=float)
    n = cam.shape[1]
    x, f0, f1, ext = ca.SX.sym("x", 13), ca.SX.sym("f0", n), ca.SX.sym("f1", n), ca.SX.sym("ext", 6)
    kw = dict(mass=vehicle.mass_kg, inertia=vehicle.inertia_kg_m2, drag=vehicle.drag_N_s_m,
              gravity=vehicle.gravity_m_s2)  # fmt: skip

    def deriv(state, f):
        w = ca.mtimes(ca.DM(cam), f)
        return rhs(state, w[:3], w[3:] + ext[3:], force_world_extra=ext[:3], **kw)

    mid = 0.5 * (f0 + f1)
    k1 = deriv(x, f0)
    k2 = deriv(x + dt / 2 * k1, mid)
    k3 = deriv(x + dt / 2 * k2, mid)
    k4 = deriv(x + dt * k3, f1)
    return ca.Function("dropout_step", [x, f0, f1, ext], [x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


class ModelPrediction:
    """The believed rigid body flown on the loop's own rotor commands, for when nothing is measured.

    Parameters
    ----------
    vehicle, rotor
        Believed mass, inertia, drag, gravity; the rotors' time constant and dead time.
    cam
        The CAM (6, N) [-, m].
    dt
        Sensor period [s].
    """

    def __init__(self, vehicle: Vehicle, rotor: Rotor, cam: np.ndarray, dt: float):
        self.rotors = RotorResponse(rotor, dt)
        self._step = FastFunction(_rigid_body_step(vehicle, np.asarray(cam, dtype=float), dt), compiled=False)

    def step(self, t: float, commands: np.ndarray, last: Estimate | None) -> Estimate | None:
        """``last`` one sensor period on, at ``t`` [s] (None without ``last``); every sample, so that the
        rotor model follows the commands.

        Parameters
        ----------
        t
            Time of this sample [s].
        commands
            Rotor force commands acting from this sample on [N].
        last
            The estimate of the sample before [m, m/s, -, rad/s]: its external force [N] is held, its
            external torque taken as zero (what the observer sees there is mostly the random body
            torques, new every 10 ms: held, the controller kept fighting a torque that was gone).
        """
        forces = self.rotors.step(commands)
        if last is None or forces is None:
            return None
        ext = np.r_[last.wrench_ext[:3], np.zeros(3)]
        x = np.r_[last.v, last.p, last.w, last.q]
        x = np.array(self._step(x, forces[0], forces[1], ext)[0])
        q = x[9:] / np.linalg.norm(x[9:])
        return Estimate(t, x[3:6], x[:3], q, x[6:9], ext)

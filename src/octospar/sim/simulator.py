"""The simulator core: fixed-step plant, sensors at their rate, a controller slot, events.

The loop runs in ticks of the sensor period: at each tick the sensors are sampled from the
true state, the controller (if any) returns rotor force commands, and the plant integrates
the steps up to the next tick with those commands held (zero-order hold), delayed by the
rotors' dead time and saturated at +-K_F. Without a controller the commands are constant and
the plant runs in long chunks; the numbers are the same either way (random draws are
consumed in time order).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol

import numpy as np

from octospar.control.allocation import least_norm
from octospar.design import search
from octospar.environment import TorqueProcess, find_collision
from octospar.params import Config
from octospar.sensors import Measurement, SensorSuite
from octospar.sim.plant import AUX_NAMES, LAYOUT, N_AUG, PlantStepper
from octospar.sim.result import SimResult

_QUAT_NORM_LIMIT = 1e-3  # per-step drift of |q| before renormalisation that counts as a fault


class Controller(Protocol):
    """Anything that turns a measurement into rotor force commands [N], once per tick."""

    def step(self, t: float, measurement: Measurement) -> np.ndarray: ...


@lru_cache(maxsize=16)
def vehicle_cam(vehicle, rotor, design) -> np.ndarray:
    """Real CAM (6, 8) of the designed vehicle (the orientation search is cached per design)."""
    return search(vehicle, rotor, design).cam_real


def allocate(cam_real: np.ndarray, wrench_body: np.ndarray) -> np.ndarray:
    """Least-norm rotor forces for a body wrench, pinv(V) w (§4.4), unsaturated [N]."""
    return least_norm(np.linalg.pinv(cam_real), cam_real, wrench_body)


@dataclass
class InitialState:
    """Where a flight starts: the 13-entry state and the rotor forces (None: the first command)."""

    x: np.ndarray
    rotor_forces: np.ndarray | None = None

    @classmethod
    def hover_at(cls, y: float = 0.0, x: float = 0.0, z: float = 0.0, rotor_forces=None) -> "InitialState":
        """At rest, level, at (x, y, z) [m]."""
        s = np.zeros(13)
        s[3:6] = (x, y, z)
        s[9] = 1.0
        return cls(s, None if rotor_forces is None else np.asarray(rotor_forces, dtype=float))


class Simulator:
    """Fixed-step simulation of one vehicle in the blade.

    Parameters
    ----------
    config
        All parameters.
    cam_real
        Real CAM (6, 8); by default that of the designed vehicle.
    """

    def __init__(self, config: Config, cam_real: np.ndarray | None = None):
        self.config = config
        self.cam_real = vehicle_cam(config.vehicle, config.rotor, config.design) if cam_real is None else cam_real
        self.plant = PlantStepper(config, self.cam_real)
        dt = config.simulation.dt_s
        self.steps_per_tick = max(1, int(round(1.0 / (config.sensors.rate_hz * dt))))
        # "ideal" inputs act at once: no rotor lag and no dead time
        self.dead_steps = 0 if config.simulation.ideal_rotors else int(round(config.rotor.dead_time_s / dt))

    def run(self, duration_s: float, *, initial: InitialState, commands: np.ndarray | None = None,
            controller: Controller | None = None, seed: int = 0, progress=None,
            control_period_s: float | None = None) -> SimResult:  # fmt: skip
        """Fly for ``duration_s`` seconds.

        Parameters
        ----------
        duration_s
            Flight time [s]; ends earlier at a collision or a numerical fault.
        initial
            Start state and rotor forces.
        commands
            Constant rotor force commands (8) [N], when there is no controller.
        controller
            Called every control tick with the new measurement (None between sensor samples);
            returns rotor force commands (8) [N].
        control_period_s
            Control tick [s]; must divide the sensor period (default: the sensor period).
        seed
            Seeds the torque and sensor generators (independent streams).
        progress
            Optional callable(fraction) for a progress bar.
        """
        cfg = self.config
        if (commands is None) == (controller is None):
            raise ValueError("give either constant commands or a controller")
        dt, K = cfg.simulation.dt_s, self.steps_per_tick
        sensor_every = 1
        if controller is not None and control_period_s is not None:
            K = max(1, int(round(control_period_s / dt)))
            if self.steps_per_tick % K:
                raise ValueError("the control period must divide the sensor period")
            sensor_every = self.steps_per_tick // K
        n_ticks = int(round(duration_s / (dt * K)))
        torque_rng, sensor_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(2))
        torques = TorqueProcess(cfg.disturbance, dt, torque_rng)
        sensors = SensorSuite(cfg.sensors, sensor_rng)
        kf = cfg.rotor.K_F_N

        first_measurement = None
        if controller is not None:  # the first command sets the rotors' default initial forces
            first_measurement = sensors.measure(0.0, initial.x, np.zeros(3))
            commands = controller.step(0.0, first_measurement)
        first = np.clip(np.asarray(commands, dtype=float), -kf, kf)
        xa = np.zeros(N_AUG)
        xa[LAYOUT.rigid] = initial.x
        xa[LAYOUT.rotor] = first if initial.rotor_forces is None else initial.rotor_forces
        xa[LAYOUT.since] = 1e3
        # commands "issued" before t = 0 are the initial forces; the first real one is issued at t = 0
        history_steps, history_cmds = [0, 0], [xa[LAYOUT.rotor].copy(), first]

        states, auxes, applied, taus = [xa[None, :]], [], [], []
        meas_t, meas_y, meas_ok = [], [], []
        events: list[dict] = []
        ticks_per_chunk = 1 if controller is not None else 100
        accel0 = np.zeros(3)
        wall0 = time.perf_counter()
        tick = 0
        while tick < n_ticks:
            nt = min(ticks_per_chunk, n_ticks - tick)
            start = tick * K
            if controller is not None:
                m = None
                if tick == 0:
                    m = first_measurement
                elif tick % sensor_every == 0:
                    m = sensors.measure(start * dt, xa[LAYOUT.rigid], accel0)
                if m is not None:
                    meas_t.append(m.t)
                    meas_y.append(m.vector)
                    meas_ok.append(m.valid)
                if tick > 0:
                    u = np.asarray(controller.step(start * dt, m), dtype=float)
                    if not np.all(np.isfinite(u)):
                        events.append({"type": "nonfinite_command", "time_s": start * dt})
                        u = history_cmds[-1]
                    history_steps.append(start)
                    history_cmds.append(np.clip(u, -kf, kf))
                # commands older than the dead time matter only through the last of them
                while len(history_steps) > 2 and history_steps[1] <= start - self.dead_steps:
                    del history_steps[0], history_cmds[0]
            steps = np.arange(start, start + nt * K)
            idx = np.searchsorted(np.array(history_steps), steps - self.dead_steps, side="right") - 1
            cmd = np.array(history_cmds)[np.maximum(idx, 0)].T
            tau = torques.sample(start, nt * K)
            xs, aux = self.plant.run(xa, cmd, tau)
            end, fault = self._check(xs, aux, steps, dt, events)
            states.append(xs[:, :end].T)
            auxes.append(aux[:, :end].T)
            applied.append(cmd[:, :end].T)
            taus.append(tau[:, :end].T)
            if controller is None:
                # sensors at each tick of this chunk, from the stored states (same draws as tick by tick)
                chunk_states = np.vstack([xa[None, :], xs[:, : nt * K - 1].T])
                chunk_acc = np.vstack([accel0[None, :], aux[3:6, : nt * K - 1].T])
                for j in range(0, min(end, nt * K), K):
                    m = sensors.measure((start + j) * dt, chunk_states[j, LAYOUT.rigid], chunk_acc[j])
                    meas_t.append(m.t)
                    meas_y.append(m.vector)
                    meas_ok.append(m.valid)
            if fault:
                break
            xa = xs[:, -1]
            accel0 = aux[3:6, -1]
            tick += nt
            if progress is not None:
                progress(tick / n_ticks)

        X = np.vstack(states)
        A = np.vstack(auxes) if auxes else np.zeros((0, len(AUX_NAMES)))
        pad = lambda a: np.vstack([a[:1], a]) if len(a) else np.zeros((1, a.shape[1] if a.ndim > 1 else 1))  # noqa: E731
        return SimResult(
            t=np.arange(len(X)) * dt,  # exact multiples of dt (the plant's own clock accumulates rounding)
            x=X[:, LAYOUT.rigid],
            rotor_forces=X[:, LAYOUT.rotor],
            commands=pad(np.vstack(applied)),
            f_ext_z=pad(A[:, :1])[:, 0],
            thrust_z=pad(A[:, 1:2])[:, 0],
            torque_disturbance=pad(np.vstack(taus)),
            t_meas=np.array(meas_t),
            y_meas=np.array(meas_y).reshape(-1, 16),
            meas_valid=np.array(meas_ok, dtype=bool),
            since_reversal=X[:, LAYOUT.since],
            events=events,
            info={"seed": seed, "wall_time_s": time.perf_counter() - wall0, "compiled": self.plant.is_compiled,
                  "dt_s": dt, "sensor_rate_hz": cfg.sensors.rate_hz},  # fmt: skip
        )

    def _check(self, xs, aux, steps, dt, events) -> tuple[int, bool]:
        """Truncate a chunk at the first collision or numerical fault; returns (samples kept, stop)."""
        n = xs.shape[1]
        bad = ~np.all(np.isfinite(xs), axis=0)
        if bad.any():
            i = int(np.argmax(bad))
            events.append({"type": "divergence", "time_s": float((steps[0] + i + 1) * dt)})
            return i, True
        qerr = np.abs(aux[2])
        if qerr.max() > _QUAT_NORM_LIMIT and not any(e["type"] == "quaternion_norm" for e in events):
            i = int(np.argmax(qerr > _QUAT_NORM_LIMIT))
            events.append({"type": "quaternion_norm", "time_s": float((steps[0] + i + 1) * dt), "error": float(qerr[i])})
        if not self.config.simulation.collisions:
            return n, False
        # a short chunk moves the vehicle by millimetres: test its last sample, scan it only on a hit
        last = slice(n - 1, n) if n <= 10 else slice(0, n)
        b = self.config.blade
        if find_collision(b, xs[LAYOUT.time, last], xs[3, last], xs[4, last], xs[5, last]) is None:
            return n, False
        hit = find_collision(b, xs[LAYOUT.time], xs[3], xs[4], xs[5])
        if hit is not None:
            t_hit = round((steps[0] + hit.index + 1) * dt, 9)
            events.append({"type": "collision", "time_s": t_hit, "y_m": hit.y_m, "wall": hit.wall})
            return hit.index + 1, True
        return n, False

"""The simulator core: fixed-step plant, sensors at their rate, a controller slot, events.

The loop runs in ticks of the sensor period: at each tick the sensors are sampled from the
true state, the controller (if any) returns rotor force commands, and the plant integrates
the steps up to the next tick with those commands held (zero-order hold), delayed by the
rotors' dead time and saturated at +-K_F. Without a controller the commands are constant and
the plant runs in long chunks; the numbers are the same either way (random draws are
consumed in time order).
"""

from __future__ import annotations

import bisect
import math
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from octospar.environment import TorqueProcess, find_collision
from octospar.environment.hull import hull_of
from octospar.model.layout import STATE
from octospar.model.vehicle import VehicleModel
from octospar.params import Config
from octospar.sensors import Measurement, SensorSuite
from octospar.sim.events import EndReason, Event, EventKind
from octospar.sim.faults import RotorFault
from octospar.sim.plant import AUX_NAMES, QUAT_NORM_LIMIT, PlantStepper, true_parameters
from octospar.sim.result import SimResult


class Controller(Protocol):
    """Anything that turns a measurement into rotor force commands [N], once per tick."""

    def step(self, t: float, measurement: Measurement | None) -> np.ndarray:
        """Rotor commands at time t [s] (``measurement`` None between sensor samples)."""
        ...

    def due(self, tick: int) -> bool:
        """Whether the commands can change at control tick ``tick`` without a measurement."""
        ...


@dataclass
class InitialState:
    """Where a flight starts: the 13-entry state and the rotor forces (None: the first command)."""

    x: np.ndarray
    rotor_forces: np.ndarray | None = None

    @classmethod
    def hover_at(cls, y: float = 0.0, x: float = 0.0, z: float = 0.0, rotor_forces=None) -> InitialState:
        """At rest, level, at (x, y, z) [m]."""
        s = np.zeros(13)
        s[STATE.slice("p")] = (x, y, z)
        s[STATE.slice("q")] = (1.0, 0.0, 0.0, 0.0)
        return cls(s, None if rotor_forces is None else np.asarray(rotor_forces, dtype=float))


class Simulator:
    """Fixed-step simulation of one vehicle in the blade.

    Parameters
    ----------
    config
        All parameters.
    vehicle
        The vehicle flown (its CAM and rotor bound); the plant's physical parameters are
        ``config``'s, with ``config.truth``'s overrides.
    """

    def __init__(self, config: Config, vehicle: VehicleModel):
        self.config = config
        self.vehicle = vehicle
        self.plant = PlantStepper(config, vehicle)
        self.hull = hull_of(config)
        dt = config.simulation.dt_s
        self.steps_per_tick = max(1, int(round(1.0 / (config.sensors.rate_hz * dt))))
        # "ideal" inputs act at once: no rotor lag and no dead time
        dead_time = true_parameters(config)[1].dead_time_s  # the plant's own (truth.dead_time_s if given)
        self.dead_steps = 0 if config.simulation.ideal_rotors else int(round(dead_time / dt))
        self._fault_settings = config.faults if config.faults.rotor is not None else None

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
            Constant rotor force commands (N) [N], when there is no controller.
        controller
            Called every control tick with the new measurement (None between sensor samples);
            returns rotor force commands (N) [N].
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
        # all torques of the flight at once: the same draws, in the same order, as chunk by chunk
        tau_all = TorqueProcess(cfg.disturbance, dt, torque_rng).sample(0, n_ticks * K)
        tau_all = np.asfortranarray(tau_all)  # a chunk's torques one contiguous block, as the plant's buffer holds them
        sensors = SensorSuite(cfg.sensors, sensor_rng)
        kf = self.vehicle.K_F_N
        lay = self.plant.layout

        first_measurement = None
        if controller is not None:  # the first command sets the rotors' default initial forces
            first_measurement = sensors.measure(0.0, initial.x, np.zeros(3))
            commands = controller.step(0.0, first_measurement)
        last_u = commands
        first = np.clip(np.asarray(commands, dtype=float), -kf, kf)
        xa = np.zeros(lay.size)
        xa[lay.rigid] = initial.x
        xa[lay.rotor] = first if initial.rotor_forces is None else initial.rotor_forces
        xa[lay.since] = 1e3
        # commands "issued" before t = 0 are the initial forces; the first real one is issued at t = 0
        history_steps, history_cmds = [0, 0], [xa[lay.rotor].copy(), first]
        issued_steps, issued_cmds = list(history_steps), list(history_cmds)  # all of them, for the result

        states, auxes = [xa[None, :]], []
        meas: list[Measurement] = []
        events: list[Event] = []
        end = EndReason.COMPLETED
        ticks_per_chunk = 100
        accel0 = np.zeros(3)
        wall0 = time.perf_counter()
        tick = 0
        fault = None if self._fault_settings is None else RotorFault(self._fault_settings, dt)
        while tick < n_ticks:
            if controller is None:
                nt = min(ticks_per_chunk, n_ticks - tick)
            else:  # run the plant on to the next tick at which a measurement or a new command can come
                nt = 1
                while tick + nt < n_ticks and (tick + nt) % sensor_every and not controller.due(tick + nt):
                    nt += 1
            start = tick * K
            if controller is not None:
                m = None
                if tick == 0:
                    m = first_measurement
                elif tick % sensor_every == 0:
                    m = sensors.measure(start * dt, xa[lay.rigid], accel0)
                if m is not None:
                    meas.append(m)
                if tick > 0:
                    u = controller.step(start * dt, m)
                    if u is not last_u:  # the same array again: the same command, nothing new to hold
                        last_u = u
                        u = np.asarray(u, dtype=float)
                        values = u.tolist()
                        if not math.isfinite(sum(values)):
                            events.append(Event(EventKind.NONFINITE_COMMAND, start * dt))
                            u, values = history_cmds[-1], history_cmds[-1].tolist()
                        inside = -kf <= min(values) and max(values) <= kf  # then the saturation is a copy
                        history_steps.append(start)
                        history_cmds.append(u.copy() if inside else np.minimum(np.maximum(u, -kf), kf))
                        issued_steps.append(start)
                        issued_cmds.append(history_cmds[-1])
                # commands older than the dead time matter only through the last of them
                while len(history_steps) > 2 and history_steps[1] <= start - self.dead_steps:
                    del history_steps[0], history_cmds[0]
            cmd = self._held(history_steps, history_cmds, start, nt * K)
            if fault is not None:
                cmd = fault.apply(cmd, start, nt * K)
            tau = tau_all[:, start : start + nt * K]
            xs, aux = self.plant.run(xa, cmd, tau)  # cmd (N, n) or one column (N, 1) held over the chunk
            n_keep, stop = self._check(xs, aux, start, dt, events)
            if fault is not None and start <= fault.step < start + n_keep:  # the fault struck before any stop
                data = {"rotor": fault.rotor + 1, "kind": fault.kind}
                events.append(Event(EventKind.ROTOR_FAULT, round(fault.step * dt, 9), data))
                events.sort(key=lambda e: e.time_s)
            states.append(xs[:, :n_keep].T)
            auxes.append(aux[:, :n_keep].T)
            if controller is None:
                # sensors at each tick of this chunk, from the stored states (same draws as tick by tick)
                chunk_states = np.vstack([xa[None, :], xs[:, : nt * K - 1].T])
                chunk_acc = np.vstack([accel0[None, :], aux[3:6, : nt * K - 1].T])
                for j in range(0, min(n_keep, nt * K), K):
                    meas.append(sensors.measure((start + j) * dt, chunk_states[j, lay.rigid], chunk_acc[j]))
            if stop is not None:
                end = stop
                break
            xa = xs[:, -1]
            accel0 = aux[3:6, -1]
            tick += nt
            if progress is not None:
                progress(tick / n_ticks)

        X = np.vstack(states)
        A = np.vstack(auxes) if auxes else np.zeros((0, len(AUX_NAMES)))
        tau_kept = tau_all[:, : len(X) - 1].T

        def pad(a: np.ndarray) -> np.ndarray:
            return np.vstack([a[:1], a]) if len(a) else np.zeros((1, a.shape[1] if a.ndim > 1 else 1))

        return SimResult(
            t=np.arange(len(X)) * dt,  # exact multiples of dt (the plant's own clock accumulates rounding)
            x=X[:, lay.rigid],
            rotor_forces=X[:, lay.rotor],
            commands=pad(self._applied(issued_steps, issued_cmds, len(X) - 1, fault)),
            f_ext_z=pad(A[:, :1])[:, 0],
            thrust_z=pad(A[:, 1:2])[:, 0],
            torque_disturbance=pad(tau_kept) if len(tau_kept) else np.zeros((1, 3)),
            t_meas=np.array([m.t for m in meas]),
            y_meas=np.array([m.vector for m in meas]).reshape(-1, 16),
            meas_valid=np.array([m.valid for m in meas], dtype=bool),
            since_reversal=X[:, lay.since],
            events=events,
            end_reason=end,
            info={
                "seed": seed,
                "wall_time_s": time.perf_counter() - wall0,
                "compiled": self.plant.is_compiled,
                "dt_s": dt,
                "sensor_rate_hz": cfg.sensors.rate_hz,
            },  # fmt: skip
        )

    def _applied(self, steps: list[int], cmds: list[np.ndarray], n: int, fault: RotorFault | None) -> np.ndarray:
        """Commands (n, N) that acted at plant steps 0..n-1, from every command issued (and the fault)."""
        idx = np.searchsorted(np.array(steps), np.arange(n) - self.dead_steps, side="right") - 1
        acted = np.array(cmds)[np.maximum(idx, 0)]
        return acted if fault is None or n == 0 else fault.apply(acted.T, 0, n).T

    def _held(self, steps: list[int], cmds: list[np.ndarray], start: int, n: int) -> np.ndarray:
        """Rotor commands (N, n) acting at plant steps start..start+n-1, after the dead time ((N, 1) if one)."""
        first = start - self.dead_steps
        i = bisect.bisect_right(steps, first) - 1
        if i + 1 >= len(steps) or steps[i + 1] > first + n - 1:  # one command over the whole chunk
            return cmds[max(i, 0)][:, None]
        idx = np.searchsorted(np.array(steps), np.arange(first, first + n), side="right") - 1
        return np.array(cmds)[np.maximum(idx, 0)].T

    def _check(self, xs, aux, start: int, dt: float, events: list[Event]) -> tuple[int, EndReason | None]:
        """Truncate a chunk at the first collision or numerical fault; returns (samples kept, why it stops)."""
        n = xs.shape[1]
        alarm = aux[-1].tolist()
        if max(alarm) <= 0 and math.isfinite(sum(alarm)):  # the plant's alarm: nothing to look at (nor a NaN)
            return n, None
        bad = ~np.all(np.isfinite(xs), axis=0)
        if bad.any():
            i = int(np.argmax(bad))
            events.append(Event(EventKind.DIVERGENCE, float((start + i + 1) * dt)))
            return i, EndReason.DIVERGENCE
        qerr = np.abs(aux[2])
        if qerr.max() > QUAT_NORM_LIMIT and not any(e.kind is EventKind.QUATERNION_NORM for e in events):
            i = int(np.argmax(qerr > QUAT_NORM_LIMIT))
            events.append(Event(EventKind.QUATERNION_NORM, float((start + i + 1) * dt), {"error": float(qerr[i])}))
        if not self.config.simulation.collisions:
            return n, None
        # the alarm also screens for walls; the exact test decides on the samples it flags
        lay = self.plant.layout
        hit = find_collision(self.config.blade, xs[lay.time], xs[3], xs[4], xs[5], xs[STATE.slice("q")], self.hull)
        if hit is not None:
            t_hit = round((start + hit.index + 1) * dt, 9)
            events.append(Event(EventKind.COLLISION, t_hit, {"y_m": hit.y_m, "wall": hit.wall}))
            return hit.index + 1, EndReason.COLLISION
        return n, None

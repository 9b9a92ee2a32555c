"""The plant step: rigid body + rotors + ground effect, one fixed RK4 step, as one CasADi function.

The augmented state is [13 rigid-body states, N rotor forces, N times since the last force
reversal, t]. The plant flies ``config.truth``'s parameters where given (model mismatch). Per step the inputs are the rotor commands as they arrive after the dead time
(already saturated) and the random body torque. The step is mapped over a chunk of steps
with ``mapaccum`` and, when gcc is available, compiled to C once per distinct plant and
cached on disk; otherwise CasADi's virtual machine runs it (same numbers, a few times slower).
"""

from __future__ import annotations

import collections
import dataclasses
from typing import Any

import casadi as ca
import numpy as np

from octospar.environment.blade import centre_expr, clearance_expr
from octospar.environment.geometries import geometry_of
from octospar.environment.ground_effect import extra_force_z, rotor_wall_wrench
from octospar.environment.hull import hull_of
from octospar.model import N_STATES, rhs
from octospar.model.codegen import FastFunction, latest
from octospar.model.layout import STATE
from octospar.model.quaternion import rotation
from octospar.model.rotors import fopdt_step
from octospar.model.vehicle import VehicleModel
from octospar.params import Config, Rotor, Vehicle

Q = STATE.slice("q")
AUX_NAMES = ("f_ext_z", "thrust_z", "quat_norm_error", "ax", "ay", "az", "alarm")
#: a step's ``alarm`` is > 0 (or NaN) when the simulator must look closer: a non-finite state, the
#: quaternion norm off by more than this, or the hull within ``CLEARANCE_SCREEN_M`` of a wall
QUAT_NORM_LIMIT = 1e-3
CLEARANCE_SCREEN_M = 1e-6


class AugmentedLayout:
    """Slices of the plant's augmented state [13 rigid-body states, N rotor forces, N times since reversal, t]."""

    def __init__(self, n_rotors: int):
        self.n_rotors = n_rotors
        self.rigid = slice(0, N_STATES)
        self.rotor = slice(N_STATES, N_STATES + n_rotors)
        self.since = slice(N_STATES + n_rotors, N_STATES + 2 * n_rotors)
        self.time = N_STATES + 2 * n_rotors
        self.size = self.time + 1


def true_parameters(config: Config) -> tuple[Vehicle, Rotor, np.ndarray | None]:
    """What the plant flies with: ``vehicle`` and ``rotor`` with ``config.truth``'s overrides, and rotor gains."""
    t, v = config.truth, config.vehicle
    mass = t.mass_kg if t.mass_kg is not None else None if t.mass_scale is None else v.mass_kg * t.mass_scale
    inertia = t.inertia_kg_m2
    if inertia is None and t.inertia_scale is not None:
        inertia = (v.inertia_kg_m2[0] * t.inertia_scale[0], v.inertia_kg_m2[1] * t.inertia_scale[1],
                   v.inertia_kg_m2[2] * t.inertia_scale[2])  # fmt: skip
    given: dict[str, Any] = {"mass_kg": mass, "inertia_kg_m2": inertia, "drag_N_s_m": t.drag_N_s_m}
    v = dataclasses.replace(v, **{k: val for k, val in given.items() if val is not None})
    r = dataclasses.replace(config.rotor, **{k: getattr(t, k) for k in ("time_constant_s", "dead_time_s")
                                              if getattr(t, k) is not None})  # fmt: skip
    return v, r, None if t.rotor_gain is None else np.asarray(t.rotor_gain, dtype=float)


def wall_model(config: Config) -> str:
    """``centre`` or ``rotors``: the ground-effect model the plant flies (``auto``: ``centre`` where the
    geometry takes the vehicle as a point, as the thesis's tube does, ``rotors`` elsewhere)."""
    model = config.ground_effect.model
    return model if model != "auto" else ("centre" if geometry_of(config.blade).point_vehicle else "rotors")


def build_step(config: Config, vehicle: VehicleModel) -> ca.Function:
    """Symbolic plant step (x_aug, u_delayed[N], torque[3]) -> (x_aug_next, aux[7])."""
    v, r, gain = true_parameters(config)
    sim = config.simulation
    dt = sim.dt_s
    lay = AugmentedLayout(vehicle.n_rotors)
    xa = ca.SX.sym("x", lay.size)
    u = ca.SX.sym("u", vehicle.n_rotors)
    tau_d = ca.SX.sym("tau", 3)
    x, f, since, t = xa[lay.rigid], xa[lay.rotor], xa[lay.since], xa[lay.time]
    V = ca.DM(vehicle.cam if gain is None else vehicle.cam * gain)
    if sim.ideal_rotors:
        f, since_new = u, since + dt
    else:
        f_next, since_new = fopdt_step(f, since, u, dt, tau=r.time_constant_s,
                                       tau_reversal=r.reversal_time_constant_s,
                                       reversal_duration=r.reversal_duration_s)  # fmt: skip
    wrench = ca.mtimes(V, f)
    params = dict(mass=v.mass_kg, inertia=v.inertia_kg_m2, drag=v.drag_N_s_m, gravity=v.gravity_m_s2)

    per_rotor = wall_model(config) == "rotors"
    thrusts = f if gain is None else f * ca.DM(gain)
    geometry = geometry_of(config.blade)

    def deriv(s, time):
        rot = rotation(s[Q])
        thrust_z = ca.mtimes(rot, wrench[:3])[2]
        ex = s[3] - centre_expr(config.blade, s[4], time, 0)
        ez = s[5] - centre_expr(config.blade, s[4], time, 2)
        if per_rotor:
            walls = geometry.disc_walls(ex, ez, s[4])
            extra, torque = rotor_wall_wrench(rot, thrusts, vehicle.positions_m, vehicle.directions, walls,
                                              config.ground_effect)  # fmt: skip
        else:
            d_floor, d_ceiling = geometry.vertical_gaps(ex, ez, s[4])
            extra = ca.vertcat(0, 0, extra_force_z(thrust_z, d_floor, d_ceiling, config.ground_effect))
            torque = 0
        xdot = rhs(s, wrench[:3], wrench[3:] + tau_d + torque, force_world_extra=extra, **params)
        return xdot, extra[2], thrust_z

    k1, fz0, tz0 = deriv(x, t)
    k2, _, _ = deriv(x + dt / 2 * k1, t + dt / 2)
    k3, _, _ = deriv(x + dt / 2 * k2, t + dt / 2)
    k4, _, _ = deriv(x + dt * k3, t + dt)
    x_next = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    qn = ca.norm_2(x_next[Q])
    x_next = ca.vertcat(x_next[: Q.start], x_next[Q] / qn)
    f_out = u if sim.ideal_rotors else f_next
    nan_if_nonfinite = ca.sum1(x_next - x_next)  # 0 for finite numbers, NaN otherwise
    alarm = ca.fabs(qn - 1) - QUAT_NORM_LIMIT + nan_if_nonfinite
    if config.simulation.collisions:
        clearance = clearance_expr(config.blade, x_next[3], x_next[4], x_next[5], t + dt, x_next[Q], hull_of(config))
        alarm = ca.fmax(alarm, CLEARANCE_SCREEN_M - clearance) + nan_if_nonfinite
    aux = ca.vertcat(fz0, tz0, qn - 1, k1[0:3], alarm)
    return ca.Function("plant_step", [xa, u, tau_d], [ca.vertcat(x_next, f_out, since_new, t + dt), aux])


#: the latest plant steps by what they are built from, each with its chunks by length: the flights of a campaign
#: or a study with one plant build its symbolic step once (0.1 s a flight) and hash its chunk once
_STEPS: collections.OrderedDict[tuple, tuple[ca.Function, dict[int, ca.Function]]] = collections.OrderedDict()
_STEPS_KEPT = 8


def _built_step(config: Config, vehicle: VehicleModel) -> tuple[ca.Function, dict[int, ca.Function]]:
    """:func:`build_step`'s function for this plant (kept among the latest), and its chunks built so far."""
    # all that build_step and hull_of read
    arrays = tuple(a.tobytes() for a in (vehicle.directions, vehicle.positions_m, vehicle.cam))
    key = (config.truth, config.vehicle, config.rotor, config.simulation, config.blade, config.ground_effect,
           config.sizing, vehicle.n_rotors, arrays, vehicle.K_F_N, vehicle.kappa_m)  # fmt: skip
    return latest(_STEPS, key, lambda: (build_step(config, vehicle), {}), _STEPS_KEPT)


class PlantStepper:
    """Integrates the plant over chunks of steps.

    Parameters
    ----------
    config
        Vehicle, rotor, blade, ground effect and simulation settings.
    vehicle
        The vehicle: its CAM maps the rotor forces to the body wrench.
    """

    def __init__(self, config: Config, vehicle: VehicleModel):
        self.layout = AugmentedLayout(vehicle.n_rotors)
        self.step, self._mapped = _built_step(config, vehicle)
        self._compiled = config.simulation.compiled
        self._chunks: dict[int, FastFunction] = {}
        self.is_compiled = False

    def chunk_function(self, n: int) -> FastFunction:
        """The step mapped over ``n`` steps (compiled if possible), bound to buffers."""
        if n not in self._chunks:
            if n not in self._mapped:
                self._mapped[n] = self.step.mapaccum(f"plant_chunk{n}", n, 1)
            self._chunks[n] = FastFunction(self._mapped[n], compiled=self._compiled, kind="plant")
            self.is_compiled = self._chunks[n].is_compiled
        return self._chunks[n]

    def run(self, x_aug: np.ndarray, commands: np.ndarray, torques: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``torques.shape[1]`` steps (``commands`` (N, n), or (N, 1) held); returns the states after
        each step (size, n) and aux (7, n)."""
        n = torques.shape[1]
        fn = self._chunks.get(n) or self.chunk_function(n)
        if n == 1:  # CasADi's (k, 1) buffers are vectors: a chunk of one step has no column axis
            xs, aux = fn(x_aug, commands[:, 0], torques[:, 0])
            return xs.reshape(-1, 1).copy(), aux.reshape(-1, 1).copy()
        xs, aux = fn(x_aug, commands, torques)  # (size, n) and (7, n), column-major: copied as they lie
        return xs.copy(order="F"), aux.copy(order="F")

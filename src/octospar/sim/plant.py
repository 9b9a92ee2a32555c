"""The plant step: rigid body + rotors + ground effect, one fixed RK4 step, as one CasADi function.

The augmented state is [13 rigid-body states, 8 rotor forces, 8 times since the last force
reversal, t]. Per step the inputs are the rotor commands as they arrive after the dead time
(already saturated) and the random body torque. The step is mapped over a chunk of steps
with ``mapaccum`` and, when gcc is available, compiled to C once per distinct plant and
cached on disk; otherwise CasADi's virtual machine runs it (same numbers, a few times slower).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from octospar.codegen import FastFunction, keyed_name
from octospar.environment.blade import centre_z_expr, half_width_expr
from octospar.environment.ground_effect import extra_force_z
from octospar.model import N_STATES, rhs
from octospar.model.quaternion import rotation
from octospar.model.rotors import fopdt_step
from octospar.params import Config

N_AUG = N_STATES + 8 + 8 + 1
AUX_NAMES = ("f_ext_z", "thrust_z", "quat_norm_error", "ax", "ay", "az")


class LAYOUT:
    """Slices of the augmented state."""

    rigid = slice(0, N_STATES)
    rotor = slice(N_STATES, N_STATES + 8)
    since = slice(N_STATES + 8, N_STATES + 16)
    time = N_STATES + 16


def build_step(config: Config, cam_real: np.ndarray) -> ca.Function:
    """Symbolic plant step (x_aug, u_delayed[8], torque[3]) -> (x_aug_next, aux[6])."""
    v, r, sim = config.vehicle, config.rotor, config.simulation
    dt = sim.dt_s
    xa = ca.SX.sym("x", N_AUG)
    u = ca.SX.sym("u", 8)
    tau_d = ca.SX.sym("tau", 3)
    x, f, since, t = xa[LAYOUT.rigid], xa[LAYOUT.rotor], xa[LAYOUT.since], xa[LAYOUT.time]
    V = ca.DM(cam_real)
    if sim.ideal_rotors:
        f, since_new = u, since + dt
    else:
        f_next, since_new = fopdt_step(f, since, u, dt, tau=r.time_constant_s,
                                       tau_reversal=r.reversal_time_constant_s,
                                       reversal_duration=r.reversal_duration_s)  # fmt: skip
    wrench = ca.mtimes(V, f)
    params = dict(mass=v.mass_kg, inertia=v.inertia_kg_m2, drag=v.drag_N_s_m, gravity=v.gravity_m_s2)

    def deriv(s, time):
        thrust_z = ca.mtimes(rotation(s[9:13]), wrench[:3])[2]
        zc = centre_z_expr(config.blade, s[4], time)
        h = half_width_expr(config.blade, s[4])
        dz = s[5] - zc
        fz = extra_force_z(thrust_z, h + dz, h - dz, config.ground_effect)
        return rhs(s, wrench[:3], wrench[3:] + tau_d, force_world_extra=ca.vertcat(0, 0, fz), **params), fz, thrust_z

    k1, fz0, tz0 = deriv(x, t)
    k2, _, _ = deriv(x + dt / 2 * k1, t + dt / 2)
    k3, _, _ = deriv(x + dt / 2 * k2, t + dt / 2)
    k4, _, _ = deriv(x + dt * k3, t + dt)
    x_next = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    qn = ca.norm_2(x_next[9:13])
    x_next = ca.vertcat(x_next[:9], x_next[9:13] / qn)
    f_out = u if sim.ideal_rotors else f_next
    aux = ca.vertcat(fz0, tz0, qn - 1, k1[0:3])
    return ca.Function("plant_step", [xa, u, tau_d], [ca.vertcat(x_next, f_out, since_new, t + dt), aux])


class PlantStepper:
    """Integrates the plant over chunks of steps.

    Parameters
    ----------
    config
        Vehicle, rotor, blade, ground effect and simulation settings.
    cam_real
        Control allocation matrix with the real rotor positions, shape (6, 8).
    """

    def __init__(self, config: Config, cam_real: np.ndarray):
        # everything baked into the step goes into its name, so equal names mean equal functions
        # (codegen.native caches by name; mapaccum derives its functions' names from the step's)
        name = keyed_name("plant_step", config.vehicle, config.rotor, config.blade, config.ground_effect,
                          config.simulation, cam_real)  # fmt: skip
        step = build_step(config, cam_real)
        ins = step.sx_in()
        self.step = ca.Function(name, ins, step.call(ins))
        self._compiled = config.simulation.compiled
        self._chunks: dict[int, FastFunction] = {}
        self.is_compiled = False

    def chunk_function(self, n: int) -> FastFunction:
        """The step mapped over ``n`` steps (compiled if possible), bound to buffers."""
        if n not in self._chunks:
            fn = self.step.mapaccum(f"{self.step.name()}_chunk{n}", n, 1)
            self._chunks[n] = FastFunction(fn, compiled=self._compiled, kind="plant")
            self.is_compiled = self._chunks[n].is_compiled
        return self._chunks[n]

    def run(self, x_aug: np.ndarray, commands: np.ndarray, torques: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``commands.shape[1]`` steps; returns the states after each step (N_AUG, n) and aux (6, n)."""
        xs, aux = self.chunk_function(commands.shape[1])(x_aug, commands, torques)
        return xs.copy(), aux.copy()

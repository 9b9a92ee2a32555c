"""Full-pose NMPC on rotor forces (``loop.controller: pose``).

One OCP plans the N rotor force commands directly on the 13-state model with the rotors' dynamics:
first-order lag (time constant tau, exact discretisation) and the dead time (whole prediction
steps, filled with the commands already issued). The prediction integrates the one rigid-body model
with one RK4 step per sample; the disturbance wrench estimate is held over the horizon; the
reference (position and velocity of the flown centre line; the attitude and its body rates where the
trajectory has :meth:`~octospar.model.blocks.AttitudeTrajectory.attitude`, level otherwise) is previewed. The
inputs are penalised as deviations from the feed-forward rotor forces (the least-norm allocation of
the wrench that flies the reference), and bounded by the constrained allocator's per-rotor bounds,
so no rotor reverses. ``solver: riccati`` (the default) plans all N_p moves free and solves one
Gauss-Newton real-time iteration per sample by a structured Riccati recursion in C
(:mod:`octospar.control.riccati`), its input bounds exact by a primal-dual active-set method;
``solver: condensed`` plans N_c moves of ``move_steps`` steps each, the last one held to the end of
the horizon (move blocking), with the single-shooting Gauss-Newton SQP of
:mod:`octospar.control.solver`. Both warm-start from the shifted previous plan.
"""

from __future__ import annotations

import functools
import logging
import math
from collections.abc import Callable
from typing import Any, Literal

import casadi as ca
import numpy as np

from octospar.control.constrained import rotor_bounds
from octospar.control.mpc import RecedingHorizon, held_inputs
from octospar.control.riccati import RiccatiRTI
from octospar.environment.blade import walled_axes
from octospar.model import rhs
from octospar.model.blocks import Estimate, Trajectory
from octospar.model.codegen import FastFunction
from octospar.model.layout import VectorLayout
from octospar.model.quaternion import body_rate_np, rotation
from octospar.model.vehicle import VehicleModel
from octospar.params import Belief, PoseMPCSettings, Vehicle

#: half the central difference of the attitude reference's body rates [s] (that of the loop's Reference)
RATE_STEP_S = 0.05


def parameter_layout(s: PoseMPCSettings, n: int, delay: int) -> VectorLayout:
    """State (13), rotor forces (n), commands in the dead time (delay x n), last command (n), external
    wrench (6), reference [v, p, w, q[1:4]] (N_p x 12), feed-forward forces (N_p x n), sqrt weights."""
    return VectorLayout({"x": 13, "f": n, "pending": max(delay, 1) * n, "u_last": n, "wrench_ext": 6,
                         "ref": 12 * s.Np, "u_ff": n * s.Np, "sqrt_Q": 12, "sqrt_R": 1, "sqrt_R_d": 1})  # fmt: skip


#: the inputs of :func:`parameter_function`, in order
PARAMETER_INPUTS = ("ref", "vel", "acc", "turned", "toward", "v", "pos", "w", "q", "f", "pending", "u_last",
                    "wrench_ext", "pinv", "base", "vehicle")  # fmt: skip
_INPUT = {name: i for i, name in enumerate(PARAMETER_INPUTS)}
#: the quaternion a level reference's hemisphere is that of
_LEVEL = np.array([1.0, 0.0, 0.0, 0.0])


def parameter_function(layout: VectorLayout, Np: int, n: int) -> ca.Function:
    """The OCP's parameter vector of :class:`PoseController` in one function of :data:`PARAMETER_INPUTS`.

    Its inputs are the reference preview (Np, 6) [m/s, m], its velocity and acceleration (Np, 3) [m/s,
    m/s^2], the attitude reference's [w, q[1:4]] (Np, 6) [rad/s, -] (zero: level), the quaternion whose
    hemisphere the estimate's q is flipped into (q_ref at the first step; level: [1, 0, 0, 0]), the
    estimate [v, p, w, q] [m/s, m, rad/s, -], the modelled rotor forces, the dead time's commands and the
    last command [N], the external wrench [N, N m], the least-norm allocation (n, 6), ``base`` (the weights,
    in the layout) and [mass [kg], drag [N s/m], gravity [m/s^2]]. The feed-forward is, row by row, the
    least-norm allocation of the wrench that flies the reference's acceleration (:func:`_feedforward_row`).

    Parameters
    ----------
    layout
        The parameter vector's layout (:func:`parameter_layout`).
    Np
        Prediction steps.
    n
        Rotors.

    Returns
    -------
    casadi.Function
        The inputs of :data:`PARAMETER_INPUTS` -> the parameter vector (``layout.size``), built once per
        process and layout.
    """
    return _parameter_function(tuple(layout.sizes.items()), Np, n)


@functools.lru_cache(maxsize=16)
def _parameter_function(parts: tuple[tuple[str, int], ...], Np: int, n: int) -> ca.Function:
    """:func:`parameter_function`, built once per process and layout (``parts``: its names and sizes): an MX
    function whose feed-forward is one row's SX function mapped over the Np rows (a loop in the generated C,
    which compiles in a fraction of the unrolled rows' time)."""
    layout = VectorLayout(dict(parts))
    ref, vel, acc, turned = (ca.MX.sym(k, Np, m) for k, m in (("ref", 6), ("vel", 3), ("acc", 3), ("turned", 6)))
    toward, v, pos, w, q_est = (ca.MX.sym(k, m) for k, m in (("toward", 4), ("v", 3), ("p", 3), ("w", 3), ("q", 4)))
    f, u_last, ext = ca.MX.sym("f", n), ca.MX.sym("u_last", n), ca.MX.sym("ext", 6)
    pending = ca.MX.sym("pending", layout.sizes["pending"])
    pinv, base, c = ca.MX.sym("pinv", n, 6), ca.MX.sym("base", layout.size), ca.MX.sym("vehicle", 3)
    q = ca.if_else(ca.dot(q_est, toward) < 0, -q_est, q_est)
    u_ff = _feedforward_row(n).map(Np)(acc.T, vel.T, rotation(q), ext, pinv, c)  # (n, Np)
    rows = ca.vec(ca.horzcat(ref, turned).T)  # the stages' rows one after another
    named = dict(layout.split(base), x=ca.vertcat(v, pos, w, q), f=f, pending=pending, u_last=u_last, wrench_ext=ext,
                 ref=rows, u_ff=ca.vec(u_ff))  # fmt: skip
    inputs = [ref, vel, acc, turned, toward, v, pos, w, q_est, f, pending, u_last, ext, pinv, base, c]
    return ca.Function("pose_parameters", inputs, [ca.vertcat(*named.values())], list(PARAMETER_INPUTS), ["par"])


def _feedforward_row(n: int) -> ca.Function:
    """(acceleration [m/s^2], velocity [m/s], R(q), external wrench, least-norm allocation (n, 6), [mass, drag,
    gravity]) -> the feed-forward rotor forces (n) [N] of one reference sample (Eq. 3.55 solved for the force, then allocated)."""
    acc, vel, R, ext = ca.SX.sym("a", 3), ca.SX.sym("v", 3), ca.SX.sym("R", 3, 3), ca.SX.sym("ext", 6)
    pinv, c = ca.SX.sym("pinv", n, 6), ca.SX.sym("vehicle", 3)
    world = c[0] * (acc + ca.vertcat(0, 0, c[2])) + c[1] * vel - ext[:3]
    return ca.Function("pose_feedforward", [acc, vel, R, ext, pinv, c],
                       [ca.mtimes(pinv, ca.vertcat(ca.mtimes(R.T, world), -ext[3:]))])  # fmt: skip


def rigid_step(config: Belief, vehicle: VehicleModel, T: float) -> ca.Function:
    """One RK4 step of the rigid body (x, rotor body wrench w, external wrench) -> x+, w held over the step."""
    return _rigid_step(config.vehicle, T)


@functools.lru_cache(maxsize=16)
def _rigid_step(v: Vehicle, T: float) -> ca.Function:
    """:func:`rigid_step` of the believed vehicle ``v`` (built once per process, vehicle and T [s])."""
    x, w, ext = ca.SX.sym("x", 13), ca.SX.sym("w", 6), ca.SX.sym("ext", 6)
    kw = dict(mass=v.mass_kg, inertia=v.inertia_kg_m2, drag=v.drag_N_s_m, gravity=v.gravity_m_s2)

    def deriv(state):
        return rhs(state, w[:3], w[3:] + ext[3:], force_world_extra=ext[:3], **kw)

    k1 = deriv(x)
    k2 = deriv(x + T / 2 * k1)
    k3 = deriv(x + T / 2 * k2)
    k4 = deriv(x + T * k3)
    return ca.Function("rigid_step", [x, w, ext], [x + T / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


def _step_function(config: Belief, vehicle: VehicleModel, T: float) -> ca.Function:
    """One prediction step (x, f, command acting, external wrench) -> (x+, f+): rotor lag, then RK4."""
    n = vehicle.n_rotors
    x, f, act, ext = ca.SX.sym("x", 13), ca.SX.sym("f", n), ca.SX.sym("u", n), ca.SX.sym("ext", 6)
    a = math.exp(-T / config.rotor.time_constant_s)
    f_next = a * f + (1 - a) * act  # exact for a command held over the step
    x_next = rigid_step(config, vehicle, T)(x, ca.mtimes(ca.DM(vehicle.cam), f_next), ext)
    return ca.Function("pose_step", [x, f, act, ext], [x_next, f_next])


def pose_residual(s: PoseMPCSettings, config: Belief, vehicle: VehicleModel, delay: int) -> ca.Function:
    """The OCP residual (U[n N_c], p) -> r, as calls to one step function (compiled once, not unrolled)."""
    n = vehicle.n_rotors
    step = _step_function(config, vehicle, s.sample_time_s)
    U = ca.MX.sym("U", n * s.Nc)
    p = ca.MX.sym("p", parameter_layout(s, n, delay).size)
    P = parameter_layout(s, n, delay).split(p)
    x, f, ext = P["x"], P["f"], P["wrench_ext"]
    pending = [P["pending"][i * n : (i + 1) * n] for i in range(delay)]
    res = []

    def planned(k: int):  # the move acting at step k: each held move_steps steps, the last to the end
        return held_inputs(U, k // s.move_steps, n, s.Nc)

    for k in range(s.Np):
        u = planned(k)
        acting = pending[k] if k < delay else planned(k - delay)  # dead time: `delay` samples
        x, f = step(x, f, acting, ext)
        err = ca.vertcat(x[0:9], x[10:13]) - P["ref"][12 * k : 12 * k + 12]  # linear in x: Gauss-Newton as before
        change = u - (P["u_last"] if k == 0 else planned(k - 1))
        res += [P["sqrt_Q"] * err, P["sqrt_R"] * (u - P["u_ff"][n * k : n * (k + 1)]), P["sqrt_R_d"] * change]
    return ca.Function("pose_ocp", [U, p], [ca.vertcat(*res)])


def attitude_reference(attitude: Callable[[np.ndarray], np.ndarray], ts: np.ndarray,
                       h: float = RATE_STEP_S) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The attitude reference over a preview: its quaternions and body rates.

    Parameters
    ----------
    attitude
        The trajectory's attitude, times (n,) [s] -> unit quaternions [q0, q1, q2, q3] (n, 4)
        (:meth:`~octospar.model.blocks.AttitudeTrajectory.attitude`).
    ts
        The preview's times (n,) [s].
    h
        Half the central difference's span [s].

    Returns
    -------
    q_ref : numpy.ndarray
        (n, 4) [-]: the first in the q0 >= 0 hemisphere, each next one's sign that nearer the one before.
    w_ref : numpy.ndarray
        (n, 3) [rad/s]: the body rates 2 vec(conj(q) (x) dq/dt), dq/dt by central differences over +-h.
    """
    ts = np.asarray(ts, dtype=float)
    n = len(ts)
    q_minus, q, q_plus = np.asarray(attitude(np.concatenate([ts - h, ts, ts + h])), dtype=float).reshape(3, n, 4)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    flips = np.r_[q[0, 0] < 0, np.sum(q[1:] * q[:-1], axis=1) < 0]  # the signs, continuous over the preview
    q = np.where((np.cumsum(flips) % 2 == 1)[:, None], -q, q)
    return q, body_rate_np(q_minus, q, q_plus, h)


class PoseController:
    """:class:`~octospar.model.blocks.Controller` that outputs rotor forces, solving every T_s.

    Parameters
    ----------
    config
        ``pose_mpc`` settings, the believed vehicle and rotor, ``allocator`` (the rotor bounds).
    vehicle
        The vehicle (CAM, K_F).
    tick_s
        The loop tick [s].
    """

    output: Literal["wrench", "rotors"] = "rotors"

    def __init__(self, config: Belief, vehicle: VehicleModel, tick_s: float):
        s = config.pose_mpc
        self.settings, self.vehicle, self.config = s, vehicle, config
        n = vehicle.n_rotors
        self.delay = round(config.rotor.dead_time_s / s.sample_time_s)
        self.layout = parameter_layout(s, n, self.delay)
        weight = config.vehicle.hover_force_N
        lb, ub = rotor_bounds(vehicle, weight, config.allocator)
        solver = None
        if s.solver == "riccati" and config.simulation.compiled:
            lag = math.exp(-s.sample_time_s / config.rotor.time_constant_s)
            try:
                solver = RiccatiRTI(rigid_step(config, vehicle, s.sample_time_s), self.layout, s.Np, self.delay,
                                    vehicle.cam, lag, np.tile(lb, s.Np), np.tile(ub, s.Np), max_iter=s.max_iter)  # fmt: skip
            except RuntimeError as e:  # no C compiler: the same OCP, condensed (several times slower)
                logging.getLogger(__name__).warning(f"{e}; solving the pose OCP condensed instead")
        residual = pose_residual(s, config, vehicle, self.delay) if solver is None else None
        self.horizon = RecedingHorizon(residual, n, s.Nc, lb, ub, max_iter=s.max_iter,
                                       compiled=config.simulation.compiled, expand=False,
                                       shift_every=s.move_steps, solver=solver)  # fmt: skip
        self.P = vehicle.pinv()
        hover = vehicle.allocate(np.array([0.0, 0.0, weight, 0.0, 0.0, 0.0]))
        self.horizon.plan = np.tile(np.clip(hover, lb, ub), s.Nc)
        self.command = np.clip(hover, lb, ub)
        self.f_model = self.command.copy()  # the rotor forces the model believes
        self.pending = [self.command.copy() for _ in range(max(self.delay, 1))]
        self.every, self.tick_s = round(s.sample_time_s / tick_s), tick_s
        unwalled = 0 not in walled_axes(config.blade) and s.Q_p_unwalled is not None
        self._p = self.layout.pack(
            sqrt_Q=self._sqrt_Q(unwalled, s.Q_v, s.Q_q), sqrt_R=math.sqrt(s.R), sqrt_R_d=math.sqrt(s.R_d)
        )
        self.a = math.exp(-s.sample_time_s / config.rotor.time_constant_s)
        self._b = 1 - self.a  # the lag's weight of the command acting
        self.incidents: list[tuple[float, str, dict]] = []
        # the OCP's parameters in one call (compiled where the config compiles, else CasADi's virtual machine)
        self._assemble = FastFunction(parameter_function(self.layout, s.Np, n), compiled=config.simulation.compiled,
                                      kind="mpc")  # fmt: skip
        v = config.vehicle
        self._assemble.inputs[_INPUT["vehicle"]][...] = (v.mass_kg, v.drag_N_s_m, v.gravity_m_s2)
        self._pending_rows = np.reshape(self._assemble.inputs[_INPUT["pending"]], (-1, n))  # views of its rows
        self._set_constants()
        self._turned = False  # whether the parameter function's attitude rows hold an attitude

    def _set_constants(self) -> None:
        """The allocation and the weights into the parameter function's buffers (they change with a lost rotor)."""
        inputs = self._assemble.inputs
        inputs[_INPUT["pinv"]][...], inputs[_INPUT["base"]][...] = self.P, self._p

    def _sqrt_Q(
        self, unwalled: bool, Q_v: float, Q_q: float, Q_p: tuple[float, float, float] | None = None
    ) -> np.ndarray:
        """Square roots of the state weights [v, p, w, q]; ``unwalled``: x has no walls (the thesis's tube),
        so it gives way to the walled axes, where the tube narrows; ``Q_p`` (default the settings') when
        x is walled."""
        s = self.settings
        walled = Q_p or s.Q_p
        position = (s.Q_p_unwalled, *walled[1:]) if unwalled else walled
        return np.sqrt(np.r_[np.full(3, Q_v), position, np.full(3, s.Q_w), np.full(3, Q_q)])

    def due(self, tick: int) -> bool:
        """Whether the MPC solves at loop tick ``tick``."""
        return tick % self.every == 0

    def step(self, t: float, estimate: Estimate, trajectory: Trajectory) -> np.ndarray:
        """Rotor force commands for this tick (the same array between solves)."""
        if round(t / self.tick_s) % self.every:
            return self.command
        s = self.settings
        lookahead = getattr(trajectory, "lookahead", None)  # the loop's Reference: one evaluation for all
        if lookahead is not None:
            ref, vel, acc = lookahead(t, s.Np, s.sample_time_s)
        else:
            ts = t + s.sample_time_s * np.arange(s.Np)
            ref, vel, acc = (
                trajectory.preview(t, s.Np, s.sample_time_s),
                trajectory.velocity(ts),
                trajectory.acceleration(ts),
            )
        attitude = getattr(trajectory, "attitude", None)
        turned, toward = None, _LEVEL  # [w, q[1:4]] level, and q in the q0 >= 0 hemisphere, unless there is an attitude
        if attitude is not None:  # at the position preview's times t + k T_s, k = 1..N_p
            q_ref, w_ref = attitude_reference(attitude, t + s.sample_time_s * np.arange(1, s.Np + 1))
            turned, toward = np.hstack((w_ref, q_ref[:, 1:])), q_ref[0]  # x - ref small where q is near q_ref
        par = self._parameters(ref, vel, acc, turned, toward, estimate)
        u, info = self.horizon.solve(par)
        if not info.success:
            self.incidents.append((t, "solver_failure", {"mpc": "pose", "status": info.status}))
        acting = self.pending[0] if self.delay else u
        self.f_model = self.a * self.f_model + self._b * acting
        if self.delay:
            self.pending = self.pending[1:] + [u]
        self.command = u
        return u

    def _parameters(self, ref: np.ndarray, vel: np.ndarray, acc: np.ndarray, turned: np.ndarray | None,
                    toward: np.ndarray, estimate: Estimate) -> np.ndarray:  # fmt: skip
        """The OCP's parameters by :func:`parameter_function` (its output buffer, which the next call overwrites)."""
        fn = self._assemble
        for row, u_k in zip(self._pending_rows, self.pending):
            row[:] = u_k
        if turned is not None or self._turned:
            fn.inputs[_INPUT["turned"]][...] = 0.0 if turned is None else turned
            self._turned = turned is not None
        return fn(ref, vel, acc, None, toward, estimate.v, estimate.p, estimate.w, estimate.q, self.f_model, None,
                  self.command, estimate.wrench_ext)[0]  # fmt: skip

    def disable_rotor(self, index: int, remaining_N: float = 0.0) -> None:
        """Plan without rotor ``index`` (0-based) from now on.

        Its command is held at zero and the feed-forward is the least-norm allocation of the remaining
        CAM; the other rotors keep their bounds, and the position is held at ``Q_p_after_fault`` (default
        ``Q_p``), x too even in the tube.
        Without one rotor no level hover keeps every other rotor's sign (``docs/faults.md``): the vehicle holds its
        position tilted, which the attitude weight ``Q_q_after_fault`` allows, while ``Q_v_after_fault``
        damps the drift that the tilting costs; the weights on the feed-forward (which now asks for
        reversals) and on the rate of change fall to ``R_after_fault`` and ``R_d_after_fault``. The
        model keeps the full CAM: the rotor's force there starts from ``remaining_N`` [N], what it
        still gives, and decays with its lag under zero commands, as in the plant.
        """
        n = self.vehicle.n_rotors
        gone = np.arange(n) == index
        solver = self.horizon.solver
        self.horizon.set_bounds(np.where(gone, 0.0, solver.lb[:n]), np.where(gone, 0.0, solver.ub[:n]))
        self.horizon.plan = np.where(np.tile(gone, self.settings.Nc), 0.0, self.horizon.plan)  # also the fallback
        self.P = self.vehicle.without_rotor(index).pinv()
        self.f_model = np.where(gone, remaining_N, self.f_model)
        self.pending = [np.where(gone, 0.0, u) for u in self.pending]
        self.command = np.where(gone, 0.0, self.command)  # its last command, for the rate penalty
        s = self.settings
        sqrt_Q = self._sqrt_Q(False, s.Q_v_after_fault, s.Q_q_after_fault, s.Q_p_after_fault)  # x held, too
        self._p = self.layout.pack(self._p, sqrt_Q=sqrt_Q, sqrt_R=math.sqrt(s.R_after_fault),
                                   sqrt_R_d=math.sqrt(s.R_d_after_fault))  # fmt: skip
        self._set_constants()

    def summary(self) -> dict[str, Any]:
        """Solve statistics and the rotor bounds."""
        return {"mpc_pose": self.horizon.stats.summary(), "mpc_att": {}, "mpc_pos": {},
                "torque_bound_Nm": None, "force_bound_dev_N": None}  # fmt: skip

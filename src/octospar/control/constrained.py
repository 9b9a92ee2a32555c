"""Constrained allocation: a small QP per new wrench, and input bounds from the attainable set.

Each rotor keeps the sign it has in hover (|f_i| between ``min_force_N`` and K_F, no reversal) unless
the config allows reversals. When the least-norm
forces f_ln = pinv(V) w leave those bounds, a first QP moves them through the CAM's null space,

    min_a ||a||^2   s.t.   lb <= f_ln + N a <= ub,

which realises w exactly with the smallest change. When no such a exists, w is not attainable;
a second QP holds the torques exactly and gives up force components in the order of the
weights W (F_z, F_x, F_y by default), and only if even the torques are out of reach a third one
weighs everything (torques first):

    min_f  rho ||W (V f - w)||^2 + ||f - f_ln||^2   s.t.  lb <= f <= ub  [and V_tau f = tau].

Every request that could not be realised is counted.

The MPCs' input boxes come from the same set (:func:`attainable_bounds`, linear programmes over the
CAM's null-space coordinates).
"""

from __future__ import annotations

import itertools
from typing import Any

import casadi as ca
import numpy as np
from scipy.linalg import null_space
from scipy.optimize import linprog

from octospar.control.allocation import InputBounds, check_hover
from octospar.errors import InputError
from octospar.model.codegen import FastFunction
from octospar.model.vehicle import VehicleModel, least_norm
from octospar.params import AllocatorSettings


def rotor_bounds(vehicle: VehicleModel, weight_N: float, settings: AllocatorSettings):
    """Per-rotor (lb, ub) [N]: the hover sign kept with a margin, or +-K_F when reversals are allowed.

    A rotor taken out (:meth:`~octospar.model.vehicle.VehicleModel.without_rotor`) is held at zero.

    Raises
    ------
    InputError
        When the rotors cannot hold the weight (:func:`~octospar.control.allocation.check_hover`).
    """
    kf, m = vehicle.K_F_N, settings.min_force_N
    s = np.sign(check_hover(vehicle.pinv(), kf, weight_N))
    dead = ~vehicle.cam.any(axis=0)
    if settings.allow_reversal:
        lb, ub = np.full(vehicle.n_rotors, -kf), np.full(vehicle.n_rotors, kf)
    else:
        lb, ub = np.where(s > 0, m, -kf), np.where(s > 0, kf, -m)
    return np.where(dead, 0.0, lb), np.where(dead, 0.0, ub)


def _largest_step(P, N, lb, ub, base, direction, corners) -> float | None:
    """max t >= 0 such that base + t direction + c is realised within [lb, ub] for every corner c;
    None if not even t = 0 is."""
    k, n, d = len(corners), P.shape[0], N.shape[1]
    rows, rhs = [], []
    for j, c in enumerate(corners):  # f_j = P (base + t direction + c) + N alpha_j
        block = np.zeros((n, 1 + k * d))
        block[:, 0] = P @ direction
        block[:, 1 + j * d : 1 + (j + 1) * d] = N
        f0 = P @ (base + c)
        rows += [block, -block]
        rhs += [ub - f0, f0 - lb]
    res = linprog(np.r_[-1.0, np.zeros(k * d)], A_ub=np.vstack(rows), b_ub=np.concatenate(rhs),
                  bounds=[(0, None)] + [(None, None)] * (k * d), method="highs")  # fmt: skip
    return float(res.x[0]) if res.status == 0 else None


def attainable_bounds(vehicle: VehicleModel, weight_N: float, settings: AllocatorSettings) -> InputBounds:
    """Input boxes from the attainable set within :func:`rotor_bounds`, using the null space.

    The attitude MPC's torque box is ``settings.attitude_torque_Nm``. Each body-force axis gets, in each
    direction, with a torque box of ``settings.torque_reserve_Nm``
    kept free, the largest deviation from hover at which every corner of that torque box is still
    realised (the other force axes at hover), times ``settings.box_margin``: ``force_dev_N`` is then (2, 3),
    the deviations below and above hover. Requests beyond what the rotors
    can give at once (two axes at their limits together) are left to the allocator's priorities.

    Raises
    ------
    InputError
        When the torque reserve cannot be held even in hover.
    """
    hover = np.array([0.0, 0.0, weight_N, 0.0, 0.0, 0.0])
    lb, ub = rotor_bounds(vehicle, weight_N, settings)
    P, N = vehicle.pinv(), null_space(vehicle.cam)
    tau = np.asarray(settings.torque_reserve_Nm, dtype=float)
    shown = ", ".join(f"{x:g}" for x in tau)
    corners = np.array([np.r_[0.0, 0.0, 0.0, tau * np.array(c)] for c in itertools.product((-1.0, 1.0), repeat=3)])
    dev = np.zeros((2, 3))
    for axis in range(3):
        for side, sign in enumerate((-1.0, 1.0)):
            e = np.zeros(6)
            e[axis] = sign
            step = _largest_step(P, N, lb, ub, hover, e, corners)
            if step is None:
                raise InputError(f"the rotors cannot hold a torque reserve of ({shown}) N m in hover", "allocator")
            dev[side, axis] = step
    dev *= settings.box_margin  # rows: below hover, above hover
    if np.any(dev <= 0):
        raise InputError(f"no force deviation is attainable with a torque reserve of ({shown}) N m", "allocator")
    att = np.asarray(settings.attitude_torque_Nm, dtype=float)
    return InputBounds(float(att.min()), dev, hover[:3].copy(), torque_box_Nm=att.copy())


class ConstrainedAllocator:
    """QP allocation within per-rotor bounds, realising the wrench in the order of priority.

    Parameters
    ----------
    vehicle
        CAM and K_F.
    weight_N
        m g [N]: the hover wrench whose rotor signs are kept.
    settings
        Margins, priority weights, reversal policy.
    """

    def __init__(self, vehicle: VehicleModel, weight_N: float, settings: AllocatorSettings):
        self.V, self.P = vehicle.cam, vehicle.pinv()
        self.lb, self.ub = rotor_bounds(vehicle, weight_N, settings)
        W = np.asarray(settings.priority_weights, dtype=float)
        rho = settings.rho
        self._VtW = rho * self.V.T * W  # rho V^T W
        self._H = 2 * (self._VtW @ self.V + np.eye(vehicle.n_rotors))
        n = vehicle.n_rotors
        qp = ca.conic("allocation_qp", "qrqp", {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity(0, n)},
                      {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False})  # fmt: skip
        self._qp = FastFunction(qp, compiled=False, kind="allocation")
        self._qp.inputs[0][...] = self._H
        self._qp.inputs[5][...], self._qp.inputs[6][...] = self.lb, self.ub
        self.N = null_space(self.V)
        d = self.N.shape[1]
        opts = {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False}
        ns = ca.conic("null_space_qp", "qrqp", {"h": ca.Sparsity.dense(d, d), "a": ca.Sparsity.dense(n, d)}, opts)
        self._ns = FastFunction(ns, compiled=False, kind="allocation")
        self._ns.inputs[0][...] = 2 * np.eye(d)
        self._ns.inputs[2][...] = self.N
        self._ns.inputs[5][...], self._ns.inputs[6][...] = -1e3, 1e3  # a itself is free
        Vf, Vt = self.V[:3], self.V[3:]
        WF = W[:3]
        tq = ca.conic("torque_held_qp", "qrqp", {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity.dense(3, n)}, opts)
        self._tq = FastFunction(tq, compiled=False, kind="allocation")
        self._VftW = rho * Vf.T * WF
        self._tq.inputs[0][...] = 2 * (self._VftW @ Vf + np.eye(n))
        self._tq.inputs[2][...] = Vt
        self._tq.inputs[5][...], self._tq.inputs[6][...] = self.lb, self.ub
        self.tol = settings.attainable_tol
        self.unattainable = 0
        self.qp_solves = 0
        self.sign_changes = 0
        self._last: np.ndarray | None = None

    def __call__(self, wrench: np.ndarray) -> np.ndarray:
        """Rotor force commands [N] for a body wrench [N, N m]."""
        w = np.asarray(wrench, dtype=float)
        f = least_norm(self.P, self.V, w)
        if np.any(f < self.lb) or np.any(f > self.ub):
            self.qp_solves += 1
            f = self._allocate(w, f)
        if self._last is not None:
            self.sign_changes += int(np.count_nonzero(f * self._last < 0))
        self._last = f
        return f

    def _allocate(self, w: np.ndarray, f_ln: np.ndarray) -> np.ndarray:
        """The QPs of the module docstring, for a least-norm answer outside the bounds."""
        tol = self.tol * max(1.0, np.abs(w).max())
        self._ns.inputs[3][...], self._ns.inputs[4][...] = self.lb - f_ln, self.ub - f_ln
        a = self._ns.trigger()[0]
        f = f_ln + self.N @ a
        if self._inside(f):
            return np.minimum(np.maximum(f, self.lb), self.ub)  # exact: V f = w
        self.unattainable += 1
        self._tq.inputs[1][...] = -2 * (self._VftW @ w[:3] + f_ln)
        self._tq.inputs[3][...] = self._tq.inputs[4][...] = w[3:]
        f = self._tq.trigger()[0]
        if self._inside(f) and np.abs(self.V[3:] @ f - w[3:]).max() <= tol:
            return np.minimum(np.maximum(f, self.lb), self.ub)  # torques held, forces given up by priority
        self._qp.inputs[1][...] = -2 * (self._VtW @ w + f_ln)
        x = self._qp.trigger()[0]
        return (
            np.minimum(np.maximum(x, self.lb), self.ub) if np.all(np.isfinite(x)) else np.clip(f_ln, self.lb, self.ub)
        )

    def _inside(self, f: np.ndarray) -> bool:
        return bool(np.all(np.isfinite(f)) and np.all(f >= self.lb - 1e-9) and np.all(f <= self.ub + 1e-9))

    def summary(self) -> dict[str, Any]:
        """QP solves, unattainable requests and command sign changes."""
        return {"qp_solves": self.qp_solves, "unattainable": self.unattainable,
                "command_sign_changes": self.sign_changes, "saturations": self.unattainable}  # fmt: skip

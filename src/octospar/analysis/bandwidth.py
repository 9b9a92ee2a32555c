"""Linearisation at hover and SISO closed-loop bandwidths (§4.5, Eq. 4.12-4.17, Table 4.2, E7).

A and B are the Jacobians of the one rigid-body model (:func:`octospar.model.rhs`) at hover,
with the body wrench as input. For each output/input pair G_ij = C_i (sI - A)^-1 B_j is closed
with unity feedback, T = G/(1+G), and its bandwidth is the first frequency at which |T(jw)|
falls below |T(0)|/sqrt(2) (MATLAB's ``bandwidth``).

E7: Table 4.2's 29.4 rad/s is the bandwidth from a torque to an attitude *angle* (small-angle
phi = 2 q1, so G = 1/(I s^2)); to the quaternion component q1 itself (G = 1/(2 I s^2)) it is
20.8 rad/s. The translational 1.6 rad/s is 1/(m s^2 + C_d s + 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from octospar.model import N_STATES, rhs
from octospar.params import Config

#: Outputs: position (x, y, z), quaternion vector part (q1, q2, q3) and small-angle attitude 2 q_vec.
OUTPUTS = ("x", "y", "z", "q1", "q2", "q3", "roll", "pitch", "yaw")
INPUTS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


def linearise(config: Config) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A (13x13), B (13x6) at hover and C (9x13) for :data:`OUTPUTS`."""
    v = config.vehicle
    x = ca.SX.sym("x", N_STATES)
    u = ca.SX.sym("u", 6)
    f = rhs(x, u[:3], u[3:], mass=v.mass_kg, inertia=v.inertia_kg_m2, drag=v.drag_N_s_m, gravity=v.gravity_m_s2)
    jac = ca.Function("hover_jacobians", [x, u], [ca.jacobian(f, x), ca.jacobian(f, u)])
    x0 = np.zeros(N_STATES)
    x0[9] = 1.0
    u0 = np.array([0, 0, v.hover_force_N, 0, 0, 0])
    A, B = (np.array(m) for m in jac(x0, u0))
    C = np.zeros((len(OUTPUTS), N_STATES))
    for i in range(3):
        C[i, 3 + i] = 1.0  # position
        C[3 + i, 10 + i] = 1.0  # quaternion component
        C[6 + i, 10 + i] = 2.0  # small-angle attitude angle
    return A, B, C


def closed_loop_bandwidth(A: np.ndarray, b: np.ndarray, c: np.ndarray, w_max: float = 1e4) -> float:
    """Bandwidth of T = G/(1+G) for the SISO G(s) = c (sI - A)^-1 b [rad/s].

    G is evaluated from the state space directly, so the integrators and the modes the pair
    cannot see need no cancelling. Returns nan if G is identically zero and inf if |T| never
    falls below |T(0)|/sqrt(2) up to ``w_max``; |T(0)| is taken at 1e-6 rad/s.
    """
    n = A.shape[0]

    def gain(w: float) -> float:
        g = c @ np.linalg.solve(1j * w * np.eye(n) - A, b)
        return float(np.abs(g / (1 + g)))

    grid = np.logspace(-4, np.log10(w_max), 600)
    gains = np.array([gain(w) for w in grid])
    if gains.max() < 1e-12:
        return float("nan")
    target = gain(1e-6) / np.sqrt(2)
    below = np.flatnonzero(gains < target)
    if below.size == 0:
        return float("inf")
    k = below[0]
    if k == 0:
        return float(grid[0])
    return float(brentq(lambda w: gain(w) - target, grid[k - 1], grid[k], xtol=1e-10))


@dataclass(frozen=True)
class BandwidthReport:
    """Bandwidths per (output, input) pair and the two figures of Table 4.2 [rad/s]."""

    pairs: dict[str, dict[str, float]]
    translational_rad_s: float
    rotational_rad_s: float
    rotational_quaternion_rad_s: float
    blade_rad_s: float


def bandwidths(config: Config) -> BandwidthReport:
    """Closed-loop bandwidths of every output/input pair at hover (Table 4.2)."""
    A, B, C = linearise(config)
    pairs: dict[str, dict[str, float]] = {}
    for i, out in enumerate(OUTPUTS):
        pairs[out] = {}
        for j, inp in enumerate(INPUTS):
            pairs[out][inp] = closed_loop_bandwidth(A, B[:, j], C[i])

    def largest(outs, ins):
        vals = [pairs[o][k] for o in outs for k in ins if np.isfinite(pairs[o][k])]
        return float(max(vals)) if vals else float("nan")

    return BandwidthReport(
        pairs=pairs,
        translational_rad_s=largest(("x", "y", "z"), INPUTS[:3]),
        rotational_rad_s=largest(("roll", "pitch", "yaw"), INPUTS[3:]),
        rotational_quaternion_rad_s=largest(("q1", "q2", "q3"), INPUTS[3:]),
        blade_rad_s=2 * np.pi * config.blade.frequency_hz,
    )

"""Quaternion helpers (App. C), written with CasADi operations so they serve numbers and symbols.

Convention: q = [q0, q1, q2, q3] with q0 the scalar part; R(q) maps body to inertial
coordinates (Eq. 3.12/3.56).
"""

from __future__ import annotations

import casadi as ca
import numpy as np


def rotation(q):
    """Body-to-inertial rotation matrix Q(q) (Eq. 3.56), 3x3; q need not be normalised."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    return ca.vertcat(
        ca.horzcat(q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q0 * q3), 2 * (q0 * q2 + q1 * q3)),
        ca.horzcat(2 * (q1 * q2 + q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q2 * q3 - q0 * q1)),
        ca.horzcat(2 * (q1 * q3 - q0 * q2), 2 * (q0 * q1 + q2 * q3), q0**2 - q1**2 - q2**2 + q3**2),
    )


def rate(q, w):
    """Quaternion derivative 0.5 * q (x) [0, w] (Eq. 3.58) for body rates w = [p, q, r] [rad/s]."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    p, qq, r = w[0], w[1], w[2]
    return 0.5 * ca.vertcat(
        -p * q1 - qq * q2 - r * q3,
        p * q0 + r * q2 - qq * q3,
        qq * q0 - r * q1 + p * q3,
        r * q0 + qq * q1 - p * q2,
    )


def rotation_np(q: np.ndarray) -> np.ndarray:
    """Numeric Q(q), shape (3, 3) (the same entries as :func:`rotation`)."""
    q0, q1, q2, q3 = (float(v) for v in q)
    return np.array([
        [q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q0 * q3), 2 * (q0 * q2 + q1 * q3)],
        [2 * (q1 * q2 + q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q0 * q1 + q2 * q3), q0**2 - q1**2 - q2**2 + q3**2],
    ])  # fmt: skip


def error(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """Component-wise error q - q_ref with q and -q identified (the sign nearer q_ref), shape (..., 4)."""
    q = np.asarray(q, dtype=float)
    q_ref = np.broadcast_to(np.asarray(q_ref, dtype=float), q.shape)
    sign = np.where(np.sum(q * q_ref, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    return sign * q - q_ref

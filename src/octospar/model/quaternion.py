"""Quaternion helpers (App. C), written with CasADi operations so they serve numbers and symbols.

Convention: q = [q0, q1, q2, q3] with q0 the scalar part; R(q) maps body to inertial
coordinates (Eq. 3.12/3.56).
"""

from __future__ import annotations

import casadi as ca
import numpy as np


def rotation_entries(q0, q1, q2, q3):
    """The nine entries of Q(q) (Eq. 3.56) as rows, for numbers, NumPy arrays or CasADi symbols alike."""
    return (
        (q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q0 * q3), 2 * (q0 * q2 + q1 * q3)),
        (2 * (q1 * q2 + q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q2 * q3 - q0 * q1)),
        (2 * (q1 * q3 - q0 * q2), 2 * (q0 * q1 + q2 * q3), q0**2 - q1**2 - q2**2 + q3**2),
    )


def rotation(q):
    """Body-to-inertial rotation matrix Q(q) (Eq. 3.56), 3x3; q need not be normalised."""
    return ca.vertcat(*(ca.horzcat(*row) for row in rotation_entries(q[0], q[1], q[2], q[3])))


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
    q0, q1, q2, q3 = np.asarray(q, dtype=float).ravel().tolist()  # Python floats, faster than numpy's scalars
    return np.array(rotation_entries(q0, q1, q2, q3))


def error(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """Component-wise error q - q_ref with q and -q identified (the sign nearer q_ref), shape (..., 4)."""
    q = np.asarray(q, dtype=float)
    q_ref = np.broadcast_to(np.asarray(q_ref, dtype=float), q.shape)
    sign = np.where(np.sum(q * q_ref, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    return sign * q - q_ref


def product_np(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a (x) b of quaternions [q0, q1, q2, q3], broadcast over the leading axes, shape (..., 4)."""
    a0, a1, a2, a3 = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    b0, b1, b2, b3 = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack([a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3, a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
                     a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1, a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0], axis=-1)  # fmt: skip


def body_rate_np(q_minus: np.ndarray, q: np.ndarray, q_plus: np.ndarray, h: float) -> np.ndarray:
    """Body rates w = 2 vec(conj(q) (x) dq/dt) [rad/s] of unit quaternions q (..., 4), dq/dt the central
    difference (q_plus - q_minus) / (2 h) of the quaternions h [s] before and after, their signs aligned
    with q's (either sign of q gives the same w); shape (..., 3)."""
    q = np.asarray(q, dtype=float)
    q_minus, q_plus = (np.asarray(n, dtype=float) for n in (q_minus, q_plus))
    q_minus, q_plus = (np.where(np.sum(n * q, axis=-1, keepdims=True) < 0, -n, n) for n in (q_minus, q_plus))
    conj = q * np.array([1.0, -1.0, -1.0, -1.0])
    return 2 * product_np(conj, (q_plus - q_minus) / (2 * h))[..., 1:]

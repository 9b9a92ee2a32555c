"""The control allocation matrix (CAM) and the grid of rotor directions the search walks.

Eq. 2.6/2.12: column i of V is [x_i ; p_i x x_i + kappa x_i], where x_i is rotor i's unit
thrust direction and p_i its position, both in the body frame. The thesis (App. G.3)
gives every rotor the same sign of the drag torque term; so does this module.
"""

from __future__ import annotations

import numpy as np

from octospar.model.vehicle import cam

__all__ = [
    "cam",
    "condition_number",
    "directions_from_pairs",
    "hover_forces",
    "pair_columns",
    "pair_directions",
    "rotation_x",
]


def rotation_x(angle_rad: float) -> np.ndarray:
    """Rotation matrix about the x axis, R_x(phi) (Eq. 2.20)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def pair_directions(levels: int, c_sign: int, b_sign: int) -> np.ndarray:
    """Grid of thrust directions for the first rotor of a pair (Table 2.2, App. G.3).

    The coefficient c runs over ``levels`` values from 0 to 1 (times ``c_sign``); for each,
    b runs over ``levels`` values from 0 to sqrt(1 - c^2) (times ``b_sign``); a makes the
    vector a unit vector. The second rotor of the pair mirrors a (a_2 = -a_1).

    Returns
    -------
    numpy.ndarray
        Shape (levels**2, 3), rows (a, b, c), in the order of the thesis's nested loops
        (c outer, b inner) [-].
    """
    frac = np.arange(levels) / (levels - 1)  # same rounding as the thesis loop (k-1)/(n-1)
    c = np.repeat(frac, levels)
    b = np.sqrt(1.0 - c**2) * np.tile(frac, levels)
    # 1 - b^2 - c^2 can round to a tiny negative number on the edge of the grid.
    a = np.sqrt(np.clip(1.0 - b**2 - c**2, 0.0, None))
    return np.column_stack([a, b_sign * b, c_sign * c])


def pair_columns(first: np.ndarray) -> np.ndarray:
    """Thrust directions of both rotors of a pair from the first one's, shape (..., 3, 2)."""
    first = np.asarray(first, dtype=float)
    second = first * np.array([-1.0, 1.0, 1.0])
    return np.stack([first, second], axis=-1)


def directions_from_pairs(firsts: np.ndarray) -> np.ndarray:
    """Orientation matrix X, shape (3, 2K), from the first rotor of each of K pairs, shape (K, 3)."""
    cols = pair_columns(np.asarray(firsts, dtype=float))  # (K, 3, 2)
    return np.concatenate(list(cols), axis=1)


def condition_number(V: np.ndarray) -> float:
    """Ratio of the largest to the smallest singular value of V [-] (Eq. 2.14)."""
    s = np.linalg.svd(V, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def hover_forces(V: np.ndarray, weight_N: float) -> np.ndarray:
    """Least-norm rotor forces that hold the weight, pinv(V) [0, 0, m g, 0, 0, 0] [N] (E2)."""
    wrench = np.zeros(V.shape[0])
    wrench[2] = weight_N
    return np.linalg.pinv(V) @ wrench

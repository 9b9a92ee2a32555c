"""Named layouts of the vectors that pass between blocks: state, measurement, OCP parameters.

A :class:`VectorLayout` gives every part of a flat vector a name, so code says
``layout.slice("q")`` or ``layout.pack(q=..., w=...)`` instead of ``p[3:7]``.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import numpy as np


class VectorLayout:
    """Consecutive named parts of a flat vector.

    Parameters
    ----------
    parts
        Name -> length, in vector order.
    """

    def __init__(self, parts: Mapping[str, int]):
        self.sizes = dict(parts)
        self.slices: dict[str, slice] = {}
        i = 0
        for name, n in self.sizes.items():
            self.slices[name] = slice(i, i + n)
            i += n
        self.size = i

    def slice(self, name: str) -> slice:
        """Where ``name`` sits in the vector."""
        return self.slices[name]

    def split(self, vector) -> dict:
        """The parts of ``vector`` (numbers or CasADi symbols) by name."""
        return {name: vector[s] for name, s in self.slices.items()}

    def symbols(self, name: str = "p") -> tuple[ca.SX, dict]:
        """A symbolic vector of this layout and its named parts."""
        p = ca.SX.sym(name, self.size)
        return p, self.split(p)

    def pack(self, out: np.ndarray | None = None, **values) -> np.ndarray:
        """Write named parts into ``out`` (a new zero vector by default); returns it."""
        v = np.zeros(self.size) if out is None else out
        for name, value in values.items():
            v[self.slices[name]] = value
        return v


#: The rigid-body state (Eq. 3.60): inertial velocity [m/s], position [m], body rates [rad/s], quaternion.
STATE = VectorLayout({"v": 3, "p": 3, "w": 3, "q": 4})
#: One sample of all sensors (Table 3.5): position, velocity, acceleration, body rates, quaternion.
MEASUREMENT = VectorLayout({"p": 3, "v": 3, "a": 3, "w": 3, "q": 4})

"""What the loop records at every sensor sample: time, estimate, external-wrench estimate, command."""

from __future__ import annotations

import numpy as np

from octospar.model.blocks import Estimate


class Recorder:
    """Appends one row per sensor sample; :meth:`arrays` returns them stacked."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.p: list[np.ndarray] = []
        self.q: list[np.ndarray] = []
        self.wrench_ext: list[np.ndarray] = []
        self.wrench: list[np.ndarray] = []

    def record(self, t: float, estimate: Estimate, command: np.ndarray) -> None:
        """One sample: the estimate used at ``t`` [s] and the command it produced."""
        self.t.append(t)
        self.p.append(estimate.p)  # estimates and commands are new arrays each time: no copies needed
        self.q.append(estimate.q)
        self.wrench_ext.append(estimate.wrench_ext)
        self.wrench.append(command)

    def arrays(self) -> dict[str, np.ndarray]:
        """``est_t`` (m,), ``est_pq`` (m, 7), ``est_wrench_ext`` (m, 6), ``est_f_ext_z`` (m,), ``wrench_cmd``
        (m, 6 or N)."""
        pq = np.hstack([np.reshape(self.p, (-1, 3)), np.reshape(self.q, (-1, 4))])
        return {"est_t": np.array(self.t), "est_pq": pq,
                "est_wrench_ext": np.reshape(self.wrench_ext, (-1, 6)),
                "est_f_ext_z": np.reshape(self.wrench_ext, (-1, 6))[:, 2], "wrench_cmd": np.array(self.wrench)}  # fmt: skip

"""Rotor faults injected into the plant's commands (``config.faults``): failure, loss, stuck."""

from __future__ import annotations

import numpy as np

from octospar.params import Faults


class RotorFault:
    """Changes what one rotor realises from the fault's plant step on.

    Parameters
    ----------
    faults
        Which rotor, what kind, when.
    dt_s
        Plant step [s].
    """

    def __init__(self, faults: Faults, dt_s: float):
        assert faults.rotor is not None  # built only for a configured fault
        self.rotor = faults.rotor - 1
        self.kind = faults.kind
        self.effectiveness = faults.effectiveness
        self.step = int(round(faults.time_s / dt_s))
        self.stuck_at: float | None = None

    def apply(self, cmd: np.ndarray, start: int, n: int) -> np.ndarray:
        """The commands acting at plant steps start..start+n-1 as the faulty rotor realises them.

        ``cmd`` is (N, n), or one column (N, 1) held over the chunk, which is widened to (N, n)
        when the fault begins inside the chunk. Returns ``cmd`` itself before the fault.
        """
        if start + n <= self.step:
            return cmd
        j = max(self.step - start, 0)
        out = np.repeat(cmd, n, axis=1) if cmd.shape[1] == 1 and j > 0 else cmd.copy()
        i = self.rotor
        if self.kind == "stuck":
            if self.stuck_at is None:
                self.stuck_at = float(out[i, j])
            out[i, j:] = self.stuck_at
        elif self.kind == "failure":
            out[i, j:] = 0.0
        else:
            out[i, j:] *= self.effectiveness
        return out

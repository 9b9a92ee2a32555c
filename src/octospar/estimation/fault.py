"""Detection of a failed or degraded rotor from the disturbance observer's residual.

When rotor i stops giving (part of) its commanded force f_i, the body wrench falls short by
V_i f_i, and a full-axis wrench observer sees that shortfall as an external wrench. In body axes,
scaled so that 1 N and 0.1 N m weigh alike, the residual r is compared with every rotor's
signature s_i = -V_i f_i: the share of r that s_i explains is cos^2 of their angle (the angle
below 90 degrees: a rotor that gives more than asked is not a lost one). A rotor is declared faulty
when |r| exceeds the threshold and one signature explains at least ``min_explained`` of it, the
same rotor, for ``persistence_s``. The watch starts at ``arm_after_s``: the observer's own
start-up transient (up to 1.5 N in 0.1 s) is not a fault. r is taken against a slow baseline of
itself (time constant ``baseline_s``), so that what the observer has carried for seconds (a
heavier vehicle, rotors a few percent weak, a wind) is not read as a rotor lost now.
"""

from __future__ import annotations

import numpy as np

from octospar.model.quaternion import rotation_np
from octospar.params import FaultDetection

#: residual scaling: force [N] and torque [N m] entries of equal weight at 1 N and 0.1 N m
_SCALE = np.array([1.0, 1.0, 1.0, 10.0, 10.0, 10.0])


class FaultDetector:
    """Watches the observer's wrench and names the faulty rotor once.

    Parameters
    ----------
    settings
        Threshold, explained share, persistence.
    cam
        The CAM (6, N) the controller believes [-, m].
    """

    def __init__(self, settings: FaultDetection, cam: np.ndarray):
        self.settings = settings
        self.cam = np.asarray(cam, dtype=float)
        self.rotor: int | None = None  #: the faulty rotor (0-based), once detected
        self.time_s: float | None = None  #: when it was detected [s]
        self._candidate: int | None = None
        self._since = 0.0
        self._baseline: np.ndarray | None = None
        self._last_t = 0.0

    def step(self, t: float, q: np.ndarray, wrench_ext: np.ndarray, rotor_forces: np.ndarray) -> int | None:
        """The faulty rotor (0-based) at the tick it is detected, else None.

        Parameters
        ----------
        t
            Time [s].
        q
            Attitude estimate (w, x, y, z) [-].
        wrench_ext
            Observer's external wrench: inertial force [N], body torque [N m].
        rotor_forces
            Rotor forces commanded [N].
        """
        if self.rotor is not None or t < self.settings.arm_after_s:
            return None
        r = np.r_[rotation_np(q).T @ wrench_ext[:3], wrench_ext[3:]] * _SCALE
        if self.settings.baseline_s is not None:
            if self._baseline is None:  # from the first armed tick: what the observer carries by then
                self._baseline = r.copy()
            r = r - self._baseline
            self._baseline += min(1.0, (t - self._last_t) / self.settings.baseline_s) * r
            self._last_t = t
        norm2 = float(r @ r)
        best = None
        if norm2 > self.settings.threshold**2:
            sig = -(self.cam * rotor_forces) * _SCALE[:, None]
            dots, sizes = sig.T @ r, np.einsum("ij,ij->j", sig, sig)
            share = np.where((sizes > 0) & (dots > 0), dots**2 / np.maximum(sizes * norm2, 1e-300), 0.0)
            j = int(np.argmax(share))
            best = j if share[j] >= self.settings.min_explained else None
        if best is None or best != self._candidate:
            self._candidate, self._since = best, t
            if best is None or self.settings.persistence_s > 0:
                return None
        if t - self._since >= self.settings.persistence_s:
            self.rotor, self.time_s = best, t
            return best
        return None

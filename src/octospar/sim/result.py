"""The result of a simulation: time series, events and metrics, and how they are saved."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.io

from octospar.model import STATE_NAMES
from octospar.sim.events import EndReason, Event, EventKind


@dataclass
class SimResult:
    """Time series at the plant rate, measurements at the sensor rate, events and metrics.

    Attributes
    ----------
    t : numpy.ndarray
        Plant time [s], shape (n,).
    x : numpy.ndarray
        True state, shape (n, 13), columns :data:`~octospar.model.STATE_NAMES`.
    rotor_forces, commands : numpy.ndarray
        Actual rotor forces and the (delayed, saturated) commands they follow, shape (n, 8) [N].
    f_ext_z, thrust_z : numpy.ndarray
        Ground/ceiling-effect force and the global-z rotor force it scales, shape (n,) [N].
    torque_disturbance : numpy.ndarray
        Random body torque, shape (n, 3) [N m].
    t_meas, y_meas, meas_valid : numpy.ndarray
        Sensor times (m,), measurements (m, 16) ([p, v, a, w, q]) and delivery flags (m,).
    since_reversal : numpy.ndarray
        Time since each rotor's force last changed sign, (n, 8) [s].
    events : list of Event
        Collisions, divergence, quaternion-norm faults, solver failures, in time order.
    end_reason : EndReason
        Why the flight ended.
    info : dict
        Seed, wall time, whether the plant ran compiled, and similar.
    """

    t: np.ndarray
    x: np.ndarray
    rotor_forces: np.ndarray
    commands: np.ndarray
    f_ext_z: np.ndarray
    thrust_z: np.ndarray
    torque_disturbance: np.ndarray
    t_meas: np.ndarray
    y_meas: np.ndarray
    meas_valid: np.ndarray
    since_reversal: np.ndarray | None = None
    events: list[Event] = field(default_factory=list)
    end_reason: EndReason = EndReason.COMPLETED
    info: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def final_state(self) -> dict[str, float]:
        """The last true state by name."""
        return {name: float(v) for name, v in zip(STATE_NAMES, self.x[-1])}

    @property
    def collided(self) -> bool:
        """Whether the flight ended against a wall."""
        return self.end_reason is EndReason.COLLISION

    def first(self, kind: EventKind) -> Event | None:
        """The first event of a kind, or None."""
        return next((e for e in self.events if e.kind is kind), None)

    def rotor_sign_changes(self) -> int:
        """How many times any rotor's actual force changed sign."""
        s = np.sign(self.rotor_forces)
        return int(np.sum(s[1:] * s[:-1] < 0))

    def _columns(self) -> dict[str, np.ndarray]:
        cols = {"t": self.t}
        cols.update({name: self.x[:, i] for i, name in enumerate(STATE_NAMES)})
        cols.update({f"f{i + 1}": self.rotor_forces[:, i] for i in range(self.rotor_forces.shape[1])})
        cols.update({f"u{i + 1}": self.commands[:, i] for i in range(self.commands.shape[1])})
        cols.update(f_ext_z=self.f_ext_z, thrust_z=self.thrust_z)
        cols.update({f"tau_d{k}": self.torque_disturbance[:, i] for i, k in enumerate("xyz")})
        return cols

    def save(self, folder: str | Path, formats: tuple[str, ...] = ("npz", "csv", "mat"), every: int = 1) -> list[Path]:
        """Write ``timeseries.{npz,csv,mat}`` (the ``formats`` asked for) and ``events.json``.

        ``every`` keeps every k-th plant sample of the plant-rate series (sensor-rate series are
        kept whole).
        """
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        cols: dict[str, Any] = {k: v[::every] for k, v in self._columns().items()}
        extra = {k: v[::every] if len(v) == len(self.t) else v for k, v in self.extra.items()}
        meas: dict[str, Any] = {"t_meas": self.t_meas, "y_meas": self.y_meas, "meas_valid": self.meas_valid, **extra}
        paths = []
        if "npz" in formats:
            paths.append(folder / "timeseries.npz")
            np.savez_compressed(paths[-1], **cols, **meas)
        if "csv" in formats:
            paths.append(folder / "timeseries.csv")
            with paths[-1].open("w", newline="") as fh:
                writer = csv.writer(fh)
                writer.writerow(cols)
                writer.writerows(np.column_stack(list(cols.values())).tolist())
        if "mat" in formats:
            paths.append(folder / "timeseries.mat")
            scipy.io.savemat(paths[-1], {**cols, **meas}, do_compression=True)
        paths.append(folder / "events.json")
        paths[-1].write_text(
            json.dumps(
                {"end_reason": self.end_reason.value, "events": [e.to_dict() for e in self.events], "info": self.info},
                indent=2,
                default=float,
            )
        )
        return paths

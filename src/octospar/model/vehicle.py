"""The vehicle as an artifact: rotor directions and positions, the CAM, and the rotors.

The design stage produces a :class:`VehicleModel`; the plant, the estimators, the allocators
and the closed loop take one. It is saved as JSON (``octospar design --out vehicle.json``) and
loaded back (``octospar fly --vehicle vehicle.json``), and every run folder keeps the one it
flew, so a run can be re-flown or replayed from its folder alone.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from octospar.errors import InputError, read_input

FORMAT = "octospar-vehicle/1"


def cam(directions: np.ndarray, positions: np.ndarray, kappa_m: float) -> np.ndarray:
    """Control allocation matrix V, shape (6, N) (Eq. 2.12).

    Column i is [x_i ; p_i x x_i + kappa x_i], x_i rotor i's unit thrust direction and p_i its
    position in the body frame; every rotor has the same sign of the drag-torque term (App. G.3).

    Parameters
    ----------
    directions
        Unit thrust directions X in the body frame, shape (3, N) [-].
    positions
        Rotor positions P in the body frame, shape (3, N) [m] (or normalised [-]).
    kappa_m
        Thrust-to-drag coefficient kappa = K_tau/K_F [m].

    Returns
    -------
    numpy.ndarray
        Rows: body force x, y, z per unit rotor force [-]; body torque roll, pitch, yaw
        per unit rotor force [m].
    """
    X = np.asarray(directions, dtype=float)
    P = np.asarray(positions, dtype=float)
    torque = np.cross(P, X, axis=0) + kappa_m * X
    return np.vstack([X, torque])


def least_norm(P: np.ndarray, V: np.ndarray, wrench: np.ndarray) -> np.ndarray:
    """pinv(V) w with one step of iterative refinement, P = pinv(V) [N].

    The refinement takes the wrench residual from ~1e-15 to ~1e-17, so a trimmed hover stays
    put to 1e-9 m over 10 s instead of drifting on rounding error.
    """
    w = np.asarray(wrench, dtype=float)
    f = P @ w
    return f + P @ (w - V @ f)


@dataclass(frozen=True, eq=False)
class VehicleModel:
    """A flyable vehicle: geometry, CAM and rotor limits.

    Attributes
    ----------
    directions : numpy.ndarray
        Unit thrust directions X (3, N) in the body frame [-].
    positions_m : numpy.ndarray
        Rotor positions (3, N) in the body frame [m].
    cam : numpy.ndarray
        Real CAM (6, N): body force [N] and torque [N m] per N of rotor force.
    K_F_N : float
        Force bound of every rotor, |f_i| <= K_F [N].
    kappa_m : float
        K_tau / K_F [m] used for the CAM's drag torques.
    name : str
        Where the vehicle came from (free text).
    """

    directions: np.ndarray
    positions_m: np.ndarray
    cam: np.ndarray
    K_F_N: float
    kappa_m: float
    name: str = "vehicle"

    def __post_init__(self) -> None:
        n = self.directions.shape[1] if self.directions.ndim == 2 else -1
        if self.directions.shape != (3, n) or self.positions_m.shape != (3, n) or self.cam.shape != (6, n):
            raise InputError(f"vehicle {self.name}: directions (3, N), positions (3, N) and cam (6, N) must agree")
        if not all(np.isfinite(a).all() for a in (self.directions, self.positions_m, self.cam)):
            raise InputError(f"vehicle {self.name}: entries must be finite numbers")
        if np.linalg.matrix_rank(self.cam) < 6:
            raise InputError(f"vehicle {self.name}: cam has rank {np.linalg.matrix_rank(self.cam)} < 6")
        if not (self.K_F_N > 0 and np.isfinite(self.K_F_N)):
            raise InputError(f"vehicle {self.name}: K_F_N must be > 0 (got {self.K_F_N!r})")

    @property
    def n_rotors(self) -> int:
        """Number of rotors N [-]."""
        return int(self.cam.shape[1])

    @classmethod
    def from_geometry(cls, directions, positions_m, K_F_N: float, kappa_m: float, name: str = "vehicle"):
        """Build the vehicle (and its CAM) from thrust directions and rotor positions [m]."""
        X, P = np.asarray(directions, dtype=float), np.asarray(positions_m, dtype=float)
        return cls(X, P, cam(X, P, kappa_m), float(K_F_N), float(kappa_m), name)

    def without_rotor(self, index: int) -> VehicleModel:
        """The vehicle with rotor ``index`` (0-based) giving nothing: its CAM column zero, indices kept.

        Raises
        ------
        InputError
            When the others alone cannot give every wrench (the CAM loses rank 6).
        """
        cam = self.cam.copy()
        cam[:, index] = 0.0
        return VehicleModel(self.directions, self.positions_m, cam, self.K_F_N, self.kappa_m,
                            f"{self.name} without rotor {index + 1}")  # fmt: skip

    def pinv(self) -> np.ndarray:
        """Moore-Penrose pseudo-inverse of the CAM (N, 6)."""
        return np.linalg.pinv(self.cam)

    def allocate(self, wrench_body: np.ndarray) -> np.ndarray:
        """Least-norm rotor forces for a body wrench [N, N m], unsaturated (§4.4) [N]."""
        return least_norm(self.pinv(), self.cam, wrench_body)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (lists of numbers)."""
        return {
            "format": FORMAT,
            "name": self.name,
            "n_rotors": self.n_rotors,
            "K_F_N": self.K_F_N,
            "kappa_m": self.kappa_m,
            "directions": self.directions.tolist(),
            "positions_m": self.positions_m.tolist(),
            "cam": self.cam.tolist(),
        }

    def save(self, path: str | Path) -> Path:
        """Write the vehicle as JSON; returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), indent=2), encoding="utf-8")
        return path

    @classmethod
    def from_dict(cls, data: Any, source: str = "vehicle") -> VehicleModel:
        """Validate a mapping written by :meth:`to_dict`.

        Raises
        ------
        InputError
            One line naming the missing or malformed field.
        """
        if not isinstance(data, dict):
            raise InputError(f"{source}: expected a JSON object, got {type(data).__name__}")
        if data.get("format") != FORMAT:
            raise InputError(f"{source}: format: expected {FORMAT!r} (got {data.get('format')!r})")
        fields = {}
        for key in ("directions", "positions_m", "cam", "K_F_N", "kappa_m"):
            if key not in data:
                raise InputError(f"{source}: {key}: missing")
            try:
                fields[key] = np.asarray(data[key], dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"{source}: {key}: must be numbers (or a matrix of numbers)") from None
        rows = {"directions": 3, "positions_m": 3, "cam": 6}
        for key, n in rows.items():
            a = fields[key]
            if a.ndim != 2 or a.shape[0] != n:
                raise InputError(f"{source}: {key}: must be a {n} x N matrix (got shape {a.shape})")
        n = fields["cam"].shape[1]
        if "n_rotors" in data and data["n_rotors"] != n:
            raise InputError(f"{source}: n_rotors: {data['n_rotors']!r} does not match the cam's {n} columns")
        try:
            return cls(fields["directions"], fields["positions_m"], fields["cam"], float(fields["K_F_N"]),
                       float(fields["kappa_m"]), str(data.get("name", source)))  # fmt: skip
        except InputError as exc:
            raise InputError(f"{source}: {str(exc).split(': ', 1)[-1]}") from None

    @classmethod
    def load(cls, path: str | Path) -> VehicleModel:
        """Read a vehicle JSON file.

        Raises
        ------
        InputError
            File missing, not JSON (with its line) or malformed.
        """
        text = read_input(path, "vehicle file")
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError(f"{path}: line {exc.lineno}: not valid JSON ({exc.msg})") from None
        return cls.from_dict(data, str(path))

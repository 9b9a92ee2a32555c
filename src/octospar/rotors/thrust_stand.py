"""Read static thrust-stand logs (RCbenchmark / Tyto Robotics CSV) into SI units.

Columns are found by name and unit, so the logs' many other columns, their order and the
trailing empty column they end with do not matter:

* thrust: ``Thrust (N)``, ``Thrust (kgf)``, ``Thrust (gf)``, ``Thrust (lbf)`` or ``Thrust (ozf)``
  (N is preferred when several are present; kgf and gf use g0 = 9.80665 m/s^2);
* torque: ``Torque (N·m)`` (also written ``N.m``, ``Nm`` or ``N m``); its sign is the spin
  direction on the stand, so its magnitude is kept;
* speed: ``Motor Electrical Speed (RPM)``, falling back, row by row, to
  ``Motor Optical Speed (RPM)`` where the electrical reading is 0 or missing;
* optional ``Motor Efficiency (%)``.

Rows are sorted by speed. Any problem raises :class:`~octospar.errors.InputError` with the
file, line and column.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from octospar.errors import InputError

G0 = 9.80665  # standard gravity, for kgf/gf [m/s^2]
_THRUST_UNITS = {"n": 1.0, "kgf": G0, "gf": G0 / 1000, "lbf": 4.4482216152605, "ozf": 0.27801385095378}
_TORQUE_UNITS = {"n·m", "n.m", "nm", "n m", "n*m", "n⋅m"}
_HEADER = re.compile(r"^\s*(?P<name>.*?)\s*\((?P<unit>[^()]*)\)\s*$")
_ELECTRICAL = "motor electrical speed"
_OPTICAL = "motor optical speed"


@dataclass(frozen=True)
class ThrustStandData:
    """Static thrust-stand measurements of one motor/propeller/ESC set, sorted by speed.

    Attributes
    ----------
    name : str
        Label of the set.
    rpm : numpy.ndarray
        Rotor speed [rev/min].
    thrust_N : numpy.ndarray
        Thrust [N].
    torque_Nm : numpy.ndarray
        Magnitude of the reaction torque [N m].
    motor_efficiency_pct : numpy.ndarray or None
        Motor efficiency per row [%], if the log has it.
    source : str
        Where the data came from.
    """

    name: str
    rpm: np.ndarray
    thrust_N: np.ndarray
    torque_Nm: np.ndarray
    motor_efficiency_pct: np.ndarray | None
    source: str

    def power_W(self, forces_N) -> np.ndarray:
        """Mechanical power Q omega (omega = 2 pi RPM / 60) of a rotor at each force, linear in thrust
        between the log's rows and held beyond the last [W]; a force's magnitude counts (a reversed
        rotor spins the other way)."""
        power = self.torque_Nm * self.rpm * 2 * np.pi / 60
        order = np.argsort(self.thrust_N)
        return np.interp(np.abs(np.asarray(forces_N, dtype=float)), self.thrust_N[order], power[order])


def _columns(header: list[str]) -> dict[tuple[str, str], int]:
    found: dict[tuple[str, str], int] = {}
    for i, cell in enumerate(header):
        m = _HEADER.match(cell.replace("\ufeff", ""))
        if m:
            found.setdefault((m["name"].strip().lower(), m["unit"].strip().lower()), i)
    return found


def _number(cell: str, where: str) -> float:
    text = cell.strip()
    if text == "":
        return math.nan
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{where}: not a number ({text!r})") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: not a finite number ({text!r})")
    return value


def read_thrust_stand_csv(path: str | Path, name: str | None = None) -> ThrustStandData:
    """Read one thrust-stand CSV log.

    Parameters
    ----------
    path
        The CSV file.
    name
        Label; defaults to the file name without extension.

    Raises
    ------
    InputError
        Missing file or column, a non-numeric or empty required cell, a negative speed, or
        fewer than two rows with a non-zero speed.
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read thrust-stand log ({exc})") from None
    if not rows:
        raise InputError(f"{path}: empty file")
    cols = _columns(rows[0])
    thrust = next(((cols[("thrust", u)], f) for u, f in _THRUST_UNITS.items() if ("thrust", u) in cols), None)
    torque = next((cols[k] for k in cols if k[0] == "torque" and k[1] in _TORQUE_UNITS), None)
    electrical = cols.get((_ELECTRICAL, "rpm"))
    optical = cols.get((_OPTICAL, "rpm"))
    missing = []
    if thrust is None:
        missing.append("'Thrust (N)' / 'Thrust (kgf)' / 'Thrust (gf)'")
    if torque is None:
        missing.append("'Torque (N·m)'")
    if electrical is None and optical is None:
        missing.append("'Motor Electrical Speed (RPM)' / 'Motor Optical Speed (RPM)'")
    if missing:
        raise InputError(f"{path}: missing column {' and '.join(missing)}")
    assert thrust is not None  # else reported missing above
    efficiency = cols.get(("motor efficiency", "%"))
    header = rows[0]

    rpm, force, tau, eff = [], [], [], []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue

        def cell(i: int | None, required: bool = True, row=row, lineno=lineno) -> float:
            if i is None:
                return math.nan
            where = f"{path}: line {lineno}, column {header[i].strip()!r}"
            value = _number(row[i] if i < len(row) else "", where)
            if required and math.isnan(value):
                raise InputError(f"{where}: empty cell")
            return value

        speed = cell(electrical, required=optical is None)
        if (math.isnan(speed) or speed == 0) and optical is not None:
            backup = cell(optical, required=False)
            speed = 0.0 if math.isnan(backup) else backup
        if speed < 0:
            speed_col = electrical if electrical is not None else optical
            assert speed_col is not None  # else reported missing above
            col = header[speed_col].strip()
            raise InputError(f"{path}: line {lineno}, column {col!r}: negative speed ({speed:g} RPM)")
        rpm.append(speed)
        force.append(cell(thrust[0]) * thrust[1])
        tau.append(abs(cell(torque)))
        eff.append(cell(efficiency, required=False))

    rpm_a = np.array(rpm)
    if np.count_nonzero(rpm_a > 0) < 2:
        raise InputError(f"{path}: need at least two rows with a non-zero speed, found {np.count_nonzero(rpm_a > 0)}")
    order = np.argsort(rpm_a, kind="stable")
    eff_a = np.array(eff)[order]
    return ThrustStandData(
        name=name or path.stem,
        rpm=rpm_a[order],
        thrust_N=np.array(force)[order],
        torque_Nm=np.array(tau)[order],
        motor_efficiency_pct=None if np.all(np.isnan(eff_a)) else eff_a,
        source=str(path),
    )

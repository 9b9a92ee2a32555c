"""Reading a flight folder back (``fly --out`` and the mission's ``flights/*``), with one-line errors.

A flight folder holds ``flight.json`` (scenario, seed, format), ``config.yaml``, ``vehicle.json``,
``timeseries.npz`` and ``events.json``. Anything missing, truncated or written by an older
octospar is an :class:`~octospar.errors.InputError` naming the file, never a traceback.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from octospar.errors import InputError
from octospar.model import STATE_NAMES
from octospar.model.vehicle import VehicleModel
from octospar.params import Config
from octospar.studies.flights import read_flight_folder, scenario_config

#: the files a replay reads
FLIGHT_FILES = ("flight.json", "config.yaml", "vehicle.json", "timeseries.npz", "events.json")
#: the series it needs from timeseries.npz (``ref_p`` came with the closed loop's recorder)
SERIES = ("t", *STATE_NAMES, "ref_p")


@dataclass
class FlightRecord:
    """A saved flight: its time series, events, spec, and the config and vehicle it flew.

    Attributes
    ----------
    t : numpy.ndarray
        Time [s], (n,).
    p, q : numpy.ndarray
        True position (n, 3) [m] and attitude quaternion (n, 4) [-].
    forces : numpy.ndarray
        Actual rotor forces (n, N) [N].
    ref_p : numpy.ndarray
        Reference position (n, 3) [m].
    events : list of dict
        The flight's events (``type``, ``time_s`` and the event's own keys).
    spec : dict
        Scenario, disturbance, geometry, seed, duration.
    metrics : dict
        ``metrics.json`` when present, else empty.
    config : Config
        The config as flown: the saved one with the scenario's blade and disturbance.
    """

    folder: Path
    t: np.ndarray
    p: np.ndarray
    q: np.ndarray
    forces: np.ndarray
    ref_p: np.ndarray
    events: list[dict[str, Any]]
    spec: dict[str, Any]
    metrics: dict[str, Any]
    config: Config
    vehicle: VehicleModel


def read_json(path: Path) -> dict[str, Any]:
    """A JSON object from a file of a folder; unreadable or not an object is an :class:`InputError` naming it."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: not readable JSON ({exc})") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a JSON object")
    return data


def _series(path: Path, n_rotors: int) -> dict[str, np.ndarray]:
    names = [*SERIES, *(f"f{i + 1}" for i in range(n_rotors))]
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [k for k in names if k not in data.files]
            if missing:
                raise InputError(f"{path}: written by an older octospar (no {', '.join(missing[:3])}); "
                                 "fly it again with `octospar refly`")  # fmt: skip
            out = {k: np.asarray(data[k], dtype=float) for k in names}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise InputError(f"{path}: truncated or not an npz file ({type(exc).__name__}: {exc})") from None
    n = len(out["t"])
    bad = [k for k, v in out.items() if len(v) != n]
    if n < 2 or bad:
        raise InputError(f"{path}: malformed time series ({'unequal lengths: ' + bad[0] if bad else 'too short'})")
    return out


def load_flight(folder: Path) -> FlightRecord:
    """Read a flight folder.

    Raises
    ------
    InputError
        A file is missing, truncated, malformed or from an older version.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"{folder}: no such folder")
    missing = [name for name in FLIGHT_FILES if not (folder / name).is_file()]
    if missing:
        hint = " (a mission folder: give one of its flights/*)" if (folder / "flights").is_dir() else ""
        raise InputError(f"{folder}: not a flight folder ({missing[0]} missing){hint}")
    saved, vehicle, scenario, args = read_flight_folder(folder)
    config = scenario_config(saved, scenario, disturbance=args["disturbance"], geometry=args["geometry"])
    events = read_json(folder / "events.json").get("events", [])
    metrics = read_json(folder / "metrics.json") if (folder / "metrics.json").is_file() else {}
    s = _series(folder / "timeseries.npz", vehicle.cam.shape[1])
    idx = {n: i for i, n in enumerate(STATE_NAMES)}
    col = lambda *names: np.column_stack([s[n] for n in names])  # noqa: E731
    return FlightRecord(
        folder=folder,
        t=s["t"],
        p=col("x", "y", "z"),
        q=col(*STATE_NAMES[idx["q0"] : idx["q3"] + 1]),
        forces=col(*(f"f{i + 1}" for i in range(vehicle.cam.shape[1]))),
        ref_p=s["ref_p"].reshape(-1, 3),
        events=[e for e in events if isinstance(e, dict)],
        spec={"scenario": scenario, **args},
        metrics=metrics,
        config=config,
        vehicle=vehicle,
    )

"""The design space: a point (size, rotor directions, rotor) to a candidate's config and vehicle.

Parameters of a point (``Point``):

* ``D_max_m``, the vehicle's largest diameter [m]. It sets ``blade.vehicle_radius_m = D_max / 2`` and
  ``sizing.D_max_m``, and the rod length by Eq. 2.27's slope (dL_rod/dD_max = 1/2) anchored at the flown
  vehicle: ``L_rod = L_rod,base + (D_max - D_max,base) / 2`` (0.113 m at 0.5 m for the thesis). Eq. 2.27
  itself would give 0.1245 m at 0.5 m (E6); anchoring keeps the thesis point the vehicle that was flown,
  and every other size differs from it only by what Eq. 2.27 says a size changes.
* ``c_top``, ``c_bottom``, ``b_frac``: the rotor directions as the coefficients of the thesis's own
  search (Table 2.2, :func:`octospar.design.cam.pair_directions`), made continuous and shared by the
  pairs the vehicle's symmetry makes alike. A pair's first rotor points along (a, s_b b, s_c c) with
  the pair's signs (s_c, s_b) of ``design.pair_signs``, c = ``c_top`` for the pairs above the centre
  of mass (position z > 0) and ``c_bottom`` for those below, b = ``b_frac`` sqrt(1 - c^2) and
  a = sqrt(1 - b^2 - c^2); the second rotor mirrors a. The thesis's design is c = 1/4, b_frac = 1/2
  on its 5-level grid for every pair, so the family holds it; c trades the vertical authority (hover
  efficiency) against the lateral, b the y-axis authority against the x-axis, and the top/bottom split
  lets the rotors that share the weight differ from those that push down (the rotor-out margin).
  ``space.directions: pairs`` frees the family to a (c, b_frac) per pair (``c_1``..``c_4``, ``b_1``..
  ``b_4``; the second rotor still mirrors a), ``rotors`` to one per rotor (``c_1``..``c_8``,
  ``b_1``..``b_8``, each with the signs the family gives it): every direction of the rotor's octant.
* ``rotor``: a set of the shipped catalogue (App. B.3), or one's own thrust-stand log (a ``.csv`` path,
  :mod:`octospar.rotors.thrust_stand`). The base's HQ Prop 5045 keeps the config's ``rotor`` section;
  another takes K_F and K_tau fitted to its log (Eq. 3.1-3.2), the dynamics kept.

Mass and inertia follow the sizing model: Table 2.5's ``Frame`` line (the only line that scales with
the frame; it has no rods or arms of its own) scales with L_rod, the rest is fixed, so
``m = m_base + m_frame (L_rod / L_rod,base - 1) + N (m_rotor - m_rotor,base)``, with one motor and
propeller's mass per set from the spec's ``space.rotor_mass_kg``. App. B.3 gives no masses, so by
default every set weighs what the base's does. The inertia is the cube of Eq. 3.40 (side 2 L_rod /
sqrt(3), so proportional to m L_rod^2) scaled so that the base point gives the base's flown inertia:
``I = I_base (m / m_base) (L_rod / L_rod,base)^2`` per axis, times the mean square of the arm shares
where the rotors sit inside their arms' ends (``space.arm_frac``: ``Vehicle.arm_scale`` moves each
rotor, its moment arm and its casing toward the centre along its diagonal; an assumption, as if the
rotors carried the inertia).

The pose MPC's input weights are scaled, not retuned: ``R``, ``R_d``, ``R_after_fault`` and
``R_d_after_fault`` times (K_F,base / K_F)^2, so a full-force command costs what it costs the base.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from octospar.codesign.spec import BASE_ROTOR
from octospar.design.cam import directions_from_pairs
from octospar.errors import InputError
from octospar.model.vehicle import VehicleModel
from octospar.params import Config
from octospar.rotors.fit import RotorFit, fit_rotor
from octospar.rotors.thrust_stand import ThrustStandData, read_thrust_stand_csv

#: the thesis's design in the family (Table 2.2's 5-level grid: c = 1/4, b = 1/2 of its span)
THESIS_DIRECTIONS = {"c_top": 0.25, "c_bottom": 0.25, "b_frac": 0.5}
CONTINUOUS = ("D_max_m", "c_top", "c_bottom", "b_frac")


@dataclass(frozen=True)
class Point:
    """One candidate of the space; lengths in m, coefficients [-].

    ``c`` and ``b`` (empty in the family) hold one coefficient per pair (``space.directions: pairs``, 4)
    or per rotor (``rotors``, 8); then ``c_top``, ``c_bottom`` and ``b_frac`` are their means, for the tables.
    ``r`` (empty: every rotor at its arm's end) holds each unit's distance from the centre as a share of
    its arm (``space.arm_frac``).
    """

    D_max_m: float
    c_top: float
    c_bottom: float
    b_frac: float
    rotor: str = BASE_ROTOR
    c: tuple[float, ...] = ()
    b: tuple[float, ...] = ()
    r: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The point as Optuna parameters (and JSON): the family's four numbers, or ``c_k`` and ``b_k``."""
        if not self.c:
            return {"D_max_m": self.D_max_m, "c_top": self.c_top, "c_bottom": self.c_bottom,
                    "b_frac": self.b_frac, "rotor": self.rotor}  # fmt: skip
        free = {f"{n}_{k + 1}": v for n, vs in (("c", self.c), ("b", self.b), ("r", self.r)) for k, v in enumerate(vs)}
        return {"D_max_m": self.D_max_m, **free, "rotor": self.rotor}

    @classmethod
    def from_dict(cls, params: Mapping[str, Any], base: Config) -> Point:
        """The point of :meth:`to_dict`'s parameters (``base`` says which units sit above the centre of mass)."""
        if "c_1" not in params:
            return cls(**{k: params[k] for k in (*CONTINUOUS, "rotor") if k in params})
        n = sum(1 for k in params if k.startswith("c_") and k[2:].isdigit())
        c = tuple(float(params[f"c_{k + 1}"]) for k in range(n))
        b = tuple(float(params[f"b_{k + 1}"]) for k in range(n))
        r = tuple(float(params[f"r_{k + 1}"]) for k in range(n)) if "r_1" in params else ()
        top = above(base, n)
        c_top = [x for x, up in zip(c, top, strict=True) if up] or [math.nan]
        c_bottom = [x for x, up in zip(c, top, strict=True) if not up] or [math.nan]
        return cls(float(params["D_max_m"]), float(np.mean(c_top)), float(np.mean(c_bottom)), float(np.mean(b)),
                   str(params.get("rotor", BASE_ROTOR)), c, b, r)  # fmt: skip


def in_mode(point: Point, mode: str, base: Config, arms: bool = False) -> Point:
    """The same vehicle as a point of another ``space.directions`` mode (a family point per pair or rotor),
    with each unit at its arm's end where the arms are free (``arms``) and the point gives none.

    Raises
    ------
    InputError
        A point with a c and b per unit asked in a mode with fewer parameters.
    """
    n = units(mode, base)
    if point.c and len(point.c) != n:
        raise InputError(f"a point with {len(point.c)} directions cannot be given in space.directions: {mode}", "start")
    if n and not point.c:
        up = above(base, n)
        c = tuple(point.c_top if u else point.c_bottom for u in up)
        point = Point(point.D_max_m, point.c_top, point.c_bottom, point.b_frac, point.rotor, c, (point.b_frac,) * n)
    if arms and not point.r:
        point = dataclasses.replace(point, r=(1.0,) * n)
    return point


def above(base: Config, n: int) -> list[bool]:
    """Whether each of n pairs (n = N / 2) or rotors (n = N) sits above the centre of mass (position z > 0)."""
    z_sign = np.asarray(base.vehicle.sign_pattern[2])
    step = len(z_sign) // n
    return [bool(z_sign[step * k] > 0) for k in range(n)]


def units(mode: str, base: Config) -> int:
    """How many (c, b) a ``space.directions`` mode has: 0 (the family), one per pair, one per rotor."""
    return {"family": 0, "pairs": base.vehicle.n_rotors // 2, "rotors": base.vehicle.n_rotors}[mode]


def point_key(point: dict[str, Any] | None) -> str:
    """One string per design, from a point's dict (:meth:`Point.to_dict`, or a trial's ``point``)."""
    return json.dumps(point, sort_keys=True)


@dataclass(frozen=True)
class Candidate:
    """A point made concrete: its config (flown as is) and its vehicle."""

    point: Point
    config: Config
    vehicle: VehicleModel


def thesis_point(base: Config, mode: str = "family", arms: bool = False) -> Point:
    """The base config's own design as a point: its D_max, the thesis's directions and the HQ 5045, every
    rotor at its arm's end (in ``mode``; ``arms``: with the arms as parameters)."""
    d = THESIS_DIRECTIONS
    return in_mode(Point(base.sizing.D_max_m, d["c_top"], d["c_bottom"], d["b_frac"], BASE_ROTOR), mode, base, arms)


@lru_cache(maxsize=1)
def catalogue() -> dict[str, tuple[ThrustStandData, RotorFit]]:
    """The shipped thrust-stand sets (App. B.3) by name: their data and fit (K_F, K_tau)."""
    from octospar.rotors.selection import shipped_candidates

    return {c.name: (c.data, fit_rotor(c.data, 1.0)) for c in shipped_candidates(1.0)}


@lru_cache(maxsize=32)
def _own_log(path: str, mtime_ns: int) -> tuple[ThrustStandData, RotorFit]:
    data = read_thrust_stand_csv(path)
    return data, fit_rotor(data, 1.0)


def rotor_set(name: str) -> tuple[ThrustStandData, RotorFit]:
    """A rotor of the space: a shipped set by name, or one's own thrust-stand log (a ``.csv`` path).

    Returns
    -------
    tuple
        Its :class:`~octospar.rotors.thrust_stand.ThrustStandData` and :class:`~octospar.rotors.fit.RotorFit`
        (K_F [N], K_tau [N m]).

    Raises
    ------
    InputError
        An unknown name, or a log that cannot be read (naming its line or column).
    """
    if name.lower().endswith(".csv"):
        try:
            stamp = Path(name).stat().st_mtime_ns  # an edited log is read again
        except OSError as exc:
            raise InputError(f"{name}: cannot read thrust-stand log ({exc.strerror})", "space.rotors") from None
        return _own_log(name, stamp)
    sets = catalogue()
    if name not in sets:
        raise InputError(f"unknown rotor {name!r}; choose among: {', '.join(sets)}, or a thrust-stand log (.csv)",
                         "space.rotors")  # fmt: skip
    return sets[name]


def directions(point: Point, base: Config) -> np.ndarray:
    """Thrust directions X (3, N) of a point [-] (the family of the module docstring, or per pair or rotor).

    A unit's c is its vertical coefficient, b = b_frac sqrt(1 - c^2) and a = sqrt(1 - b^2 - c^2), with the
    signs the family gives that rotor; per pair, the second rotor mirrors a as in the family.
    """
    n_rot = base.vehicle.n_rotors
    if point.c and len(point.c) == n_rot:  # each rotor its own (a, b, c), with the family's signs
        c = np.asarray(point.c)
        b = np.asarray(point.b) * np.sqrt(1.0 - c**2)
        a = np.sqrt(np.maximum(1.0 - b**2 - c**2, 0.0))
        signs = np.sign(_pair_directions(np.full(n_rot // 2, 0.5), np.full(n_rot // 2, 0.5), base))
        return signs * np.vstack([a, b, c])
    pairs = point if point.c else in_mode(point, "pairs", base)  # the family: each pair's c and b from it
    return _pair_directions(np.asarray(pairs.c), np.asarray(pairs.b), base)


def _pair_directions(cs: np.ndarray, b_fracs: np.ndarray, base: Config) -> np.ndarray:
    """X (3, N) from each pair's c and b_frac, with the pairs' signs (``design.pair_signs``)."""
    firsts = []
    for (c_sign, b_sign), c, bf in zip(base.design.pair_signs, cs, b_fracs, strict=True):
        b = bf * np.sqrt(1.0 - c**2)
        a = np.sqrt(max(1.0 - b**2 - c**2, 0.0))
        firsts.append((a, b_sign * b, c_sign * c))
    return directions_from_pairs(np.array(firsts))


def arm_scale(point: Point, base: Config) -> tuple[float, ...]:
    """Each rotor's share of its arm (``Vehicle.arm_scale``): a pair's ``r`` for both its rotors, or a
    rotor's own; empty when the point has none or all are 1 [-]."""
    if not point.r or all(x == 1.0 for x in point.r):
        return ()
    n = base.vehicle.n_rotors
    return tuple(float(x) for x in np.repeat(point.r, n // len(point.r)))


def rod_length(D_max_m: float, base: Config) -> float:
    """L_rod of a size: Eq. 2.27's slope anchored at the base's flown rod (E6) [m]."""
    return base.vehicle.rod_length_m + (D_max_m - base.sizing.D_max_m) / 2


def frame_mass(base: Config) -> float:
    """The mass budget's ``Frame`` line (Table 2.5) [kg]; 0 if the budget has none."""
    return sum(c.units * c.unit_mass_kg for c in base.sizing.components if c.name.lower() == "frame")


def candidate(point: Point, base: Config, rotor_mass_kg: Mapping[str, float] | None = None) -> Candidate:
    """The config and vehicle of a point.

    Parameters
    ----------
    point
        The design.
    base
        The config every candidate starts from.
    rotor_mass_kg
        One motor and propeller's mass by rotor set [kg]; a set not given weighs what the base's does.

    Raises
    ------
    InputError
        A rod length <= 0, an unknown rotor, or directions whose CAM has rank < 6 (from
        :class:`~octospar.model.vehicle.VehicleModel`).
    """
    L0, L = base.vehicle.rod_length_m, rod_length(point.D_max_m, base)
    if L <= 0:
        raise InputError(f"D_max_m = {point.D_max_m:g} m leaves no rod (L_rod = {L:.3g} m)", "D_max_m")
    masses = dict(rotor_mass_kg or {})
    m0 = masses.get(BASE_ROTOR, 0.0)
    heavier = masses.get(point.rotor, m0) - m0
    mass = base.vehicle.mass_kg + frame_mass(base) * (L / L0 - 1) + base.vehicle.n_rotors * heavier
    arm = arm_scale(point, base)
    scale = (mass / base.vehicle.mass_kg) * (L / L0) ** 2 * (float(np.mean(np.square(arm))) if arm else 1.0)
    Ixx, Iyy, Izz = (float(i * scale) for i in base.vehicle.inertia_kg_m2)
    inertia = (Ixx, Iyy, Izz)
    rotor = base.rotor
    if point.rotor != BASE_ROTOR:
        fit = rotor_set(point.rotor)[1]
        rotor = dataclasses.replace(base.rotor, K_F_N=fit.K_F_N, K_tau_Nm=fit.K_tau_Nm)
    k = (base.rotor.K_F_N / rotor.K_F_N) ** 2
    mpc = base.pose_mpc
    pose_mpc = dataclasses.replace(mpc, R=mpc.R * k, R_d=mpc.R_d * k, R_after_fault=mpc.R_after_fault * k,
                                   R_d_after_fault=mpc.R_d_after_fault * k)  # fmt: skip
    cfg = dataclasses.replace(
        base,
        vehicle=dataclasses.replace(base.vehicle, mass_kg=mass, rod_length_m=L, inertia_kg_m2=inertia, arm_scale=arm),
        rotor=rotor,
        sizing=dataclasses.replace(base.sizing, D_max_m=point.D_max_m),
        blade=dataclasses.replace(base.blade, vehicle_radius_m=point.D_max_m / 2),
        pose_mpc=pose_mpc,
    )
    mean = " (means)" if point.c else ""
    if arm:
        mean += f", arms {min(arm):.2f}-{max(arm):.2f}"
    name = (f"codesign D_max {point.D_max_m:.4g} m, c {point.c_top:.3g}/{point.c_bottom:.3g}, "
            f"b {point.b_frac:.3g}{mean}, {point.rotor}")  # fmt: skip
    vehicle = VehicleModel.from_geometry(directions(point, base), cfg.vehicle.positions(), rotor.K_F_N,
                                         rotor.kappa_m, name=name)  # fmt: skip
    return Candidate(point, cfg, vehicle)

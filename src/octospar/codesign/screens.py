"""Cheap screens of a candidate, before any flight: each failure with the reason, and the screen values.

In order: the CAM's rank and condition number (Eq. 2.14, on the normalised CAM as the design search
judges it), hover within the rotors' force without a rotor in the sign-keeping band (no hover without
reversal), the casings (discs of D_casing = D_rotor + 2 L_slack about each rotor, normal to its thrust)
clear of each other and of the central case (a cube of side L_cube), placed as the sizing places them (the
casings touching D_max, Fig. 2.11; the flown moment arm is shorter, E6), the vehicle inside the spar at the
start (its D_max sphere, or its level hull's span with ``blade.hull: casings``), and the attainable-set LPs of the constrained allocator. The values reported beside the verdict:
the thesis's sum |V| (Eq. 2.19), cond(V), the least hover force, the smallest casing gap, and the depth
at which the spar narrows to the vehicle (an upper bound of the reach).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from octospar.codesign.space import Candidate, Point, candidate
from octospar.control.allocation import check_hover
from octospar.control.constrained import attainable_bounds
from octospar.design.cam import cam, condition_number
from octospar.environment import use_geometry
from octospar.environment.blade import half_width
from octospar.environment.hull import casings, hull_of, reach_across
from octospar.errors import InputError
from octospar.params import Config

#: samples along a casing's radius and around it (the sampled disc-disc test)
_RINGS, _SPOKES = 12, 72


@dataclass
class Screening:
    """The verdict (``reason`` None: passed) and the screen values."""

    reason: str | None
    values: dict[str, Any] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """Whether every screen passed."""
        return self.reason is None


def disc_points(centre: np.ndarray, normal: np.ndarray, radius: float) -> np.ndarray:
    """Points filling a disc (rings and spokes, the rim included), shape (M, 3) [m]."""
    n = normal / np.linalg.norm(normal)
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    r = radius * np.linspace(0.0, 1.0, _RINGS + 1)[1:, None]
    a = np.linspace(0.0, 2 * np.pi, _SPOKES, endpoint=False)[None, :]
    pts = (r * np.cos(a))[..., None] * u + (r * np.sin(a))[..., None] * w
    return np.vstack([centre[None], centre + pts.reshape(-1, 3)])


def point_disc_distance(points: np.ndarray, centre: np.ndarray, normal: np.ndarray, radius: float) -> np.ndarray:
    """Exact distance of each point (M, 3) to a disc [m]."""
    n = normal / np.linalg.norm(normal)
    d = points - centre
    h = d @ n
    in_plane = d - h[:, None] * n
    rho = np.linalg.norm(in_plane, axis=1)
    return np.hypot(h, np.maximum(rho - radius, 0.0))


def common_chord(c1: np.ndarray, n1: np.ndarray, c2: np.ndarray, n2: np.ndarray, radius: float) -> float:
    """Length of the segment two discs of one radius share (> 0: they cross; exact) [m].

    Coplanar discs count as crossing when their centres are closer than two radii (the chord is then
    that overlap along the line of centres).
    """
    n1, n2 = n1 / np.linalg.norm(n1), n2 / np.linalg.norm(n2)
    d = np.cross(n1, n2)
    s = float(np.linalg.norm(d))
    if s < 1e-12:
        coplanar = abs(float(n1 @ (c2 - c1))) < 1e-12
        return max(0.0, 2 * radius - float(np.linalg.norm(c2 - c1))) if coplanar else 0.0
    d /= s
    p0 = np.linalg.solve(np.array([n1, n2, d]), [n1 @ c1, n2 @ c2, d @ c1])  # a point of both planes
    spans = []
    for c in (c1, c2):  # where the planes' line runs inside each disc
        w = p0 - c
        b, q = float(w @ d), float(w @ w) - radius**2
        if b * b - q < 0:
            return 0.0
        spans.append((-b - np.sqrt(b * b - q), -b + np.sqrt(b * b - q)))
    return max(0.0, min(spans[0][1], spans[1][1]) - max(spans[0][0], spans[1][0]))


def casing_gaps(candidate: Candidate) -> dict[str, Any]:
    """The casings' gaps: between two (``casing_gap_m``, negative: minus their common chord; the rotors,
    1-based, in ``casing_pair``) and to the central case (``casing_body_gap_m``, ``casing_body_rotor``) [m].

    A crossing is exact (:func:`common_chord`); a gap is sampled on one disc and exact to the other,
    so within the sampling's spacing (1/12 of the casing's radius) of the true one.
    """
    s = candidate.config.sizing
    radius = (s.D_rotor_m + 2 * s.L_slack_m) / 2
    X = candidate.vehicle.directions
    # where the sizing puts the rotors (Fig. 2.11: the casings touch D_max), not the flown moment arm (E6)
    P = casings(s.D_max_m / 2, candidate.config.vehicle.positions(normalised=True), s.D_rotor_m, s.L_slack_m,
                s.L_cube_m).centres_m[1:].T  # fmt: skip
    n = P.shape[1]
    discs = [disc_points(P[:, i], X[:, i], radius) for i in range(n)]
    best, pair = np.inf, (0, 0)
    for i in range(n):
        for j in range(i + 1, n):
            chord = common_chord(P[:, i], X[:, i], P[:, j], X[:, j], radius)
            gap = -float(chord) if chord > 0 else float(point_disc_distance(discs[i], P[:, j], X[:, j], radius).min())
            if gap < best:
                best, pair = gap, (i + 1, j + 1)
    half = s.L_cube_m / 2
    body, rotor = np.inf, 0
    for i in range(n):  # distance of the disc's samples to the cube (0 inside)
        gap = float(np.linalg.norm(np.maximum(np.abs(discs[i]) - half, 0.0), axis=1).min())
        if gap < body:
            body, rotor = gap, i + 1
    return {"casing_gap_m": best, "casing_pair": list(pair), "casing_body_gap_m": body, "casing_body_rotor": rotor}


def screen(
    candidate: Candidate, condition_max: float, casing_clearance_m: float = 0.0, geometry: str = "spar"
) -> Screening:
    """Run the screens in order; the first that fails gives the reason (the values so far are kept).

    Parameters
    ----------
    condition_max
        Largest cond(V) of the normalised CAM [-].
    casing_clearance_m
        Least gap between two casings [m]; negative: the common chord two casings may share (to compare
        with the thesis's design, whose casings cross, E6). A casing inside the central case always fails.
    geometry
        The structure the reach is flown in (a built-in or a geometry file): the vehicle must fit it at
        the start, and the depth where it narrows to D_max is reported.
    """
    cfg, v = candidate.config, candidate.vehicle
    V = cam(v.directions, cfg.vehicle.positions(normalised=True), v.kappa_m)
    values: dict[str, Any] = {"sum_abs_V": float(np.abs(V).sum()), "rank": int(np.linalg.matrix_rank(V)),
                              "condition_number": condition_number(V)}  # fmt: skip
    out = Screening(None, values)
    if values["rank"] < 6:
        out.reason = f"the CAM has rank {values['rank']} < 6"
        return out
    if values["condition_number"] >= condition_max:
        out.reason = f"cond(V) = {values['condition_number']:.3g} >= {condition_max:g}"
        return out
    weight = cfg.vehicle.hover_force_N
    try:
        hover = check_hover(v.pinv(), v.K_F_N, weight)
    except InputError as exc:
        out.reason = f"no hover: {exc.detail}"
        return out
    values["hover_forces_N"] = [float(f) for f in hover]
    low = int(np.argmin(np.abs(hover)))
    values["min_hover_force_N"] = float(abs(hover[low]))
    if abs(hover[low]) <= cfg.allocator.min_force_N:
        out.reason = (f"no hover without reversal: rotor {low + 1} needs {hover[low]:.3g} N, inside the sign-keeping "
                      f"band of +-{cfg.allocator.min_force_N:g} N")  # fmt: skip
        return out
    values.update(casing_gaps(candidate))
    gap, pair = values["casing_gap_m"], values["casing_pair"]
    if gap < casing_clearance_m or gap < 0 <= casing_clearance_m:
        what = f"cross along {-gap * 1e3:.1f} mm" if gap < 0 else f"are {gap * 1e3:.1f} mm apart"
        out.reason = f"the casings of rotors {pair[0]} and {pair[1]} {what} (clearance {casing_clearance_m:g} m)"
        return out
    if values["casing_body_gap_m"] <= max(casing_clearance_m, 0.0):
        out.reason = (f"the casing of rotor {values['casing_body_rotor']} meets the central case "
                      f"(gap {values['casing_body_gap_m'] * 1e3:.1f} mm)")  # fmt: skip
        return out
    blade = use_geometry(cfg.blade, geometry)
    hull = hull_of(dataclasses.replace(cfg, blade=blade))
    radius = reach_across(blade, hull)
    depths = np.linspace(0.0, blade.length_m, 2461)
    room = np.asarray(half_width(blade, depths), dtype=float) - radius
    values["start_clearance_m"] = float(room[0])
    if room[0] <= 0:
        out.reason = f"D_max = {cfg.sizing.D_max_m:g} m does not fit the {blade.geometry} at the start"
        return out
    values["spar_depth_limit_m"] = float(depths[np.argmax(room <= 0)]) if (room <= 0).any() else float(depths[-1])
    try:
        attainable_bounds(v, weight, cfg.allocator)
    except InputError as exc:
        out.reason = f"attainable set: {exc.detail}"
    return out


def screen_point(
    point: Point,
    base: Config,
    condition_max: float,
    casing_clearance_m: float = 0.0,
    geometry: str = "spar",
    rotor_mass_kg: Mapping[str, float] | None = None,
) -> tuple[Candidate | None, Screening]:
    """Build a point's candidate (:func:`~octospar.codesign.space.candidate`) and screen it: (candidate or
    None, :class:`Screening`).

    A point whose vehicle cannot be built (no rod, a CAM of rank < 6) fails with that reason.
    """
    try:
        cand = candidate(point, base, rotor_mass_kg)
    except InputError as exc:
        return None, Screening(exc.detail)
    return cand, screen(cand, condition_max, casing_clearance_m, geometry)

"""Planning a mission before it flies: the path around obstacles, the legs, and what cannot be flown.

The path runs along the centre line. Where an obstacle comes nearer to it than the walls do, the
path leaves the centre line for the one offset (x, z) in the cross-section that keeps the largest
clearance from walls and obstacles over the obstacle's depths and the ramps on either side
(a grid search, 41 x 41 points), and comes back to it after; each ramp is a minimum-jerk blend in
depth, long enough that at the peak speed it asks at most half the acceleration limit across the
section (the offset is chosen again over the ramps that it needs). Obstacles whose ramps overlap share one offset. Every problem is an :class:`InputError`
naming the field: a station beyond the geometry's end, a station where the vehicle does not fit with
the clearance margin, or obstacles that leave no path with it ("no path exists").
"""

from __future__ import annotations

import dataclasses

import numpy as np

from octospar.environment import geometry_of
from octospar.environment import obstacles as obs
from octospar.environment.blade import vehicle_radius
from octospar.environment.geometry import Sections, Tube
from octospar.environment.hull import Hull, reach_across
from octospar.errors import InputError
from octospar.inspection.spec import MissionSpec
from octospar.inspection.trajectory import PEAK_ACCELERATION, Leg, MissionTrajectory, min_jerk, move_time
from octospar.params import Blade

#: depth step of the planned path's checks [m]
STEP_M = 0.02
_GRID = 41


def clearance(blade: Blade, ex, y, ez, hull: Hull | None = None) -> np.ndarray:
    """Distance from the hull at offset (ex, ez) from the centre line and depth y to the nearest wall or
    obstacle [m] (the geometry standing still; ``hull`` level, None: the sphere of ``vehicle_radius_m``)."""
    g = geometry_of(blade)
    ex, y, ez = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (ex, y, ez)))
    spheres = [(ex, y, ez, vehicle_radius(blade))] if hull is None else hull.points(ex, y, ez, (1.0, 0.0, 0.0, 0.0))
    gaps = []
    for x_, y_, z_, r in spheres:
        gaps += list(g.gaps(x_, z_, y_, r).values()) + list(obs.gaps(blade.obstacles, x_, y_, z_, r).values())
    return np.min(np.stack(gaps), axis=0)


def geometry_end(blade: Blade) -> float:
    """The deepest depth the geometry describes [m] (the thesis's tube: where it closes)."""
    g = geometry_of(blade)
    if isinstance(g, Tube):
        return g.offset_m / g.slope if g.slope > 0 else np.inf
    assert isinstance(g, Sections)
    return float(g.depth_m[-1])


def _detour(blade: Blade, lo: float, hi: float, core: tuple[float, float], margin: float, names: str,
            hull: Hull | None = None) -> np.ndarray:  # fmt: skip
    """The offset (x, z) [m] with the largest clearance over depths lo..hi (ties: the larger over the
    obstacles' own depths ``core``)."""
    hx, hz = geometry_of(blade).half_sizes(lo)
    hx = hz if hx is None else hx
    ex, ez = np.meshgrid(np.linspace(-hx, hx, _GRID), np.linspace(-hz, hz, _GRID), indexing="ij")
    worst, inner = np.full(ex.shape, np.inf), np.full(ex.shape, np.inf)
    for y in np.arange(lo, hi + STEP_M / 2, STEP_M):
        c = clearance(blade, ex, y, ez, hull)
        worst = np.minimum(worst, c)
        if core[0] <= y <= core[1]:
            inner = np.minimum(inner, c)
    k = np.unravel_index(int(np.argmax(np.round(worst, 3) + 1e-4 * np.tanh(inner))), worst.shape)
    if worst[k] < margin:
        raise InputError(f"no path exists past {names} at {lo:.2f}-{hi:.2f} m with clearance_m {margin:g} m "
                         f"(the best offset keeps {worst[k]:+.3f} m)", "obstacles")  # fmt: skip
    return np.array([ex[k], ez[k]])


def plan_offsets(blade: Blade, spec: MissionSpec, deepest_m: float,
                 hull: Hull | None = None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The path's offset from the centre line (n, 2) [m] at depths 0..``deepest_m`` (n,) [m] (``hull``: as
    :func:`clearance` takes it)."""
    ys = np.arange(0.0, deepest_m + STEP_M, STEP_M)
    offsets = np.zeros((len(ys), 2))
    r, margin = reach_across(blade, hull), spec.clearance_m
    hx, hz = geometry_of(blade).half_sizes(0.0)

    def ramp_for(offset: float) -> float:  # a blend over it asks at most half the acceleration limit
        return max(
            0.5, spec.limits.speed_m_s * float(np.sqrt(2 * PEAK_ACCELERATION * offset / spec.limits.acceleration_m_s2))
        )

    ramp = ramp_for(max(hz if hx is None else max(hx, hz), 0.0))  # no detour is wider than the section
    spans: list[tuple[float, float, list[str]]] = []
    for ob in blade.obstacles:
        lo, hi = obs.bounding_depths(ob)
        lo, hi = lo - r - margin, hi + r + margin
        near = np.arange(max(lo, 0.0), min(hi, deepest_m) + STEP_M / 2, STEP_M)
        if near.size == 0:
            continue
        zero = np.zeros_like(near)
        wall = np.min(np.stack(list(geometry_of(blade).gaps(zero, zero, near, r).values())), axis=0)
        if np.all(obs.distance(ob, zero, near, zero) - r >= wall):
            continue  # the walls are nearer than it everywhere along the centre line
        spans.append((lo, hi, [ob.label]))
    merged: list[tuple[float, float, list[str]]] = []
    for lo, hi, labels in sorted(spans, key=lambda span: span[0]):
        if merged and lo - ramp < merged[-1][1] + ramp:  # their ramps overlap: one detour
            merged[-1] = (merged[-1][0], max(merged[-1][1], hi), merged[-1][2] + labels)
        else:
            merged.append((lo, hi, labels))
    for lo, hi, labels in merged:
        names = ", ".join(dict.fromkeys(labels))
        o = _detour(blade, max(lo - ramp, 0.0), min(hi + ramp, deepest_m), (lo, hi), margin, names, hull)
        length = ramp_for(float(np.linalg.norm(o)))  # as long as this offset needs, and again for it
        start, end = max(lo - length, 0.0), hi + length
        o = _detour(blade, start, min(end, deepest_m), (lo, hi), margin, names, hull)
        up = (ys - start) / max(lo - start, STEP_M)
        down = (end - ys) / length
        offsets += min_jerk(np.minimum(up, down))[:, None] * o
    return ys, offsets


def plan_legs(spec: MissionSpec) -> tuple[Leg, ...]:
    """The mission's legs: the hover before, a move and a hold per station, the way back, the hover home."""
    lim = spec.limits
    legs: list[Leg] = []
    t, s = 0.0, 0.0

    def add(kind, name, duration, s1, look=None, station=None):
        nonlocal t, s
        legs.append(Leg(kind, name, t, t + duration, s, s1, look, station))
        t, s = t + duration, s1

    add("hover", "start", spec.start_s, 0.0)
    order = list(range(len(spec.stations)))
    back = order[-2::-1] if spec.way_back == "revisit" else []
    for i, inward in [(i, True) for i in order] + [(i, False) for i in back]:
        st = spec.stations[i]
        add("move", f"{'in' if inward else 'out'} to station {i + 1} ({st.depth_m:g} m)",
            move_time(st.depth_m - s, lim.speed_m_s, lim.acceleration_m_s2), st.depth_m)  # fmt: skip
        if st.hold_s > 0:
            add("hold", f"hold at station {i + 1}", st.hold_s, st.depth_m, _look(spec, st.look), i)
    add("move", "out to the start", move_time(s, lim.speed_m_s, lim.acceleration_m_s2), 0.0)
    add("hover", "home", spec.hover_s, 0.0)
    return tuple(legs)


def _look(spec: MissionSpec, look) -> tuple[tuple[float, float, float], float] | None:
    """The smallest rotation (unit axis, angle [rad]) taking the camera's direction to ``look``."""
    if look is None:
        return None
    a = np.asarray(spec.camera.direction, float)
    b = np.asarray(look, float)
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    axis = np.cross(a, b)
    angle = float(np.arctan2(np.linalg.norm(axis), a @ b))
    if angle < 1e-9:
        return None
    if np.linalg.norm(axis) < 1e-9:  # opposite: turn about the vertical (or, looking along it, about x)
        axis = np.array([0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    axis = axis / np.linalg.norm(axis)
    return (float(axis[0]), float(axis[1]), float(axis[2])), angle


def plan(blade: Blade, spec: MissionSpec, hull: Hull | None = None) -> MissionTrajectory:
    """The mission's reference, checked against the geometry.

    Parameters
    ----------
    blade
        The blade flown, with the mission's obstacles among its own.
    spec
        The mission.
    hull
        The vehicle's hull (:func:`~octospar.environment.hull.hull_of`), level; None: the sphere of
        ``vehicle_radius_m``.

    Raises
    ------
    InputError
        A station beyond the geometry or too narrow for the vehicle with ``clearance_m``, or no path past
        the obstacles (each naming the field).
    """
    end = geometry_end(blade)
    margin = spec.clearance_m
    for i, st in enumerate(spec.stations):
        if st.depth_m > end:
            raise InputError(f"{st.depth_m:g} m is beyond the geometry's end ({end:g} m)", f"stations.{i}.depth_m")
        wall = clearance(dataclasses.replace(blade, obstacles=()), 0.0, st.depth_m, 0.0, hull)
        if wall < margin:
            raise InputError(f"the vehicle does not fit at {st.depth_m:g} m: it keeps {float(wall):+.3f} m from the "
                             f"walls, less than clearance_m {margin:g} m", f"stations.{i}.depth_m")  # fmt: skip
    deepest = max(st.depth_m for st in spec.stations)
    ys, offsets = plan_offsets(blade, spec, deepest, hull)
    along = clearance(blade, offsets[:, 0], ys, offsets[:, 1], hull)
    k = int(np.argmin(along))
    if along[k] < margin:
        raise InputError(f"no path exists with clearance_m {margin:g} m: at {ys[k]:.2f} m the planned path keeps "
                         f"{along[k]:+.3f} m", "obstacles" if blade.obstacles else "stations")  # fmt: skip
    return MissionTrajectory(blade, plan_legs(spec), ys, offsets, spec.limits.turn_s)

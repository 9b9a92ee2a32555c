"""The vehicle's hull against the walls and obstacles: spheres fixed in the body frame (``blade.hull``).

``sphere`` (the default, the thesis's sizing, §2.4): one sphere of ``blade.vehicle_radius_m`` (D_max / 2)
about the centre of mass, whatever the attitude. ``casings``: the central case's circumsphere (radius
sqrt(3) L_cube / 2) and one sphere of the casing's radius D_casing / 2 = D_rotor / 2 + L_slack about each
rotor. A rotor's sphere sits on the rotor's position direction at D_max / 2 - D_casing / 2 from the centre,
so the casings touch the D_max sphere as in Fig. 2.11 and Eq. 2.27 (the flown moment arm, ``rod_length_m``,
is shorter: E6). The spheres turn with the attitude. A level thesis vehicle then spans 0.35 m along x or z
where the sphere spans 0.5 m.

The rods lie between the case and the casings. Against a flat wall, or inside a convex section, a segment
is never nearer than its ends, so the rods need no spheres of their own; an obstacle could meet a rod
unseen. The sphere about a casing bounds its ring; a ring's height is not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from octospar.environment.geometries import geometry_of
from octospar.errors import InputError
from octospar.model.quaternion import rotation_entries
from octospar.params import Blade


@dataclass(frozen=True)
class Hull:
    """Spheres that bound the vehicle, in the body frame.

    Attributes
    ----------
    centres_m
        Sphere centres (K, 3) in body axes [m].
    radii_m
        Their radii (K,) [m].
    """

    centres_m: np.ndarray
    radii_m: np.ndarray

    def points(self, x, y, z, q):
        """The spheres in the inertial frame.

        Parameters
        ----------
        x, y, z
            The centre of mass [m]: numbers, NumPy arrays or CasADi symbols alike.
        q
            The attitude (q0, q1, q2, q3) [-], each entry of the same kind (body to inertial, Eq. 3.56).

        Returns
        -------
        list
            ``(X, Y, Z, radius)`` per sphere [m].
        """
        rot = rotation_entries(q[0], q[1], q[2], q[3])
        out = []
        for c, r in zip(self.centres_m, self.radii_m, strict=True):
            if not np.any(c):
                out.append((x, y, z, float(r)))
                continue
            d = [sum(rot[i][j] * float(c[j]) for j in range(3) if c[j] != 0) for i in range(3)]
            out.append((x + d[0], y + d[1], z + d[2], float(r)))
        return out

    def extent_m(self, axis: int) -> float:
        """Half the span of the level vehicle along body axis ``axis`` (0: x, 1: y, 2: z) [m]."""
        return float(np.max(np.abs(self.centres_m[:, axis]) + self.radii_m))


def vehicle_radius(blade: Blade) -> float:
    """The radius that meets the walls [m]: 0 where the geometry takes the vehicle as a point."""
    return 0.0 if geometry_of(blade).point_vehicle else blade.vehicle_radius_m


def reach_across(blade: Blade, hull: Hull | None) -> float:
    """How far the level vehicle reaches from its centre across the section [m]: the larger of its spans
    along x and z, or :func:`vehicle_radius` without a hull."""
    return vehicle_radius(blade) if hull is None else max(hull.extent_m(0), hull.extent_m(2))


def casings(vehicle_radius_m: float, directions: np.ndarray, D_rotor_m: float, L_slack_m: float,
            L_cube_m: float) -> Hull:  # fmt: skip
    """The ``casings`` hull.

    Parameters
    ----------
    vehicle_radius_m
        D_max / 2 [m].
    directions
        The rotors' position directions (3, N) in body axes, each of length its share of the full arm
        (1: the casing touches D_max; ``Vehicle.positions(normalised=True)``) [-].
    D_rotor_m, L_slack_m, L_cube_m
        Propeller diameter, gap from its tip to the ring, side of the central case [m].

    Raises
    ------
    InputError
        When the casings do not fit inside D_max.
    """
    r_casing = D_rotor_m / 2 + L_slack_m
    arm = vehicle_radius_m - r_casing
    if arm <= 0:
        raise InputError(
            f"{2 * vehicle_radius_m:g} m does not hold casings of {2 * r_casing:g} m", "blade.vehicle_radius_m"
        )
    d = np.asarray(directions, dtype=float)
    centres = np.vstack([np.zeros(3), arm * d.T])
    return Hull(centres, np.r_[math.sqrt(3) / 2 * L_cube_m, np.full(d.shape[1], r_casing)])


def hull_of(config) -> Hull | None:
    """The hull ``config.blade.hull`` asks for, or None for the one sphere of ``vehicle_radius_m`` (and where
    the geometry takes the vehicle as a point).

    Parameters
    ----------
    config
        A :class:`~octospar.params.Config` (its ``blade``, ``vehicle`` and ``sizing``).

    Returns
    -------
    Hull or None
        The ``casings`` hull, or None for the sphere (or a point vehicle).
    """
    blade = config.blade
    if blade.hull == "sphere" or geometry_of(blade).point_vehicle:
        return None
    s = config.sizing
    return casings(blade.vehicle_radius_m, config.vehicle.positions(normalised=True), s.D_rotor_m, s.L_slack_m,
                   s.L_cube_m)  # fmt: skip

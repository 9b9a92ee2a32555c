"""Ground and ceiling effect (§3.5.1, Eq. 3.43-3.48, App. G.4), from the centre or from each rotor disc.

The commanded thrust T_in is seen as T_out = k T_in near the floor (Eq. 3.46), the ceiling
(Eq. 3.47) or both (Eq. 3.48); the models return the extra force (k - 1) T_in. As in App. G.4 the
floor distance is kept above R/4 (the pole of Eq. 3.46) and the ceiling distance above 1 mm.
Close to that pole the factor grows without bound (about 8e4 at the clip), which throws a vehicle
that nears the floor back up; ``max_factor`` caps it for users who want a bounded model.

Two models (``ground_effect.model``):

* ``centre``, the thesis's: the global-z component of the rotor resultant, with the distances
  from the vehicle's centre to the floor and the ceiling (a point vehicle, as in the tube);
* ``rotors``, for a body of finite size (the spar, a duct, a pipe): every rotor disc against every
  wall (a rectangle's four; in a circle, the wall nearest the disc along its radial direction),
  with the distance from that disc's centre to the wall. The rotor force's
  component along the wall's inward normal is scaled by Eq. 3.46 when it points away from the
  wall (the wake blows onto it) and by Eq. 3.47 when it points towards it (the rotor draws its
  inflow from beside it); the extra forces act at the discs, so they also give a torque.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import casadi as ca

from octospar.params import GroundEffect


def _factor(d, floor, c, denominator, ge: GroundEffect):
    """1 / (1 - c (R / denominator(d))^2) where d, kept above ``floor`` [m], is under ``active_radii`` R; else 1."""
    d = ca.fmax(d, floor)
    R = ge.rotor_radius_m
    return ca.if_else(d < ge.active_radii * R, 1 / (1 - c * (R / denominator(d)) ** 2), 1.0)


def _eq_3_46(ge: GroundEffect):
    """The ground effect's (floor, c, denominator) for :func:`_factor` (the pole at R/4 kept off)."""
    return ge.rotor_radius_m / 4 + 1e-7, ge.rho, lambda d: 4 * d


def _eq_3_47(ge: GroundEffect):
    """The ceiling effect's (floor, c, denominator) for :func:`_factor`."""
    return 1e-3, ge.rho / ge.a1, lambda d: ge.a2 + d


def _ground(d, ge: GroundEffect):
    floor, c, denominator = _eq_3_46(ge)
    return _factor(d, floor, c, denominator, ge)


def _ceiling(d, ge: GroundEffect):
    floor, c, denominator = _eq_3_47(ge)
    return _factor(d, floor, c, denominator, ge)


def _facing(d, away, ge: GroundEffect):
    """``_ground(d)`` where ``away`` (a CasADi condition), ``_ceiling(d)`` elsewhere: one formula with the
    branch's constants chosen, the same numbers as the branch's own with half the divisions (CasADi evaluates
    both branches of an if_else; this runs for every disc against every wall in each of RK4's four stages, the
    spar plant's costliest part)."""
    (floor_g, c_g, den_g), (floor_c, c_c, den_c) = _eq_3_46(ge), _eq_3_47(ge)
    return _factor(d, ca.if_else(away, floor_g, floor_c), ca.if_else(away, c_g, c_c),
                   lambda x: ca.if_else(away, den_g(x), den_c(x)), ge)  # fmt: skip


def _capped(factor, ge: GroundEffect):
    return factor if ge.max_factor is None else ca.fmin(factor, ge.max_factor)


def thrust_factor(d_floor, d_ceiling, ge: GroundEffect):
    """T_out / T_in for distances to floor and ceiling [m] (CasADi expression or number)."""
    return _capped(_ground(d_floor, ge) * _ceiling(d_ceiling, ge), ge)


def extra_force_z(thrust_z, d_floor, d_ceiling, ge: GroundEffect):
    """Extra global-z force (k - 1) T_in [N] (zero when the effect is disabled)."""
    if not ge.enabled:
        return 0.0 * thrust_z
    return (thrust_factor(d_floor, d_ceiling, ge) - 1) * thrust_z


def rotor_wall_wrench(rotation, forces, rotor_positions, rotor_directions,
                      walls: Sequence[tuple[tuple[float, ...], ca.SX]] | Callable, ge: GroundEffect):  # fmt: skip
    """Extra force (inertial frame) and torque (body frame) of the ``rotors`` model.

    Parameters
    ----------
    rotation
        Body-to-inertial rotation matrix (3 x 3, CasADi).
    forces
        Rotor forces f_i [N].
    rotor_positions, rotor_directions
        (3, N) disc centres [m] and unit thrust directions in the body frame.
    walls
        Per wall: its inward unit normal n (inertial) and the signed distance of the centre of mass
        from it along n [m], as an expression; a disc's distance adds n . (R r_i). Or a function of a
        disc's offset R r_i (inertial) giving that disc's walls, each (n, distance of the disc)
        (:meth:`~octospar.environment.geometry.Geometry.disc_walls`).
    ge
        Model parameters.

    Returns
    -------
    force_world, torque_body
        3 entries each [N], [N m]; zero when the effect is disabled.
    """
    force, torque = ca.SX.zeros(3), ca.SX.zeros(3)
    if not ge.enabled:
        return force, torque
    for i in range(rotor_positions.shape[1]):
        r_i = ca.DM(rotor_positions[:, i])
        thrust = ca.mtimes(rotation, ca.DM(rotor_directions[:, i])) * forces[i]
        offset = ca.mtimes(rotation, r_i)
        extra = ca.SX.zeros(3)
        for n, d in walls(offset) if callable(walls) else _fixed(walls, offset):
            along = ca.dot(n, thrust)  # > 0: pushes away from the wall, its wake blows onto it
            k = _capped(_facing(d, along > 0, ge), ge)
            extra += (k - 1) * along * n
        force += extra
        torque += ca.cross(r_i, ca.mtimes(rotation.T, extra))
    return force, torque


def _fixed(walls, offset) -> list:
    """(n, distance of the disc) of walls given by their normals and the centre's distances."""
    return [(ca.DM(normal), distance + ca.dot(ca.DM(normal), offset)) for normal, distance in walls]

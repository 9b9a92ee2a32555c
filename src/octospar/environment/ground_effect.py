"""Ground and ceiling effect as a force along global z (§3.5.1, Eq. 3.43-3.48, App. G.4).

The commanded thrust T_in (here the global-z component of the rotor force) is seen as
T_out = k T_in near the floor (Eq. 3.46), the ceiling (Eq. 3.47) or both (Eq. 3.48); the
model returns the extra force (k - 1) T_in. Distances are measured from the vehicle's centre
to the walls that move with the blade's centre line; as in App. G.4 the floor distance is
kept above R/4 (the pole of Eq. 3.46) and the ceiling distance above 1 mm. Close to that pole the
factor grows without bound (about 8e4 at the clip), which throws a vehicle that nears the floor
back up; ``max_factor`` caps it for users who want a bounded model.
"""

from __future__ import annotations

import casadi as ca

from octospar.params import GroundEffect


def thrust_factor(d_floor, d_ceiling, ge: GroundEffect):
    """T_out / T_in for distances to floor and ceiling [m] (CasADi expression or number)."""
    R = ge.rotor_radius_m
    zone = ge.active_radii * R
    d_floor = ca.fmax(d_floor, R / 4 + 1e-7)
    d_ceiling = ca.fmax(d_ceiling, 1e-3)
    ground = 1 / (1 - ge.rho * (R / (4 * d_floor)) ** 2)
    ceiling = 1 / (1 - ge.rho / ge.a1 * (R / (ge.a2 + d_ceiling)) ** 2)
    in_ground = d_floor < zone
    in_ceiling = d_ceiling < zone
    factor = ca.if_else(in_ground, ground, 1.0) * ca.if_else(in_ceiling, ceiling, 1.0)
    return factor if ge.max_factor is None else ca.fmin(factor, ge.max_factor)


def extra_force_z(thrust_z, d_floor, d_ceiling, ge: GroundEffect):
    """Extra global-z force (k - 1) T_in [N] (zero when the effect is disabled)."""
    if not ge.enabled:
        return 0.0 * thrust_z
    return (thrust_factor(d_floor, d_ceiling, ge) - 1) * thrust_z

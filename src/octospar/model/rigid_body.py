"""The 13-state rigid-body model (§3.2-3.3, §3.7, Eq. 3.55-3.60), written once.

State order (Eq. 3.60): [vx vy vz x y z p q r q0 q1 q2 q3]: inertial velocity [m/s] and
position [m], body rates [rad/s], attitude quaternion. The functions use CasADi operations
and so evaluate on CasADi symbols (for the MPCs, the AKF Jacobians and the bandwidth
analysis) and, wrapped in CasADi functions, on numbers (the plant step in :mod:`octospar.sim.plant`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from octospar.model import quaternion

STATE_NAMES = ("vx", "vy", "vz", "x", "y", "z", "p", "q", "r", "q0", "q1", "q2", "q3")
N_STATES = 13
VEL, POS, RATE, QUAT = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 13)


def translational_acceleration(q, v, force_body, *, mass, drag, gravity, force_world_extra=0.0):
    """p'' = (Q(q) F_b + F_ext) / m - g e - C_d p' / m (Eq. 3.55, 6.14) [m/s^2]."""
    force_world = ca.mtimes(quaternion.rotation(q), force_body) + force_world_extra
    return force_world / mass - ca.vertcat(0, 0, gravity) - drag * v / mass


def force_to_fly(acceleration, velocity, force_ext, *, mass, drag, gravity) -> np.ndarray:
    """Inertial rotor force that gives ``acceleration`` at ``velocity`` (Eq. 3.55 solved for it) [N].

    m (a + g e_z) + C_d v - F_ext, row by row for arrays of shape (..., 3) (numbers, not symbols).
    """
    return (mass * (np.asarray(acceleration) + np.array([0.0, 0.0, gravity])) + drag * np.asarray(velocity)
            - np.asarray(force_ext))  # fmt: skip


def angular_acceleration(w, torque_body, *, inertia):
    """w' = J^-1 (tau_b - w x J w) for a diagonal J (Eq. 3.57) [rad/s^2]."""
    J = ca.vertcat(inertia[0], inertia[1], inertia[2])
    return (torque_body - ca.cross(w, J * w)) / J


def rhs(x, force_body, torque_body, *, mass, inertia, drag, gravity, force_world_extra=0.0):
    """Time derivative of the state (Eq. 3.55, 3.57, 3.58).

    Parameters
    ----------
    x
        State, 13 entries in the order of :data:`STATE_NAMES`.
    force_body
        Rotor force resultant in the body frame, 3 entries [N].
    torque_body
        Torque about the centre of mass in the body frame, 3 entries [N m].
    mass, inertia, drag, gravity
        m [kg]; principal inertia (I_xx, I_yy, I_zz) [kg m^2]; translational drag C_d [N s/m];
        g [m/s^2].
    force_world_extra
        Extra force in the inertial frame, 3 entries or 0 (e.g. ground effect) [N].

    Returns
    -------
    casadi.SX or casadi.DM
        13 entries [m/s^2, m/s, rad/s^2, 1/s].
    """
    v, w, q = x[VEL], x[RATE], x[QUAT]
    acc = translational_acceleration(q, v, force_body, mass=mass, drag=drag, gravity=gravity,
                                     force_world_extra=force_world_extra)  # fmt: skip
    return ca.vertcat(acc, v, angular_acceleration(w, torque_body, inertia=inertia), quaternion.rate(q, w))

"""The one dynamic model: rigid body, quaternions, rotor dynamics (plant and MPC/estimator forms)."""

from octospar.model.rigid_body import (
    N_STATES,
    STATE_NAMES,
    angular_acceleration,
    force_to_fly,
    rhs,
    translational_acceleration,
)
from octospar.model.rotors import fopdt_step, second_order_coefficients, second_order_response

__all__ = [
    "angular_acceleration",
    "force_to_fly",
    "translational_acceleration",
    "N_STATES",
    "STATE_NAMES",
    "fopdt_step",
    "rhs",
    "second_order_coefficients",
    "second_order_response",
]

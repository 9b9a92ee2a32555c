"""The one dynamic model: rigid body, quaternions, rotor dynamics (plant and MPC/estimator forms)."""

from octospar.model.rigid_body import N_STATES, STATE_NAMES, dynamics_function, rhs, rk4
from octospar.model.rotors import fopdt_step, second_order_coefficients, second_order_response

__all__ = [
    "N_STATES",
    "STATE_NAMES",
    "dynamics_function",
    "fopdt_step",
    "rhs",
    "rk4",
    "second_order_coefficients",
    "second_order_response",
]

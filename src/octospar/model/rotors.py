"""Rotor dynamics (§3.1.2-3.1.3, Figs. 3.2-3.3).

Two models, as in the thesis:

* the plant's first order plus dead time, force f following the command u with time
  constant tau = 0.085 s after a dead time of 0.02 s, slowed to tau = 5 s for 0.18 s after
  the force changes sign (the propeller stopping and reversing), saturated at +-K_F; the
  step below is the exact discretisation of the first-order lag over one step;
* the estimators' and controllers' discrete second-order model of Eq. 3.8 (zeta = 1,
  omega_n = 19 rad/s), with 2 zeta omega_n / T in the denominator (E8).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from octospar.params import Rotor


def fopdt_step(force, since_reversal, command_delayed, dt, *, tau, tau_reversal, reversal_duration):
    """Advance the rotor forces one step (symbolic or numeric CasADi).

    Parameters
    ----------
    force
        Rotor forces now [N].
    since_reversal
        Time since each force last changed sign [s].
    command_delayed
        Commands issued one dead time ago, already saturated [N].
    dt
        Step [s].
    tau, tau_reversal, reversal_duration
        Time constants [s] and how long the slow one lasts after a sign change [s].

    Returns
    -------
    tuple
        (force, since_reversal) after the step.
    """
    slow = since_reversal < reversal_duration
    time_constant = ca.if_else(slow, tau_reversal, tau)
    new = command_delayed + (force - command_delayed) * ca.exp(-dt / time_constant)
    # sign(0) = 0, so a rotor spinning up from rest also goes through the slow phase (Fig. 3.13)
    flipped = ca.sign(new) != ca.sign(force)
    since = ca.if_else(flipped, 0.0, since_reversal + dt)
    return new, since


@dataclass(frozen=True)
class SecondOrderCoefficients:
    """y(n) = b0 u(n) + a1 y(n-1) + a2 y(n-2) (Eq. 3.8)."""

    b0: float
    a1: float
    a2: float


def second_order_coefficients(rotor: Rotor, T: float) -> SecondOrderCoefficients:
    """Coefficients of Eq. 3.8 for sample time T [s]."""
    z, w = rotor.damping, rotor.natural_frequency_rad_s
    den = 1 / T**2 + 2 * z * w / T + w**2
    return SecondOrderCoefficients(w**2 / den, 2 / T * (1 / T + z * w) / den, -1 / T**2 / den)


def second_order_response(rotor: Rotor, T: float, commands: np.ndarray, y0: float = 0.0) -> np.ndarray:
    """Response of the discrete model to a command sequence (starting at rest at ``y0``)."""
    c = second_order_coefficients(rotor, T)
    y1 = y2 = y0
    out = np.empty(len(commands))
    for n, u in enumerate(commands):
        y = c.b0 * u + c.a1 * y1 + c.a2 * y2
        out[n], y2, y1 = y, y1, y
    return out

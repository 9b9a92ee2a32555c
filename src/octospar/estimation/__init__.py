"""State and disturbance estimation: the UKF on [p, q] and the AKF on [z', z, F_ext,z]."""

from octospar.estimation.akf import AKF
from octospar.estimation.ukf import UKF, sqrt_psd

__all__ = ["AKF", "UKF", "sqrt_psd"]

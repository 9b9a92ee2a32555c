"""State and disturbance estimation: the UKF on [p, q], the AKF on [z', z, F_ext,z], and both as loop blocks."""

from octospar.estimation.akf import AKF
from octospar.estimation.blocks import AKFObserver, MeasuredState, NoObserver, UKFEstimator
from octospar.estimation.ukf import UKF, sqrt_psd

__all__ = ["AKF", "AKFObserver", "MeasuredState", "NoObserver", "UKF", "UKFEstimator", "sqrt_psd"]

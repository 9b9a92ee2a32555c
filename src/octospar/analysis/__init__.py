"""Analyses on the model: linearisation and closed-loop bandwidths; the best recovery from a rotor failure."""

from octospar.analysis.bandwidth import BandwidthReport, bandwidths, closed_loop_bandwidth, linearise
from octospar.analysis.fault_recovery import Recovery, best_recovery

__all__ = ["BandwidthReport", "Recovery", "bandwidths", "best_recovery", "closed_loop_bandwidth", "linearise"]

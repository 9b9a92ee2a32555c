"""Analyses on the model: linearisation and closed-loop bandwidths."""

from octospar.analysis.bandwidth import BandwidthReport, bandwidths, closed_loop_bandwidth, linearise

__all__ = ["BandwidthReport", "bandwidths", "closed_loop_bandwidth", "linearise"]

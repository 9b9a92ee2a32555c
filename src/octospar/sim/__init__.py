"""Simulation: the plant step, the multi-rate loop and its results."""

"""Noisy measurements of the vehicle (§3.6, Table 3.5)."""

from octospar.sensors.noise import MEASUREMENTS, Measurement, SensorSuite

__all__ = ["MEASUREMENTS", "Measurement", "SensorSuite"]

"""Noisy measurements of the vehicle (§3.6, Table 3.5)."""

from octospar.model.blocks import Measurement
from octospar.model.layout import MEASUREMENT
from octospar.sensors.noise import SensorSuite

__all__ = ["MEASUREMENT", "Measurement", "SensorSuite"]

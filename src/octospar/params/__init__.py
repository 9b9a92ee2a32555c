"""Parameters: frozen validated dataclasses, named presets and YAML config files."""

from octospar.params.config import from_dict, json_schema, load_config, preset, to_dict, to_yaml
from octospar.params.control import (
    AllocatorSettings,
    AttitudeMPCSettings,
    LoopSettings,
    PoseMPCSettings,
    PositionMPCSettings,
    ReferenceSettings,
)
from octospar.params.design import (
    Component,
    DesignSettings,
    FeasibilitySettings,
    RankingWeights,
    RotorSelection,
    SizingSettings,
)
from octospar.params.environment import Blade, Disturbance, GroundEffect, Sensors, Simulation, Truth
from octospar.params.estimation import AKFSettings, UKFSettings, UKFTuning, WrenchObserverSettings
from octospar.params.faults import FaultDetection, Faults
from octospar.params.settings import Belief, Config, Rotor, Vehicle

__all__ = [
    "AllocatorSettings",
    "FaultDetection",
    "Faults",
    "AttitudeMPCSettings",
    "LoopSettings",
    "PoseMPCSettings",
    "PositionMPCSettings",
    "ReferenceSettings",
    "AKFSettings",
    "UKFSettings",
    "UKFTuning",
    "WrenchObserverSettings",
    "Belief",
    "Blade",
    "Disturbance",
    "GroundEffect",
    "Sensors",
    "Simulation",
    "Truth",
    "Component",
    "Config",
    "DesignSettings",
    "FeasibilitySettings",
    "RankingWeights",
    "Rotor",
    "RotorSelection",
    "SizingSettings",
    "Vehicle",
    "from_dict",
    "json_schema",
    "load_config",
    "preset",
    "to_dict",
    "to_yaml",
]

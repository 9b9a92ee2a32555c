"""Parameters: frozen validated dataclasses, named presets and YAML config files."""

from octospar.params.config import from_dict, json_schema, load_config, preset, replace, to_dict, to_yaml
from octospar.params.model import (
    Blade,
    Disturbance,
    GroundEffect,
    Sensors,
    Simulation,
    Component,
    Config,
    DesignSettings,
    FeasibilitySettings,
    RankingWeights,
    Rotor,
    RotorSelection,
    SizingSettings,
    Vehicle,
)

__all__ = [
    "Blade",
    "Disturbance",
    "GroundEffect",
    "Sensors",
    "Simulation",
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
    "replace",
    "to_dict",
    "to_yaml",
]

"""octospar: design, simulate, estimate, control and tune an over-actuated 8-rotor UAV
that flies inside a wind turbine blade (reproducing and extending an AAU MSc thesis, 2021).

The Python API (:mod:`octospar.api`) is at the top level::

    import octospar
    flight = octospar.fly("octospar", "worst-case", geometry="spar", duration_s=20)
    flight.save("run")
    octospar.replay("run")

The subpackages follow the pipeline: :mod:`octospar.params` (parameters and config files),
:mod:`octospar.design` (rotor orientation, feasibility, sizing), :mod:`octospar.rotors`
(thrust-stand data), :mod:`octospar.sim`, :mod:`octospar.estimation`, :mod:`octospar.control`,
:mod:`octospar.loop`, :mod:`octospar.studies` (flights, campaigns, tuning), :mod:`octospar.report`
(figures, replays) and :mod:`octospar.cli` (the ``octospar`` command).
"""

from typing import Any

__version__ = "0.1.0"

#: the API's names, imported on first use (``import octospar`` stays light for the command line)
_API = (
    "DEFAULT_PRESET",
    "Flight",
    "campaign",
    "design_vehicle",
    "fly",
    "inspect",
    "load_config",
    "preset",
    "refly",
    "replay",
    "safe_depth",
    "tune",
)
_BLOCKS = {"WrenchController": "octospar.control.custom"}

__all__ = ["__version__", *_API, *_BLOCKS]


def __getattr__(name: str) -> Any:
    import importlib

    if name in _API:
        return getattr(importlib.import_module("octospar.api"), name)
    if name in _BLOCKS:
        return getattr(importlib.import_module(_BLOCKS[name]), name)
    raise AttributeError(f"module 'octospar' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)

"""octospar: design, simulate, estimate, control and tune an over-actuated 8-rotor UAV
that flies inside a wind turbine blade (reproducing and extending an AAU MSc thesis, 2021).

The subpackages follow the pipeline: :mod:`octospar.params` (parameters and config files),
:mod:`octospar.design` (rotor orientation, feasibility, sizing), :mod:`octospar.rotors`
(thrust-stand data and motor/propeller choice), :mod:`octospar.report` (figures, summaries)
and :mod:`octospar.cli` (the ``octospar`` command).
"""

__version__ = "0.1.0"

"""Co-design: the vehicle's size, rotor directions and rotor chosen by closed-loop flights (issue 27).

:mod:`~octospar.codesign.spec` (the YAML spec), :mod:`~octospar.codesign.space` (a point to a config
and vehicle), :mod:`~octospar.codesign.screens` (cheap checks before any flight),
:mod:`~octospar.codesign.objectives` (reach, rotor-out survival, hover power),
:mod:`~octospar.codesign.study` (the Optuna study on Dask) and :mod:`~octospar.codesign.pareto`
(the front as a table and a figure). From Python the study is :func:`octospar.api.codesign`
(``octospar.codesign`` is this package).
"""

from octospar.codesign.space import Candidate, Point, candidate, thesis_point
from octospar.codesign.spec import CodesignSpec, load_codesign, parse_codesign

__all__ = ["Candidate", "CodesignSpec", "Point", "candidate", "load_codesign", "parse_codesign", "thesis_point"]

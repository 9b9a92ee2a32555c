"""Co-design: the vehicle's size, rotor directions and rotor chosen by closed-loop flights (issue 27).

:mod:`~octospar.codesign.spec` (the YAML spec), :mod:`~octospar.codesign.space` (a point to a config
and vehicle), :mod:`~octospar.codesign.screens` (cheap checks before any flight),
:mod:`~octospar.codesign.objectives` (reach, rotor-out survival, hover power),
:mod:`~octospar.codesign.study` (the Optuna study on Dask) and :mod:`~octospar.codesign.pareto`
(the front as a table and a figure).
"""

import sys
import types
from typing import Any

from octospar.codesign.space import Candidate, Point, candidate, thesis_point
from octospar.codesign.spec import CodesignSpec, load_codesign, parse_codesign

__all__ = ["Candidate", "CodesignSpec", "Point", "candidate", "load_codesign", "parse_codesign", "thesis_point"]


class _CallableModule(types.ModuleType):
    """``octospar.codesign`` is both this package and the API's call: importing the package puts it where
    :func:`octospar.api.codesign` stood on ``octospar``, so calling it runs a study all the same."""

    def __call__(self, *args: Any, **kwargs: Any) -> dict[str, Any]:
        from octospar.codesign.run import codesign

        return codesign(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

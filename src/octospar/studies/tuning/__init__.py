"""Bayesian tuning of the MPCs (Chapter 7): the thesis's surrogate method and closed-loop BO, on Optuna and Dask.

``space`` holds Tables 7.2 and 7.5 (and a pose space), ``spec`` the study's YAML, ``objective`` the
flights a trial flies and Eq. 7.6 / 7.12, ``eiplus`` the GP and expected-improvement-plus sampler,
``study`` the resumable Optuna study run here or on Dask, ``surrogate`` the thesis's GP-surrogate
procedure, ``run`` one invocation end to end and ``compare`` samplers side by side.
"""

from octospar.studies.tuning.compare import compare
from octospar.studies.tuning.eiplus import EIPlusSampler, SEProcess, ThesisRandomSampler, expected_improvement
from octospar.studies.tuning.objective import Task, evaluate, flight_value, merge
from octospar.studies.tuning.run import default_storage, tune
from octospar.studies.tuning.space import SPACES, Param, apply, space_for
from octospar.studies.tuning.spec import TuningSpec, load_tuning_spec, parse_tuning_spec
from octospar.studies.tuning.study import best_trial, open_study, run_study

__all__ = [
    "SPACES",
    "EIPlusSampler",
    "Param",
    "SEProcess",
    "Task",
    "ThesisRandomSampler",
    "TuningSpec",
    "apply",
    "best_trial",
    "compare",
    "default_storage",
    "evaluate",
    "expected_improvement",
    "flight_value",
    "load_tuning_spec",
    "merge",
    "open_study",
    "parse_tuning_spec",
    "run_study",
    "space_for",
    "tune",
]

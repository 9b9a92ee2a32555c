"""How the co-design study searches: its objective directions, the space as Optuna distributions, and the
sampler (multi-objective TPE or NSGA-II, optionally told the screens as constraints)."""

from __future__ import annotations

import math
import warnings

import optuna
from optuna.trial import FrozenTrial

from octospar.codesign.space import CONTINUOUS, above, units
from octospar.codesign.spec import CodesignSpec
from octospar.params import Config

DIRECTIONS = ("maximize", "minimize", "minimize")  # reach, survival error, hover power (and mission depth: max)


def directions_of(spec: CodesignSpec) -> list[str]:
    """The study's objective directions: reach, rotor-out error, hover power, and the mission depth if any."""
    return [*DIRECTIONS, *(["maximize"] if spec.mission is not None else [])]


def distributions(spec: CodesignSpec, base: Config) -> dict[str, optuna.distributions.BaseDistribution]:
    """Optuna's distributions of the space: D_max, the directions (the family's three spans, or ``c_k`` in
    ``c_top``'s or ``c_bottom``'s span by where unit k sits and ``b_k`` in ``b_frac``'s, and ``r_k`` in
    ``arm_frac``'s where the arms are free) and the rotor choice."""
    float_dist = optuna.distributions.FloatDistribution
    sp = spec.space
    out: dict[str, optuna.distributions.BaseDistribution] = {}
    n = units(sp.directions, base)
    if n == 0:
        out.update({k: float_dist(*getattr(sp, k)) for k in CONTINUOUS})
    else:
        out["D_max_m"] = float_dist(*sp.D_max_m)
        up = above(base, n)
        out.update({f"c_{k + 1}": float_dist(*(sp.c_top if u else sp.c_bottom)) for k, u in enumerate(up)})
        out.update({f"b_{k + 1}": float_dist(*sp.b_frac) for k in range(n)})
        if arms_free(spec):
            out.update({f"r_{k + 1}": float_dist(*sp.arm_frac) for k in range(n)})
    lo, hi = spec.space.D_max_m
    step = spec.space.D_max_step_m
    if step > 0 and hi - lo >= step:  # the grid from the low end, its last point at or below the high end
        out["D_max_m"] = optuna.distributions.FloatDistribution(
            lo, lo + step * math.floor((hi - lo) / step + 1e-9), step=step
        )
    out["rotor"] = optuna.distributions.CategoricalDistribution(spec.space.rotors)
    return out


def arms_free(spec: CodesignSpec) -> bool:
    """Whether each unit's arm share is a parameter (``space.arm_frac`` a span below 1)."""
    return spec.space.arm_frac[0] < spec.space.arm_frac[1]


def sampler_for(spec: CodesignSpec, parallel: bool = False) -> optuna.samplers.BaseSampler:
    """NSGA-II (``nsga2``, population ``spec.population``) or multi-objective TPE (``tpe``), seeded."""
    constraints = _screened if spec.screens.as_constraints else None
    if spec.sampler == "tpe":
        with warnings.catch_warnings():  # multivariate, constant_liar, constraints_func: "experimental" in Optuna 4.9
            warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
            return optuna.samplers.TPESampler(seed=spec.seed, multivariate=True, constant_liar=parallel,
                                              constraints_func=constraints)  # fmt: skip
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
        return optuna.samplers.NSGAIISampler(seed=spec.seed, population_size=spec.population,
                                             constraints_func=constraints)  # fmt: skip


def _screened(trial: FrozenTrial) -> list[float]:
    """The one constraint of ``screens.as_constraints``: violated (1) by a screened trial, met (-1) otherwise."""
    return [1.0 if "screened" in trial.user_attrs else -1.0]


def screened_values(spec: CodesignSpec) -> list[float]:
    """What a screened trial is told with ``screens.as_constraints``: the worst of each objective in the
    hypervolume's box and beyond (no reach, 10 m after a rotor-out, 100 kW), never on a front."""
    return [0.0, 10.0, 1e5, *([0.0] if spec.mission is not None else [])]

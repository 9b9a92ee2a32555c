"""The thesis's tuning method (§7.1-7.3, App. G.6): random training flights, a GP surrogate, BO on its prediction.

1. ``training`` flights with parameters drawn as Eq. 7.4-7.5 (stored trials of the study, so the
   training data survives an interrupt);
2. outliers removed: failed and infeasible flights, and values above ``outlier_threshold`` (the
   thesis: 10^5 for Eq. 7.6, 10^6 for Eq. 7.12, on its own sampling) or, when that is not given,
   above the Tukey fence Q3 + 1.5 IQR of log10 J;
3. a GP with the squared-exponential kernel of Eq. 7.1 (one length scale, as the thesis's
   ``fitrgp``; on the unit cube rather than the raw values, where 10^5-sized weights would swamp
   the integer horizons in the distance);
4. ``iterations`` steps of EI-plus BO whose objective is the GP's prediction (``bayesopt`` on
   ``predict(gprMdl, vars)``, Eq. 7.10-7.11), and the point with the smallest predicted value among
   the BO's points and the training points (with few flights in seven dimensions the fitted length
   scale is short, and the prediction away from the data is the mean).

No flight is flown in step 4; flying the chosen point afterwards shows how far the surrogate was right.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import optuna
from optuna.trial import TrialState

from octospar.errors import InputError
from octospar.studies.tuning.eiplus import EIPlusSampler, SEProcess, to_unit, tukey_fence
from octospar.studies.tuning.space import Param
from octospar.studies.tuning.spec import TuningSpec


@dataclass
class Surrogate:
    """The fitted surrogate and the BO on it.

    Attributes
    ----------
    params
        The chosen point (searched units).
    predicted
        The GP's value there.
    kept, dropped
        Training trial numbers used and removed as outliers.
    history
        Predicted value of each BO step.
    source
        ``bo`` (a BO step's point) or ``training`` (a training flight's point predicted lower than any).
    """

    params: dict[str, Any]
    predicted: float
    kept: list[int]
    dropped: list[int]
    threshold: float
    history: list[float]
    length_scale: float
    noise_sd: float
    source: str = "bo"


def training_set(study: optuna.Study, space: list[Param], threshold: float | None) -> tuple[np.ndarray, np.ndarray, list[int], list[int], float]:  # fmt: skip
    """Unit-cube inputs and values of the usable training flights; kept and dropped trial numbers; threshold."""
    rows, values, numbers, dropped = [], [], [], []
    for t in study.get_trials(deepcopy=False):
        if t.state == TrialState.FAIL and t.user_attrs.get("interrupted"):
            continue
        if t.state != TrialState.COMPLETE or not t.user_attrs.get("feasible", True) or t.value is None:
            dropped.append(t.number)
            continue
        rows.append([to_unit(t.params[p.name], p.distribution()) for p in space])
        values.append(float(t.value))
        numbers.append(t.number)
    y = np.array(values)
    if threshold is None and y.size:
        threshold = 10 ** tukey_fence(np.log10(y)) if np.all(y > 0) else tukey_fence(y)
    limit = np.inf if threshold is None else threshold
    keep = y <= limit
    dropped += [n for n, k in zip(numbers, keep) if not k]
    kept = [n for n, k in zip(numbers, keep) if k]
    X = np.array(rows).reshape(len(rows), len(space))[keep]
    return X, y[keep], kept, sorted(dropped), float(limit)


def fit_and_optimise(spec: TuningSpec, study: optuna.Study, space: list[Param]) -> Surrogate:
    """Steps 2-4 on the study's training flights.

    Raises
    ------
    InputError
        Fewer than two usable training flights.
    """
    X, y, kept, dropped, threshold = training_set(study, space, spec.outlier_threshold)
    if len(y) < 2:
        raise InputError(f"only {len(y)} usable training flights of {len(kept) + len(dropped)}: the GP needs two "
                         "or more (raise it, or resume with a larger budget)", "training")  # fmt: skip
    gp = SEProcess(X, y, seed=spec.seed, ard=False)
    dists = {p.name: p.distribution() for p in space}

    bo = optuna.create_study(sampler=EIPlusSampler(spec.seed, min(4, spec.iterations), spec.exploration_ratio))
    for _ in range(spec.iterations):
        trial = bo.ask(dists)
        x = [to_unit(trial.params[n], d) for n, d in dists.items()]
        bo.tell(trial, float(gp.predict(np.array(x)[None, :])[0][0]))
    values = [float(t.value) for t in bo.trials]  # type: ignore[arg-type]
    best = min(bo.trials, key=lambda t: t.value)  # type: ignore[arg-type, return-value]
    params, value, source = best.params, float(best.value), "bo"  # type: ignore[arg-type]
    at_training = gp.predict(X)[0]
    if at_training.min() < value:  # the GP knows its training points best: one of them may be the minimum
        i = int(np.argmin(at_training))
        params, value, source = study.trials[kept[i]].params, float(at_training[i]), "training"
    return Surrogate(params, value, kept, dropped, threshold, values,
                     float(np.atleast_1d(gp.gp.kernel_.k1.k2.length_scale)[0]), gp.noise_sd, source)  # fmt: skip

"""Gaussian-process Bayesian optimisation with expected-improvement-plus (§7.1, Eq. 7.1-7.3), for Optuna.

The GP (scikit-learn) has the squared-exponential kernel of Eq. 7.1 with a fitted noise term, on
the parameters mapped to the unit cube (log spans in log space) and on the objective with values
above the Tukey fence (Q3 + 1.5 IQR) clipped to it, so one blow-up does not flatten the rest. (On
log10 of the objective, the first choice, it stalled on a span's boundary in half the runs of the
analytic test.) EI (Eq. 7.2-7.3) is maximised over random and local candidates, then
polished with L-BFGS-B. EI-plus: when the chosen point's posterior standard deviation sigma_F is
below t_sigma * sigma_noise, the search over-exploits; as in MATLAB's bayesopt the kernel is then
widened (its signal variance multiplied by the number of observations) and the point chosen again.

Failed and infeasible trials count as the worst feasible value seen (so the GP learns to avoid
them); running trials count as the mean of the values seen (a constant liar, so parallel workers
get different points). A proposal that rounds to parameters already flown is replaced by a random
draw (the GP has nothing to learn there). Every proposal is drawn from a Generator seeded by the sampler's seed and the
trial number, so the same history gives the same proposal.
"""

from __future__ import annotations

import math
import warnings
import zlib
from collections.abc import Sequence
from typing import Any

import numpy as np
import optuna
from optuna.distributions import BaseDistribution, FloatDistribution, IntDistribution
from optuna.search_space import intersection_search_space
from optuna.trial import FrozenTrial, TrialState
from scipy.linalg import solve_triangular
from scipy.optimize import minimize
from scipy.spatial.distance import cdist
from scipy.special import ndtr
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

Space = dict[str, BaseDistribution]


def to_unit(value: float, dist: BaseDistribution) -> float:
    """A parameter value mapped to [0, 1] (log spans in log space)."""
    assert isinstance(dist, (FloatDistribution, IntDistribution))
    lo, hi, v = float(dist.low), float(dist.high), float(value)
    if dist.log:
        lo, hi, v = math.log(lo), math.log(hi), math.log(v)
    return (v - lo) / (hi - lo)


def from_unit(u: float, dist: BaseDistribution) -> float | int:
    """The parameter value at ``u`` in [0, 1]; integers rounded to their step."""
    assert isinstance(dist, (FloatDistribution, IntDistribution))
    u = min(max(float(u), 0.0), 1.0)
    lo, hi = float(dist.low), float(dist.high)
    v = math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))) if dist.log else lo + u * (hi - lo)
    if isinstance(dist, IntDistribution):
        return int(min(max(dist.low + dist.step * round((v - dist.low) / dist.step), dist.low), dist.high))
    return min(max(v, lo), hi)


def expected_improvement(mu: np.ndarray, sigma: np.ndarray, best: float) -> np.ndarray:
    """EI of Eq. 7.2-7.3 for minimisation: (f+ - mu) Phi(Z) + sigma phi(Z); 0 where sigma = 0."""
    sigma = np.asarray(sigma, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(sigma > 0, (best - mu) / sigma, 0.0)
        ei = (best - mu) * ndtr(z) + sigma * np.exp(-0.5 * z * z) / math.sqrt(2 * math.pi)
    return np.where(sigma > 0, np.maximum(ei, 0.0), 0.0)


class SEProcess:
    """A GP with the squared-exponential kernel (Eq. 7.1) and a white-noise term, fitted by scikit-learn.

    The hyperparameters come from one L-BFGS-B run from the same start: two more random restarts found as
    good minima on the analytic test (12 seeds: median best 1e-4, p90 0.09 either way) at 2.3 times the
    CPU, which a study process beside two workers takes from them.

    Parameters
    ----------
    ard
        One length scale per input (True) or one for all, as Eq. 7.1 writes it (False).
    """

    def __init__(self, X: np.ndarray, y: np.ndarray, *, seed: int = 0, ard: bool = True):
        d = X.shape[1]
        scale = np.ones(d) * 0.3 if ard else 0.3
        kernel = ConstantKernel(1.0, (1e-3, 1e3)) * RBF(scale, (1e-2, 1e2)) + WhiteKernel(1e-2, (1e-8, 1.0))
        self.gp = GaussianProcessRegressor(kernel, normalize_y=True, random_state=seed)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            self.gp.fit(X, y)
        self.X, self.y = X, y
        self._cache()

    def _cache(self) -> None:
        """The fitted posterior's pieces, for :meth:`predict` without scikit-learn's per-call checks."""
        k = self.gp.kernel_
        self._signal = float(k.k1.k1.constant_value)
        self._X_scaled = self.gp.X_train_ / k.k1.k2.length_scale
        self._scale = k.k1.k2.length_scale
        self._y_mean = float(np.atleast_1d(self.gp._y_train_mean)[0])
        self._y_std = float(np.atleast_1d(self.gp._y_train_std)[0])

    @property
    def noise_sd(self) -> float:
        """sigma of the additive noise, in the units of y."""
        return math.sqrt(float(self.gp.kernel_.k2.noise_level)) * self._y_std

    def predict(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and the standard deviation of the latent function (noise excluded).

        The same numbers as ``gp.predict(X, return_std=True)`` with the noise variance taken out, computed
        from the fitted Cholesky factor directly (EI's polishing calls this a thousand times per proposal).
        """
        X = np.atleast_2d(X)
        K = self._signal * np.exp(-0.5 * cdist(X / self._scale, self._X_scaled, "sqeuclidean"))  # the RBF's own
        mu = (K @ self.gp.alpha_).reshape(len(X)) * self._y_std + self._y_mean
        v = solve_triangular(self.gp.L_, K.T, lower=True, check_finite=False)
        var = np.maximum(self._signal - np.einsum("ij,ij->j", v, v), 0.0)
        return mu, np.sqrt(var) * self._y_std

    def widened(self, factor: float) -> SEProcess:
        """The same data under a kernel whose signal variance is ``factor`` times larger (not refitted)."""
        k = self.gp.kernel_
        kernel = ConstantKernel(k.k1.k1.constant_value * factor, "fixed") * RBF(k.k1.k2.length_scale, "fixed")
        out = object.__new__(SEProcess)
        out.gp = GaussianProcessRegressor(kernel + WhiteKernel(k.k2.noise_level, "fixed"), normalize_y=True,
                                          optimizer=None)  # fmt: skip
        out.gp.fit(self.X, self.y)
        out.X, out.y = self.X, self.y
        out._cache()
        return out


def propose(gp: SEProcess, best: float, rng: np.random.Generator, *, exploration_ratio: float = 0.5,
            candidates: int = 2000, widenings: int = 3) -> tuple[np.ndarray, dict[str, float]]:  # fmt: skip
    """The point of the unit cube that maximises EI-plus.

    Returns
    -------
    x, info
        The point (d,), and ``ei``, ``sigma_f``, ``sigma_noise`` and ``widened`` (times the kernel was
        widened because the point over-exploited).
    """
    d = gp.X.shape[1]
    model, widened = gp, 0
    for _ in range(widenings + 1):
        x, ei = _maximise_ei(model, best, rng, d, candidates)
        _, sigma_f = model.predict(x[None, :])
        if sigma_f[0] >= exploration_ratio * gp.noise_sd or widened == widenings:
            break
        widened += 1
        model = gp.widened(float(len(gp.y)) ** widened)
    return x, {"ei": ei, "sigma_f": float(sigma_f[0]), "sigma_noise": gp.noise_sd, "widened": widened}


def _maximise_ei(gp: SEProcess, best: float, rng: np.random.Generator, d: int, n: int) -> tuple[np.ndarray, float]:
    top = gp.X[np.argsort(gp.y)[:5]]
    local = np.clip(top[rng.integers(len(top), size=n // 4)] + rng.normal(0, 0.05, (n // 4, d)), 0, 1)
    cands = np.vstack([rng.random((n, d)), local])
    mu, sd = gp.predict(cands)
    ei = expected_improvement(mu, sd, best)
    starts = cands[np.argsort(ei)[-2:]]

    def neg_ei(x: np.ndarray) -> float:
        m, s = gp.predict(x[None, :])
        return -float(expected_improvement(m, s, best)[0])

    best_x, best_ei = starts[-1], float(ei.max())
    for x0 in starts:
        res = minimize(neg_ei, x0, method="L-BFGS-B", bounds=[(0.0, 1.0)] * d, options={"maxiter": 30})
        if -res.fun > best_ei:
            best_x, best_ei = np.clip(res.x, 0, 1), float(-res.fun)
    return best_x, best_ei


def tukey_fence(values: np.ndarray) -> float:
    """Q3 + 1.5 IQR of ``values``: above it a value is an outlier."""
    q1, q3 = np.percentile(values, [25, 75])
    return float(q3 + 1.5 * (q3 - q1))


def _param_rng(seed: int, trial: FrozenTrial, name: str) -> np.random.Generator:
    """The Generator of one parameter of one trial: seeded by the sampler's seed, the trial number and the name."""
    return np.random.default_rng([seed, trial.number, zlib.crc32(name.encode())])


def training_data(trials: Sequence[FrozenTrial], space: Space) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit-cube inputs, values and a "pending" mask of the trials that have every parameter of ``space``.

    Failed and infeasible trials get the worst feasible value; running ones the mean (constant liar).
    """
    rows, values, pending = [], [], []
    for t in trials:
        if not all(n in t.params for n in space) or t.state == TrialState.WAITING or t.user_attrs.get("interrupted"):
            continue  # an interrupted trial was never scored (its parameters are flown again)
        ok = t.state == TrialState.COMPLETE and t.value is not None and math.isfinite(t.value)
        rows.append([to_unit(t.params[n], dist) for n, dist in space.items()])
        feasible = ok and t.user_attrs.get("feasible", True)
        values.append(float(t.value) if feasible and t.value is not None else math.nan)
        pending.append(t.state == TrialState.RUNNING)
    y = np.array(values, dtype=float)
    good = np.isfinite(y)
    if good.any():
        worst, mean = float(y[good].max()), float(y[good].mean())
        y = np.where(good, y, np.where(pending, mean, worst))
    return np.array(rows, dtype=float).reshape(len(rows), len(space)), y, np.array(pending, dtype=bool)


class EIPlusSampler(optuna.samplers.BaseSampler):
    """Optuna sampler: GP with the squared-exponential kernel and expected-improvement-plus.

    Parameters
    ----------
    seed
        Seed of the proposals' Generators (with the trial number).
    n_startup_trials
        Trials drawn at random (uniform on the unit cube) before the GP proposes.
    exploration_ratio
        t_sigma of EI-plus (MATLAB's ExplorationRatio, default 0.5).
    """

    def __init__(self, seed: int = 0, n_startup_trials: int = 5, exploration_ratio: float = 0.5):
        self.seed, self.n_startup_trials, self.exploration_ratio = seed, n_startup_trials, exploration_ratio
        self.last_info: dict[str, float] = {}
        self._read: tuple[int, list[FrozenTrial]] | None = None  # the trials read for the trial being asked

    def _trials(self, study: optuna.Study, trial: FrozenTrial) -> list[FrozenTrial]:
        """The study's trials, read once per asked trial (each read is a storage query)."""
        if self._read is None or self._read[0] != trial.number:
            self._read = (trial.number, study.get_trials(deepcopy=False))
        return self._read[1]

    def _rng(self, trial: FrozenTrial) -> np.random.Generator:
        return np.random.default_rng([self.seed, trial.number])

    def infer_relative_search_space(self, study: optuna.Study, trial: FrozenTrial) -> Space:
        """The numeric parameters every complete trial has, with the same distribution, sorted by name."""
        space = intersection_search_space(self._trials(study, trial))
        return {n: d for n, d in space.items() if isinstance(d, (FloatDistribution, IntDistribution))}

    def sample_relative(self, study: optuna.Study, trial: FrozenTrial, search_space: Space) -> dict[str, Any]:
        """The EI-plus proposal once there are ``n_startup_trials`` finished trials; ``{}`` before."""
        if not search_space:
            return {}
        trials = self._trials(study, trial)
        if sum(t.state.is_finished() for t in trials) < self.n_startup_trials:
            return {}
        X, y, pending = training_data(trials, search_space)
        if (~pending).sum() < 2 or not np.all(np.isfinite(y)):
            return {}
        y_fit = np.minimum(y, tukey_fence(y))  # blow-ups clipped to the Tukey fence, not fitted
        gp = SEProcess(X, y_fit, seed=self.seed)
        best = float(np.min(y_fit[~pending]))
        x, self.last_info = propose(gp, best, self._rng(trial), exploration_ratio=self.exploration_ratio)
        params = {n: from_unit(u, d) for (n, d), u in zip(search_space.items(), x)}
        if any(t.params == params for t in trials if t.number != trial.number):
            self.last_info = {**self.last_info, "duplicate": 1.0}  # flown already: explore instead
            params = {}
        study._storage.set_trial_user_attr(trial._trial_id, "eiplus", self.last_info)
        return params

    def sample_independent(self, study: optuna.Study, trial: FrozenTrial, param_name: str,
                           param_distribution: BaseDistribution) -> Any:  # fmt: skip
        """Uniform on the span (log spans log-uniform, integers each step equally likely), from the trial's own
        Generator."""
        rng = _param_rng(self.seed, trial, param_name)
        d = param_distribution
        if isinstance(d, IntDistribution) and not d.log:
            return int(d.low + d.step * rng.integers(0, (d.high - d.low) // d.step + 1))
        return from_unit(float(rng.random()), d)


class ThesisRandomSampler(optuna.samplers.BaseSampler):
    """The training draws of §7.1: integers round(rand * span) + low (Eq. 7.4), reals 10^(rand * decades + low) (Eq. 7.5).

    Each value is drawn from a Generator seeded by ``seed``, the trial number and the parameter's name.
    """

    def __init__(self, seed: int = 0):
        self.seed = seed

    def infer_relative_search_space(self, study: optuna.Study, trial: FrozenTrial) -> Space:
        """Nothing is sampled jointly."""
        return {}

    def sample_relative(self, study: optuna.Study, trial: FrozenTrial, search_space: Space) -> dict[str, Any]:
        """Nothing is sampled jointly."""
        return {}

    def sample_independent(self, study: optuna.Study, trial: FrozenTrial, param_name: str,
                           param_distribution: BaseDistribution) -> Any:  # fmt: skip
        """One draw of Eq. 7.4 (integers: low + round(rand * span), in steps) or Eq. 7.5 (log-uniform reals;
        uniform if not log): :func:`from_unit` of one uniform number."""
        return from_unit(float(_param_rng(self.seed, trial, param_name).random()), param_distribution)

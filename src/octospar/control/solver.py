"""A Gauss-Newton SQP for least-squares OCPs with box bounds, on CasADi.

The MPCs' costs are sums of squares, J(u) = ||r(u, p)||^2, of a residual built from the one
symbolic model. Each iteration linearises r (the residual and its Jacobian come from one
compiled CasADi function), solves the box-constrained QP
    min_d  1/2 d^T (J^T J) d + (J^T r)^T d   s.t.  lb - u <= d <= ub - u
with CasADi's ``qrqp``, and takes the step with a backtracking line search on J. Both native
functions are called through preallocated buffers (:class:`~octospar.model.codegen.FastFunction`),
so a solve of the thesis's OCPs costs tens of microseconds per iteration.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from octospar.model.codegen import FastFunction, content_key, dense_outputs, native


@dataclass
class SolveInfo:
    """What one solve did: ``status`` is ``ok``, ``max_iter``, ``qp_failed`` or ``nonfinite``.

    The solve time is measured and reported but never changes what the controller does, so a
    flight is the same on a loaded machine as on an idle one; a computation delay, if wanted,
    is modelled by the loop (``loop.computation_delay_s``).
    """

    status: str
    iterations: int
    cost: float
    solve_time_s: float

    @property
    def success(self) -> bool:
        """True when the returned plan came from this solve."""
        return self.status in ("ok", "max_iter")


#: per process, by what a residual computes and how it is built (compiled, expanded): the solver's functions,
#: each as built, with dense outputs, and the latter's native form (:func:`~octospar.model.codegen.native`);
#: the oldest of more than :data:`KEEP_BUILT` are dropped (an attitude OCP's take about 2.5 MB)
_BUILT: dict[tuple[str, bool, bool], dict[str, tuple[ca.Function, ca.Function, tuple[ca.Function, bool]]]] = {}
KEEP_BUILT = 16


def _functions(residual: ca.Function, expand: bool) -> dict[str, ca.Function]:
    """The linearisation ``rj`` (with what the QP needs: bounds on the step, and the convergence test's
    terms), the QP ``qp`` on the step, the line-search trial ``line`` and the residual ``r``."""
    u, p = residual.mx_in()
    n = u.shape[0]
    name = residual.name()
    r = residual(u, p)
    J = ca.jacobian(r, u)
    H, g = ca.mtimes(J.T, J), ca.mtimes(J.T, r)
    lo, hi, d, step = ca.MX.sym("lb", n), ca.MX.sym("ub", n), ca.MX.sym("d", n), ca.MX.sym("step")
    flat = (lambda f: f.expand()) if expand else (lambda f: f)  # noqa: E731
    rj = flat(ca.Function(f"{name}_rj", [u, p, lo, hi], [r, H, g, lo - u, hi - u, ca.mmax(ca.fabs(g)),
                                                           ca.mmax(ca.diag(H))]))  # fmt: skip
    qp = ca.conic(f"{name}_qp", "qrqp", {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity(0, n)},
                  {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False})  # fmt: skip
    # a line-search trial: the clipped point u + step d, its residual and the largest step entry
    trial = ca.fmin(ca.fmax(u + step * d, lo), hi)
    line = flat(ca.Function(f"{name}_line", [u, d, step, lo, hi, p],
                            [trial, residual(trial, p), ca.mmax(ca.fabs(step * d))]))  # fmt: skip
    return {"rj": rj, "qp": qp, "line": line, "r": flat(ca.Function(f"{name}_r", [u, p], [r]))}


class GaussNewtonSQP:
    """Minimise ||r(u, p)||^2 over lb <= u <= ub.

    Parameters
    ----------
    residual
        CasADi function (u, p) -> r.
    lb, ub
        Bounds on u.
    max_iter, tol
        Iteration limit and step tolerance (infinity norm).
    compiled
        Compile the residual/Jacobian function to C.
    expand
        Flatten the functions into one scalar expression graph (fast for small OCPs); a long horizon
        of calls to one step function compiles far smaller code unexpanded.
    """

    def __init__(self, residual: ca.Function, lb: np.ndarray, ub: np.ndarray, *, max_iter: int = 5,
                 tol: float = 1e-6, compiled: bool = True, expand: bool = True):  # fmt: skip
        self.n = residual.size1_in(0)
        key = (content_key(residual), compiled, expand)
        if key not in _BUILT:  # a new flight with new weights (runtime parameters) builds and hashes nothing
            dense = {k: (fn, dense_outputs(fn)) for k, fn in _functions(residual, expand).items()}
            _BUILT[key] = {k: (fn, d, native(d, compiled and k != "qp", "mpc")) for k, (fn, d) in dense.items()}
            while len(_BUILT) > KEEP_BUILT:  # a study over horizons builds a new solver for each
                del _BUILT[next(iter(_BUILT))]
        built = _BUILT[key]
        fast = lambda k, shared=None: FastFunction(built[k][1], native_fn=built[k][2], shared=shared)  # noqa: E731
        self._rj = fast("rj")
        out = self._rj.outputs  # the QP reads H, g and the step bounds where the linearisation wrote them
        self._qp = fast("qp", {0: out[1], 1: out[2], 5: out[3], 6: out[4]})
        self._line = fast("line", {1: self._qp.outputs[0]})
        self._r = fast("r")
        #: the CasADi functions behind the solve (before compilation), e.g. to generate standalone C from them
        self.functions = {k: built[k][0] for k in ("rj", "qp", "line")}
        self.lb, self.ub = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
        self.max_iter, self.tol = max_iter, tol

    def cost(self, u: np.ndarray, p: np.ndarray) -> float:
        """J(u) = ||r(u, p)||^2."""
        (r,) = self._r(u, p)
        return float(r @ r)

    def solve(self, u0: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, SolveInfo]:
        """Solve from the initial guess ``u0`` (clipped into the bounds)."""
        t0 = time.perf_counter()
        lb, ub = self.lb, self.ub
        u = np.minimum(np.maximum(np.asarray(u0, dtype=float), lb), ub)
        status, it = "max_iter", 0
        r, H, g, _, _, gmax, hmax = self._rj(u, p, lb, ub)
        cost = float(r @ r)
        for it in range(1, self.max_iter + 1):  # noqa: B007  (it is reported after the loop)
            if not math.isfinite(cost):  # a non-finite Jacobian shows as a non-finite QP step below
                status = "nonfinite"
                break
            if gmax[0] < 0.1 * self.tol * max(hmax[0], 1e-300):
                status = "ok"  # the Newton step would be far below tol: converged (and QPs with g ~ 0 are slow)
                break
            d = self._qp.trigger()[0]  # reads H, g and the bounds in place
            if not math.isfinite(d.sum()):
                status = "qp_failed"
                break
            step, new = 1.0, np.inf
            while step > 1e-3:
                trial, r_trial, step_max = self._line(u, None, step, lb, ub, p)
                new = float(r_trial @ r_trial)
                if new <= cost:
                    break
                step *= 0.5
            if not new <= cost:
                status = "ok"  # no descent along the GN direction: converged to working precision
                break
            u = trial.copy()
            if step_max[0] < self.tol or it == self.max_iter:  # the line search's cost is the new cost:
                cost = new  # no linearisation that nothing would use
                status = "ok" if step_max[0] < self.tol else "max_iter"
                break
            r, H, g, _, _, gmax, hmax = self._rj(u, p, lb, ub)
            cost = float(r @ r)
        return u, SolveInfo(status, it, cost, time.perf_counter() - t0)

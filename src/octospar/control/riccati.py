"""The pose OCP with all moves free, solved by a structured Riccati recursion in C (``pose_mpc.solver: riccati``).

One real-time iteration (RTI) of Gauss-Newton SQP is one call of a C function: the step's Jacobians
(CasADi-generated from the one rigid-body model) at the last plan's predicted states, shifted (multiple
shooting; the first solve rolls out its guess), a backward Riccati recursion that exploits the step's
structure (``pose_rti.c``) inside a primal-dual active-set method for the input bounds, and the forward
pass. The dead time's known commands are applied before the OCP, so the OCP's state is [x (13), f (8),
u_prev (8)]; the QP carries the rotor forces as their wrench w = CAM f (6 entries, the same lag for every
rotor), so its state has 27 entries. The C source is assembled once per model and horizon, compiled with
gcc and cached on disk beside the other compiled functions.
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import math
import os
import shutil
import tempfile
import time
from importlib import resources
from pathlib import Path

import casadi as ca
import numpy as np

from octospar.control.solver import SolveInfo
from octospar.model.codegen import TARGET_FLAGS, build_library, cache_dir, content_key, content_named
from octospar.model.layout import VectorLayout

_log = logging.getLogger(__name__)
#: per process, by the step's content key, horizon, dead time and rotor count: the loaded library (None: no compiler)
_LIBS: dict[tuple[str, int, int, int], ctypes.CDLL | None] = {}


#: gcc flags of the solver: AVX2 where the CPU has it (13 % faster on this machine's EPYC; its vectors of stages
#: four wide instead of two), never fused multiply-adds, so every build computes the same numbers bit for bit
#: (checked over 300 solves)
CFLAGS: tuple[str, ...] = ("-O3", "-ffp-contract=off", *TARGET_FLAGS)


def step_jacobians(step: ca.Function) -> ca.Function:
    """(x, w, ext) -> (x+, dx+/dx, dx+/dw), dense, from a step function (x, w, ext) -> x+."""
    x, w, ext = ca.SX.sym("x", 13), ca.SX.sym("w", 6), ca.SX.sym("ext", 6)
    xn = step(x, w, ext)
    return ca.Function("lin", [x, w, ext], [xn, ca.densify(ca.jacobian(xn, x)), ca.densify(ca.jacobian(xn, w))])


#: C of each SX operation that a step's Jacobians use, on vectors of stages (GCC's vector extension)
_LANE_OPS = {ca.OP_ADD: "{0} + {1}", ca.OP_SUB: "{0} - {1}", ca.OP_MUL: "{0} * {1}", ca.OP_DIV: "{0} / {1}",
             ca.OP_NEG: "-{0}", ca.OP_SQ: "{0} * {0}", ca.OP_TWICE: "bc(2.) * {0}"}  # fmt: skip


def lanes_source(fn: ca.Function) -> str:
    """``fn`` (an SX function of dense inputs and outputs) as the C function ``lin_lanes(in..., out...)`` on
    vectors (``vd`` and the broadcast ``bc``, defined by ``pose_rti.c``): lane l of every argument is one evaluation, so a vector of
    stages is linearised in one pass. The operations are CasADi's own, one for one in its order, so each lane
    is the scalar function's result bit for bit.

    Raises
    ------
    ValueError
        A sparse argument, or an operation (or a non-finite constant) it does not translate; the step
        uses only arithmetic, and :func:`c_source` falls back to the scalar function lane by lane.
    """
    for k, sp in [
        *((k, fn.sparsity_in(k)) for k in range(fn.n_in())),
        *((k, fn.sparsity_out(k)) for k in range(fn.n_out())),
    ]:
        if not sp.is_dense():
            raise ValueError(f"{fn.name()}: argument {k} is sparse; the vector form wants dense ones")
    args = [f"const vd* i{k}" for k in range(fn.n_in())] + [f"vd* o{k}" for k in range(fn.n_out())]
    lines = [f"static void lin_lanes({', '.join(args)}) {{", f"  vd w[{max(fn.sz_w(), 1)}];"]
    for k in range(fn.n_instructions()):
        op, o, i = fn.instruction_id(k), fn.instruction_output(k), fn.instruction_input(k)
        if op == ca.OP_INPUT:
            lines.append(f"  w[{o[0]}] = i{i[0]}[{i[1]}];")
        elif op == ca.OP_OUTPUT:
            lines.append(f"  o{o[0]}[{o[1]}] = w[{i[0]}];")
        elif op == ca.OP_CONST and math.isfinite(fn.instruction_constant(k)):
            lines.append(f"  w[{o[0]}] = bc({fn.instruction_constant(k)!r});")
        elif op in _LANE_OPS:
            lines.append(f"  w[{o[0]}] = " + _LANE_OPS[op].format(*(f"w[{j}]" for j in i)) + ";")
        else:
            raise ValueError(f"{fn.name()}: operation {op} (or its constant) has no vector form")
    return "\n".join([*lines, "}", ""])


def exact_zeros(lin: ca.Function) -> list[int]:
    """For each column i of T = [dx+/dx | dx+/dw] (19), the bits l set where T[l][i] is not the constant zero in
    :func:`step_jacobians`'s expressions (the C leaves the others' terms out: they would add exact zeros)."""
    _, jx, jw = lin(*(ca.SX.sym(f"a{i}", lin.sparsity_in(i)) for i in range(lin.n_in())))
    T = ca.horzcat(jx, jw)
    return [sum(1 << row for row in range(T.size1()) if not T[row, col].is_zero()) for col in range(T.size2())]


def c_source(lin: ca.Function, N: int, NP: int, delay: int, n_rotors: int) -> str:
    """The whole RTI step as one C translation unit: the generated Jacobians, ``pose_rti.c``, and the Jacobians
    again on vectors of stages (:func:`lanes_source`; where it cannot translate them, ``pose_rti.c``'s loop
    over the lanes with the scalar function)."""
    named = content_named(lin, "octo_lin")
    name = named.name()
    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        gen.add(named)
        gen.generate(tmp + os.sep)
        generated = Path(tmp, f"{name}.c").read_text()
    head = (f"#include <math.h>\n#define N {N}\n#define NP {NP}\n#define D {delay}\n#define NR {n_rotors}\n#define LIN {name}\n"
            f"#define LIN_SZ_IW {named.sz_iw()}\n#define LIN_SZ_W {named.sz_w()}\n"
            f"#define TCOL {{{', '.join(map(str, exact_zeros(named)))}}}\n")  # fmt: skip
    try:
        lanes = lanes_source(named)
    except ValueError:
        head, lanes = head + "#define LIN_LANES_SCALAR\n", ""
    solver = resources.files("octospar.control").joinpath("pose_rti.c").read_text()
    return generated + "\n" + head + solver + "\n" + lanes


def compile_source(source: str) -> ctypes.CDLL | None:
    """Compile (once, cached by content and flags) and load; None without a working C compiler."""
    key = hashlib.sha1((source + " ".join(CFLAGS)).encode()).hexdigest()[:16]
    lib = cache_dir("mpc") / f"pose_rti_{key}.so"
    if not lib.exists():
        cc = shutil.which("gcc") or shutil.which("cc")
        if cc is None:
            return None
        with tempfile.TemporaryDirectory(dir=lib.parent) as tmp:
            c_file = Path(tmp, "pose_rti.c")
            c_file.write_text(source)
            error = build_library(cc, c_file, Path(tmp, lib.name), lib, CFLAGS, ("-lm",))
            if error is not None:
                _log.warning(f"{cc} could not compile the pose RTI: {error}")
                return None
    return ctypes.CDLL(str(lib))


_D = ctypes.POINTER(ctypes.c_double)
#: pose_rti_solve's last argument: start from the last solve (the first iteration) or from the iterate
_WARM, _COLD = ctypes.c_int(1), ctypes.c_int(0)


class RiccatiRTI:
    """Real-time iterations of the pose OCP with N free moves, in C.

    Parameters
    ----------
    step
        CasADi function (x, w, ext) -> x+: one prediction step of the rigid body under the body wrench
        w of the rotors [N, N m] and the external wrench ext (world force, body torque).
    layout
        The OCP parameter vector's layout (:func:`~octospar.control.pose.parameter_layout`).
    N, delay
        Moves (= prediction steps) and dead time [samples].
    cam
        Control allocation matrix (6, n_rotors).
    lag
        exp(-T_s / tau): the rotor lag over one step.
    lb, ub
        Per-move bounds, tiled over the N moves (n_rotors N,) [N].
    max_iter
        Real-time iterations per solve (1: RTI).
    max_pass
        Active-set passes (Riccati recursions) per iteration at most.

    Raises
    ------
    RuntimeError
        When no C compiler can build the solver.
    """

    def __init__(self, step: ca.Function, layout: VectorLayout, N: int, delay: int, cam: np.ndarray, lag: float,
                 lb: np.ndarray, ub: np.ndarray, *, max_iter: int = 1, max_pass: int = 20):  # fmt: skip
        self.n, self.N, self.delay, self.layout = cam.shape[1], N, delay, layout
        key = (content_key(step), N, delay, self.n)
        if key not in _LIBS:  # a new flight of the same model and horizon generates and compiles nothing
            _LIBS[key] = compile_source(c_source(step_jacobians(step), N, N, delay, self.n))
        lib = _LIBS[key]
        if lib is None:
            raise RuntimeError("the pose NMPC's Riccati solver needs a C compiler (gcc or cc)")
        self._fn, self._solve = lib.pose_rti, lib.pose_rti_solve
        self._fn.restype = self._solve.restype = ctypes.c_int
        self.lb, self.ub = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
        self.max_iter, self.max_pass, self.lag = max_iter, max_pass, float(lag)
        self.passes: list[int] = []
        self.cam = np.ascontiguousarray(cam, dtype=float)
        self._U = np.zeros(self.n * N)
        self._active = np.zeros((N, self.n), dtype=np.int32)
        self._act = np.zeros((N, self.n), dtype=np.int32)
        self._info = np.zeros(3)
        self._states = np.full((N + 1, 13), np.nan)
        self._X = np.zeros((N + 1, 13))
        self._p = np.zeros(layout.size)
        self._lb, self._ub = np.zeros(self.n), np.zeros(self.n)
        s = layout.slices
        ptr = lambda a, sl=slice(None): ctypes.cast(a[sl].ctypes.data, _D)  # noqa: E731  (views share memory)
        self._args = [ptr(self._p, s[k]) for k in ("x", "f", "pending", "u_last", "wrench_ext", "ref", "u_ff",
                                                    "sqrt_Q")]  # fmt: skip
        ints = lambda a: ctypes.cast(a.ctypes.data, ctypes.POINTER(ctypes.c_int))  # noqa: E731
        self._ptrs = (ptr(self._lb), ptr(self._ub), ptr(self.cam))
        self._out = (ptr(self._U), ptr(self._info))
        self._iterated = (ptr(self._X), ints(self._act))  # iterate()'s states and active set
        self._warm = (ptr(self._states), ints(self._active))  # solve()'s: shifted in place by the C
        self._r, self._rr = s["sqrt_R"].start, s["sqrt_R_d"].start
        self._loaded: tuple[tuple, tuple] = ((), ())  # _load's arguments, and what they were built from

    @property
    def active(self) -> np.ndarray:
        """The active set of the last solve (N, n): -1 on the lower bound, 1 on the upper, 0 free (the C's own
        buffer, which the next solve shifts in place)."""
        return self._active

    @property
    def states(self) -> np.ndarray:
        """The predicted states ((N + 1), 13) of the last plan, NaN before the first solve and after a failed one
        (the C's own buffer, which the next solve shifts in place)."""
        return self._states

    def reset(self) -> None:
        """Forget the last solve's active set and predicted states (the next solve starts as the first)."""
        self.active[:] = 0
        self.states[:] = np.nan

    def _load(self, p: np.ndarray, U: np.ndarray, X, act) -> tuple:
        """p, the plan U and the first move's bounds copied into the C's buffers; the arguments of ``pose_rti``
        on them, with the states X and the active set act (pointers)."""
        self._p[:] = p
        self._U[:] = U
        self._lb[:], self._ub[:] = self.lb[: self.n], self.ub[: self.n]
        key = (float(p[self._r]), float(p[self._rr]), self.lag, self.max_pass, X, act)
        if key != self._loaded[0]:  # the weights change with a lost rotor only: the same arguments, kept
            r, rr, lag = (ctypes.c_double(v) for v in key[:3])
            max_pass, (Up, info) = ctypes.c_int(self.max_pass), self._out
            self._loaded = key, (*self._args, r, rr, *self._ptrs, lag, max_pass, Up, X, act, info)
        return self._loaded[1]

    def iterate(self, U: np.ndarray, p: np.ndarray, active: np.ndarray | None = None,
                states: np.ndarray | None = None) -> tuple[np.ndarray, float, int, int]:  # fmt: skip
        """One RTI from the plan U, the active set ``active`` (default: all free) and the predicted states
        ``states`` ((N + 1, 13): multiple shooting, the first row unused; default: single shooting, along
        the rollout of U).

        Returns the new plan, the cost at the linearisation point, the active-set passes and the status
        (0 ok, 1 non-finite, 2 a Hessian not positive definite, 3 the active set still changing after
        ``max_pass``: clamped). The solution's active set and predicted states are left in ``self._act``
        and ``self._X``.
        """
        self._act[:] = 0 if active is None else active
        self._X[:] = np.nan if states is None else states
        rc = self._fn(*self._load(p, U, *self._iterated))
        status = 1 if rc else int(self._info[2])
        return self._U.copy(), float(self._info[0]), int(self._info[1]), status

    def solve(self, u0: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, SolveInfo]:
        """Solve from the guess ``u0`` (clipped into the bounds) and the last solve's predicted states and
        active set, shifted (multiple shooting; the first solve shoots from the rollout of ``u0``), the states'
        quaternions' sign that of x0's; the cost is that of the last linearisation point. The warm start and a
        failed iteration's undoing (``pose_rti_solve``) run in C, on :attr:`states` and :attr:`active`."""
        t0 = time.perf_counter()
        args = self._load(p, u0, *self._warm)
        status, cost, it = "max_iter" if self.max_iter > 1 else "ok", math.nan, 0
        for it in range(1, self.max_iter + 1):  # noqa: B007
            rc = self._solve(*args, _WARM if it == 1 else _COLD)
            cost, passes, code = self._info.tolist()
            code = 1 if rc else int(code)
            self.passes.append(int(passes))
            if code in (1, 2):  # the plan, the states (NaN) and the active set as the C left them
                status = "nonfinite" if code == 1 else "qp_failed"
                break
            if code == 3:
                status = "max_iter"  # a feasible plan, clamped, whose active set had not settled
        return self._U.copy(), SolveInfo(status, it, cost, time.perf_counter() - t0)

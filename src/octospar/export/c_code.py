"""Export an MPC's step as standalone C: the CasADi-generated functions, a driver, a header, an example.

The controllers are built by their own constructors (:class:`~octospar.control.cascade.CascadeController`,
:class:`~octospar.control.pose.PoseController`), so the residuals, bounds, initial plans and weights
are the ones octospar flies; the functions their solver calls (``rj``, ``qp``, ``line``) are
generated with :class:`casadi.CodeGenerator`, and the templates of :mod:`octospar.export.templates`
drive them as :class:`~octospar.control.solver.GaussNewtonSQP` does.
"""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
import subprocess
import textwrap
from dataclasses import dataclass, field
from pathlib import Path
from string import Template
from typing import Any

import casadi as ca
import numpy as np

from octospar.control.attitude import PARAMETERS, AttitudeMPC, prediction_step
from octospar.control.cascade import CascadeController
from octospar.control.mpc import RecedingHorizon
from octospar.control.pose import PoseController, rigid_step
from octospar.control.riccati import CFLAGS, RiccatiRTI, c_source, step_jacobians
from octospar.design import vehicle_of
from octospar.errors import InputError
from octospar.export import attitude_templates, pose_templates, programs, templates
from octospar.model.layout import VectorLayout
from octospar.model.vehicle import VehicleModel
from octospar.params import Config

CONTROLLERS = ("attitude", "position", "pose")
#: the demo problems of position and pose: hold still at rest, the reference this far ahead [m]
DEMO_OFFSET_M = (0.2, 0.0, 0.0)
#: the attitude demo and benchmark: start tilted this much about x [rad], and again every DEMO_RETILT steps
DEMO_TILT_RAD, DEMO_RETILT = 0.35, 200


@dataclass
class ExportResult:
    """What :func:`export_c` wrote: the folder, the static library (None: not built), the example
    program (its binary when built, else its source) and the public header."""

    dir: Path
    library: Path | None
    example: Path
    header: Path

    def to_dict(self) -> dict[str, str | None]:
        """The paths as strings (``library`` None when not built), ready for JSON."""
        return {"dir": str(self.dir), "library": None if self.library is None else str(self.library),
                "example": str(self.example), "header": str(self.header)}  # fmt: skip


@dataclass
class _Target:
    """One controller as the templates need it."""

    name: str
    title: str
    horizon: RecedingHorizon
    layout: VectorLayout
    layout_name: str
    base_p: np.ndarray
    Np: int
    Ts: float
    unit: str
    input_doc: str
    extra: dict[str, str] = field(default_factory=dict)
    attitude: AttitudeMPC | None = None
    pose: PoseController | None = None


def attitude_plant(config: Config) -> ca.Function:
    """The demo's plant ``(w [rad/s], q, tau [N m]) -> (w, q)``: one forward-Euler step of T_s,att of the
    attitude MPC's own prediction model (Eq. 6.7), the quaternion normalised."""
    w, q, tau = ca.SX.sym("w", 3), ca.SX.sym("q", 4), ca.SX.sym("tau", 3)
    w1, q1 = prediction_step(w, q, tau, config.attitude_mpc.sample_time_s, config.vehicle.inertia_kg_m2)
    return ca.Function("octo_attitude_plant", [w, q, tau], [w1, q1 / ca.norm_2(q1)], ["w", "q", "tau"], ["w1", "q1"])


def _target(controller: str, config: Config, vehicle: VehicleModel) -> _Target:
    """Build the controller as octospar flies it (uncompiled: only its CasADi functions are wanted)."""
    cfg = dataclasses.replace(config, simulation=dataclasses.replace(config.simulation, compiled=False))
    demo_doc = f"at rest and level, the reference {DEMO_OFFSET_M[0]:g} m ahead in x"
    if controller == "pose":
        s = cfg.pose_mpc
        c = PoseController((config if s.solver == "riccati" else cfg).belief(), vehicle, s.sample_time_s)
        hover = c.P @ np.array([0.0, 0.0, cfg.vehicle.hover_force_N, 0.0, 0.0, 0.0])
        demo = c.layout.pack(c._p.copy(), x=np.r_[np.zeros(9), 1.0, 0.0, 0.0, 0.0], f=c.f_model,
                             pending=np.ravel(c.pending), u_last=c.command, ref=_demo_reference(s.Np, 12),
                             u_ff=np.tile(hover, s.Np))  # fmt: skip
        note = f"; f <- a f + (1 - a) u_acting, a = {c.a!r}; {c.delay} samples of dead time"
        return _Target("pose", "full-pose NMPC", c.horizon, c.layout, "pose.parameter_layout", c._p, s.Np,
                       s.sample_time_s, "[N]", f"rotor force commands [N] ({vehicle.n_rotors} rotors)",
                       {"demo_p": _array(demo), "demo_doc": demo_doc, "p_note": note}, pose=c)  # fmt: skip
    cascade = CascadeController(cfg.belief(), vehicle, cfg.attitude_mpc.sample_time_s)
    if controller == "attitude":
        a = cascade.att
        return _Target("attitude", "attitude NMPC", a.horizon, PARAMETERS, "attitude.PARAMETERS", a._p,
                       a.settings.Np, a.settings.sample_time_s, "[N m]", "torque (body) [N m]", attitude=a)  # fmt: skip
    pos, s2 = cascade.pos, cfg.position_mpc
    ff = np.tile(cascade.bounds.hover_force_N, s2.Np) if cascade.feedforward else 0.0
    demo = pos.layout.pack(pos._p.copy(), q=[1.0, 0.0, 0.0, 0.0], m1=pos.m1, m2=pos.m2, u_last=pos.u_last,
                           ref=_demo_reference(s2.Np), u_ff=ff)  # fmt: skip
    c2 = pos.coef
    note = f"; after each solve m2 <- m1, m1 <- b0 u + a1 m1 + a2 m2, (b0, a1, a2) = ({c2.b0!r}, {c2.a1!r}, {c2.a2!r})"
    return _Target("position", "position NMPC", pos.horizon, pos.layout, "position.parameter_layout", pos._p,
                   s2.Np, s2.sample_time_s, "[N]", "body force [N]",
                   {"demo_p": _array(demo), "demo_doc": demo_doc, "p_note": note})  # fmt: skip


def _demo_reference(Np: int, width: int = 6) -> np.ndarray:
    """[v_ref, p_ref] of the demo problems over the horizon: still, DEMO_OFFSET_M ahead; ``width`` 12: the pose
    NMPC's, [v_ref, p_ref, w_ref, q_ref[1:4]], level."""
    return np.tile(np.r_[0.0, 0.0, 0.0, DEMO_OFFSET_M, np.zeros(width - 6)], Np)


def _num(x: float) -> str:
    """A C literal that reads back as exactly ``x``."""
    x = float(x)
    return ("INFINITY" if x > 0 else "-INFINITY") if math.isinf(x) else "NAN" if math.isnan(x) else repr(x)


def _array(values: Any) -> str:
    """The entries of ``values`` as the body of a C array initialiser."""
    text = ", ".join(_num(v) for v in np.ravel(values))
    return textwrap.fill(text, 110, initial_indent="  ", subsequent_indent="  ", break_on_hyphens=False) + "\n"


def _dense(fn: ca.Function) -> ca.Function:
    """``fn`` with dense outputs (as octospar's FastFunction calls it)."""
    ins: list[Any] = fn.sx_in() if fn.is_a("SXFunction") else fn.mx_in()
    return ca.Function(fn.name(), ins, [ca.densify(o) for o in fn.call(ins)], fn.name_in(), fn.name_out())


def _generate(t: _Target, config: Config, prefix: str, out: Path) -> list[ca.Function]:
    """Write ``<prefix>_casadi.c/.h`` with rj, qp, line (and the attitude demo's plant); returns rj, qp, line."""
    f = t.horizon.solver.functions
    fns = [_dense(f["rj"]), f["qp"], _dense(f["line"])]
    gen = ca.CodeGenerator(f"{prefix}_casadi.c", {"with_header": True})
    for fn in fns + ([attitude_plant(config)] if t.attitude is not None else []):
        gen.add(fn)
    gen.generate(str(out) + os.sep)
    return fns


def _offsets(t: _Target, U: str) -> tuple[list[tuple[str, int, int, str]], str]:
    """The parameter vector's parts (name, offset, length, note) and their C #defines."""
    notes = templates.NOTES[t.name]
    rows = [(name, s.start, s.stop - s.start, notes.get(name, name)) for name, s in t.layout.slices.items()]
    offsets = "\n".join(f"#define {U}_P_{n.upper()} {i} /* {note} */\n#define {U}_P_{n.upper()}_LEN {k}"
                        for n, i, k, note in rows)  # fmt: skip
    return rows, offsets


def _values(t: _Target, prefix: str, fns: list[ca.Function]) -> dict[str, Any]:
    """Everything the templates substitute."""
    U, solver, a = prefix.upper(), t.horizon.solver, t.attitude
    rows, offsets = _offsets(t, U)
    v: dict[str, Any] = dict(
        c=t.name, P=prefix, U=U, title=t.title, Np=t.Np, Nc=t.horizon.Nc, Ts=_num(t.Ts), max_iter=solver.max_iter,
        tol=_num(solver.tol), nu=t.horizon.nu, nz=solver.n, np=t.layout.size, nr=fns[0].size1_out(0),
        input_doc=t.input_doc, unit=t.unit, layout=t.layout_name, offsets=offsets, qp_n_in=fns[1].n_in(),
        rj=fns[0].name(), qp=fns[1].name(), line=fns[2].name(), lb=_array(solver.lb[: t.horizon.nu]).strip(),
        ub=_array(solver.ub[: t.horizon.nu]).strip(), plan=_array(t.horizon.plan), p0=_array(t.base_p),
        table="\n".join(f"| `{n}` | {i} | {k} | {note} |" for n, i, k, note in rows),
        cflags="-O2", objs=f"{prefix}_casadi.o {prefix}.o", deps=f"{prefix}_casadi.h",
        **{k: max(getattr(fn, k)() for fn in fns) for k in ("sz_arg", "sz_res", "sz_iw", "sz_w")},
        fields="", api="", init="", init_doc="", driver_doc="", plant_doc="", api_doc="", include="",
        in_doc=f"p[{t.layout.size}]", out_doc=f"u[{t.horizon.nu}] {t.unit}",
        p_doc="The caller packs p before every solve, as octospar's controller does" + t.extra.get("p_note", "") + ".",
    )  # fmt: skip
    v.update(t.extra)
    if a is not None:
        s, k = a.settings, a.coef
        init = Template(attitude_templates.INIT).substitute(
            Q_w=_num(s.Q_w), Q_q=_num(s.Q_q), R=_num(s.R), R_d=_num(s.R_d)
        )
        v.update(attitude_templates.VALUES, init=init, tilt=_num(DEMO_TILT_RAD), retilt=DEMO_RETILT, b0=_num(k.b0),
                 a1=_num(k.a1), a2=_num(k.a2))  # fmt: skip
    return v


def _riccati_source(c: PoseController) -> str:
    """The C translation unit octospar itself compiles for ``c``'s Riccati RTI."""
    solver, s = c.horizon.solver, c.settings
    assert isinstance(solver, RiccatiRTI)
    lin = step_jacobians(rigid_step(c.config, c.vehicle, s.sample_time_s))
    return c_source(lin, solver.N, solver.N, solver.delay, solver.n)


def _riccati_values(t: _Target, prefix: str) -> dict[str, Any]:
    """What the pose RTI's templates (and the shared example and Makefile) substitute."""
    solver, U = t.horizon.solver, prefix.upper()
    assert isinstance(solver, RiccatiRTI)
    return dict(t.extra, c=t.name, P=prefix, U=U, title=t.title, unit=t.unit, include="", np=t.layout.size,
                in_doc=f"p[{t.layout.size}]", out_doc=f"u[{solver.n}] {t.unit}", offsets=_offsets(t, U)[1],
                Ts=_num(t.Ts), N=solver.N, NR=solver.n, max_iter=solver.max_iter, max_pass=solver.max_pass,
                lag=_num(solver.lag), cam=_array(solver.cam).strip(), lb=_array(solver.lb[: solver.n]).strip(),
                ub=_array(solver.ub[: solver.n]).strip(), plan=_array(t.horizon.plan).strip(),
                cflags=" ".join(CFLAGS), objs=f"{prefix}_rti.o {prefix}.o", deps="")  # fmt: skip


def _build(out: Path) -> bool:
    """``make`` in ``out`` when make and a C compiler are on PATH; raises with the log when it fails."""
    if shutil.which("make") is None or shutil.which(os.environ.get("CC", "cc")) is None:
        return False
    proc = subprocess.run(["make", "-C", str(out)], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"make in {out} failed:\n{proc.stdout[-2000:]}{proc.stderr[-4000:]}")
    return True


def export_c(controller: str, config: Config, out: Path, *, vehicle: VehicleModel | None = None,
             build: bool = True) -> ExportResult:  # fmt: skip
    """Write an MPC as standalone C into ``out`` and build it.

    Parameters
    ----------
    controller
        ``attitude`` (the step of :class:`~octospar.control.attitude.AttitudeMPC`: torques [N m]),
        ``position`` (the OCP solve of :class:`~octospar.control.position.PositionMPC`: body forces [N])
        or ``pose`` (that of :class:`~octospar.control.pose.PoseController`: rotor forces [N]).
    config
        Settings (N_p, N_c, T_s [s], weights, bounds, inertia [kg m^2], rotor model) compiled in.
    out
        Folder to write (created if missing; files there of the same names are replaced).
    vehicle
        The vehicle the bounds are derived for; by default the one the design finds for ``config``.
    build
        Run ``make`` there (skipped when ``make`` or ``cc`` is not on PATH).

    Returns
    -------
    ExportResult
        The folder, the static library (None when not built), the example and the header.

    Raises
    ------
    InputError
        An unknown ``controller`` or a folder that cannot be created.
    """
    if controller not in CONTROLLERS:
        raise InputError(f"unknown controller {controller!r}; choose one of: {', '.join(CONTROLLERS)}", "controller")
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{out}: cannot create the folder ({exc.strerror})", "out") from None
    t = _target(controller, config, vehicle_of(config) if vehicle is None else vehicle)
    prefix = f"octo_{controller}"
    header = out / f"octospar_{controller}.h"
    solve_example = programs.EXAMPLE.replace("${specific}", programs.SOLVE_EXAMPLE)
    if t.pose is not None and isinstance(t.horizon.solver, RiccatiRTI):  # the solver octospar flies, its own C
        v = _riccati_values(t, prefix)
        (out / "octo_pose_rti.c").write_text(_riccati_source(t.pose), encoding="utf-8")
        texts = {header.name: pose_templates.HEADER, f"{prefix}.c": pose_templates.DRIVER, "example.c": solve_example,
                 "Makefile": programs.MAKEFILE, "README.md": pose_templates.README}  # fmt: skip
    else:
        v = _values(t, prefix, _generate(t, config, prefix, out))
        own = attitude_templates if t.attitude is not None else None
        texts = {header.name: templates.HEADER, f"{prefix}.c": templates.DRIVER + (own.DRIVER if own else ""),
                 "example.c": programs.EXAMPLE.replace("${specific}", own.EXAMPLE) if own else solve_example,
                 "Makefile": programs.MAKEFILE, "README.md": programs.README}  # fmt: skip
    for name, text in texts.items():
        (out / name).write_text(Template(text).substitute(v), encoding="utf-8")
    built = build and _build(out)
    return ExportResult(out, out / f"lib{prefix}.a" if built else None, out / ("example" if built else "example.c"),
                        header)  # fmt: skip

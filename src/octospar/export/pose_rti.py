"""Export the pose NMPC's Riccati RTI (``pose_mpc.solver: riccati``) as standalone C.

The folder holds the very C that octospar compiles and calls (:func:`octospar.control.riccati.c_source`:
the CasADi-generated step Jacobians and ``pose_rti.c``), a driver that keeps the receding horizon's
memory (plan, predicted states, active set) as :class:`~octospar.control.riccati.RiccatiRTI` and
:class:`~octospar.control.mpc.RecedingHorizon` do, a header, an example (demo, ``--stdin`` replay,
``--bench N``) and a Makefile that compiles with octospar's own flags, so the two agree bit for bit.
"""

from __future__ import annotations

from pathlib import Path
from string import Template
from typing import Any

import numpy as np

from octospar.control.pose import PoseController, rigid_step
from octospar.control.riccati import CFLAGS, RiccatiRTI, c_source, step_jacobians
from octospar.export import pose_templates


def write(controller: PoseController, out: Path, values: dict[str, Any]) -> list[str]:
    """Write the pose RTI folder for ``controller`` (built with the Riccati solver) into ``out``.

    Parameters
    ----------
    controller
        The pose NMPC as octospar flies it.
    out
        The folder.
    values
        Substitutions shared with the other exports (``demo_p``, ``demo_doc``, ``p_note``, ``offsets``...).

    Returns
    -------
    list of str
        The names of the files written.
    """
    solver = controller.horizon.solver
    assert isinstance(solver, RiccatiRTI)
    s, cfg = controller.settings, controller.config
    source = c_source(step_jacobians(rigid_step(cfg, controller.vehicle, s.sample_time_s)), solver.N, solver.N,
                      solver.delay, solver.n)  # fmt: skip
    lay = controller.layout.slices
    v = dict(values, N=solver.N, NR=solver.n, NX=13, max_iter=solver.max_iter, max_pass=solver.max_pass,
             lag=repr(solver.lag), cam=_array(solver.cam), lb=_array(solver.lb[: solver.n]),
             ub=_array(solver.ub[: solver.n]), plan=_array(controller.horizon.plan), cflags=" ".join(CFLAGS),
             **{f"o_{k}": lay[k].start for k in ("x", "f", "pending", "u_last", "wrench_ext", "ref", "u_ff",
                                                 "sqrt_Q", "sqrt_R", "sqrt_R_d")})  # fmt: skip
    files = {"octo_pose_rti.c": source, "octo_pose.c": pose_templates.DRIVER, "octospar_pose.h": pose_templates.HEADER,
             "example.c": pose_templates.EXAMPLE, "Makefile": pose_templates.MAKEFILE,
             "README.md": pose_templates.README}  # fmt: skip
    for name, text in files.items():
        (out / name).write_text(text if name == "octo_pose_rti.c" else Template(text).substitute(v), encoding="utf-8")
    return list(files)


def _array(values: Any) -> str:
    """Entries as a C initialiser body, each reading back exactly."""
    return ", ".join(repr(float(x)) for x in np.ravel(values))

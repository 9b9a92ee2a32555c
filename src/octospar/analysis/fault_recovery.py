"""The best recovery from a rotor failure that an optimiser finds, for a controller that knows late.

An optimal control problem on the one rigid-body model with the plant's rotor lag (time constant
tau), solved offline by IPOPT. The vehicle hovers level at the origin on the least-norm allocation.
At t = 0 one rotor's force starts to decay to zero, as a failed rotor's does in the plant. The other
rotors keep their hover commands until the controller knows (``detected_after_s``); its new commands
act one dead time later, and may take any value within +-K_F that keeps each rotor's sign (a reversal
takes about 0.45 s in the plant, §3.1.2). The problem minimises the peak distance from the origin
over the horizon and ends at rest. ``max_rotation_deg`` bounds the attitude's rotation from hover,
from ``rotation_grace_s`` after the new commands act. Without that bound the optimum can turn the
vehicle upside down.

What it shows is what is possible. The optimiser's trajectory exists, so a controller with a perfect
model that knows at that time can keep the peak it reports. The problem is not convex, so a better
recovery may exist; "no recovery found" is the optimiser's local verdict, not a proof. There are no
noise, disturbances or model errors. Multiple shooting on an RK4 grid (docs/faults.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from octospar.errors import InputError
from octospar.model import N_STATES, rhs
from octospar.model.vehicle import VehicleModel
from octospar.params import Config

#: weight on the rotation beyond the bound [m^2 per unit of |q_vec|^2]: any excess costs more than a peak
_PENALTY = 10.0
_SOLVED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True)
class Recovery:
    """The best recovery found for one rotor and detection time.

    Attributes
    ----------
    rotor : int
        The rotor lost (1-based).
    detected_after_s : float
        When the controller knows, after the failure [s].
    max_rotation_deg : float or None
        Bound on the attitude's rotation from hover [deg] (None: none).
    peak_m : float or None
        Peak distance from the hover point of the best recovery found [m]; None when none was found
        (``status`` says why).
    peak_time_s : float or None
        When that peak comes, after the failure [s].
    rotation_end_deg, rotation_max_deg : float or None
        The attitude's rotation from hover at the end of the horizon, and its largest [deg].
    status : str
        IPOPT's return status, or ``rotation bound exceeded`` when its best recovery breaks the bound.
    """

    rotor: int
    detected_after_s: float
    max_rotation_deg: float | None
    peak_m: float | None
    peak_time_s: float | None
    rotation_end_deg: float | None
    rotation_max_deg: float | None
    status: str


def best_recovery(config: Config, vehicle: VehicleModel, rotor: int, *, detected_after_s: float,
                  max_rotation_deg: float | None = None, horizon_s: float = 1.2, step_s: float = 0.01,
                  rotation_grace_s: float = 0.1) -> Recovery:  # fmt: skip
    """The least peak position error found after losing ``rotor`` (1-based), known ``detected_after_s`` later.

    Parameters
    ----------
    config
        The vehicle's mass, inertia, drag and gravity; the rotor's time constant and dead time.
    vehicle
        CAM and K_F.
    rotor
        The rotor that fails (1-based).
    detected_after_s
        When the controller knows, after the failure [s]; its commands act one dead time later.
    max_rotation_deg
        Bound on the attitude's rotation from hover [deg], from ``rotation_grace_s`` after the new
        commands act; None: unbounded.
    horizon_s, step_s
        Horizon and grid step [s]; the vehicle must be at rest at the end.
    rotation_grace_s
        How long after the new commands act the rotation bound starts [s].

    Raises
    ------
    InputError
        A rotor index out of range, a negative time, or a grid step that does not fit the horizon.
    """
    n = vehicle.n_rotors
    if not 1 <= rotor <= n:
        raise InputError(f"must be 1..{n} (got {rotor})", "rotor")
    for name, value in (("detected_after_s", detected_after_s), ("rotation_grace_s", rotation_grace_s)):
        if not value >= 0:
            raise InputError(f"must be >= 0 s (got {value!r})", name)
    if not 0 < step_s <= horizon_s / 4:
        raise InputError(f"must be in (0, horizon / 4] (got {step_s!r} for a {horizon_s!r} s horizon)", "step_s")
    v, r = config.vehicle, config.rotor
    V, kf, lost = vehicle.cam, vehicle.K_F_N, rotor - 1
    hover = vehicle.allocate(np.array([0.0, 0.0, v.hover_force_N, 0.0, 0.0, 0.0]))
    sign = np.sign(hover)
    N = int(round(horizon_s / step_s))
    # on a coarse grid the commands act early and the rotation bound starts late (the optimistic side)
    k_free = min(N - 1, math.floor((detected_after_s + r.dead_time_s) / step_s + 1e-9))
    k_rot = math.ceil((detected_after_s + r.dead_time_s + rotation_grace_s) / step_s - 1e-9)

    x, u = ca.SX.sym("x", N_STATES + n), ca.SX.sym("u", n)
    f = x[N_STATES:]
    w = ca.mtimes(ca.DM(V), f)
    kw = dict(mass=v.mass_kg, inertia=v.inertia_kg_m2, drag=v.drag_N_s_m, gravity=v.gravity_m_s2)
    dxdt = ca.Function("dxdt", [x, u], [ca.vertcat(rhs(x[:N_STATES], w[:3], w[3:], **kw),
                                                   (u - f) / r.time_constant_s)])  # fmt: skip
    k1 = dxdt(x, u)
    k2 = dxdt(x + step_s / 2 * k1, u)
    k3 = dxdt(x + step_s / 2 * k2, u)
    k4 = dxdt(x + step_s * k3, u)
    step = ca.Function("rk4", [x, u], [x + step_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])

    # until the new commands act the loss acts alone: simulated, the optimal control problem starts there
    held = np.where(np.arange(n) == lost, 0.0, hover)
    xs = [np.r_[np.zeros(9), 1.0, 0.0, 0.0, 0.0, hover]]
    for _ in range(k_free):
        xs.append(np.asarray(step(xs[-1], held)).ravel())
    before = max(float(s[3:6] @ s[3:6]) for s in xs)  # the peak [m^2] while the loss acts alone
    M = N - k_free
    opti = ca.Opti()
    X, U, peak2 = opti.variable(N_STATES + n, M + 1), opti.variable(n, M), opti.variable()  # peak^2 [m^2]
    opti.subject_to(X[:, 0] == xs[-1])
    sin_half = None if max_rotation_deg is None else float(np.sin(np.radians(max_rotation_deg) / 2))
    keep = [i for i in range(n) if i != lost and sign[i] != 0]
    keep_sign, keep_rows = ca.DM(sign[keep]), [N_STATES + i for i in keep]
    opti.subject_to(peak2 >= before)
    opti.subject_to(U[lost, :] == 0)
    opti.subject_to(opti.bounded(-kf, ca.vec(U), kf))
    over = opti.variable(M)  # how far each node's rotation exceeds the bound (soft, so IPOPT always starts feasible)
    opti.subject_to(over >= 0)
    for k in range(M):
        opti.subject_to(X[:, k + 1] == step(X[:, k], U[:, k]))
        opti.subject_to(keep_sign * X[keep_rows, k + 1] >= 0)  # no reversal
        opti.subject_to(ca.sumsqr(X[3:6, k + 1]) <= peak2)
        if sin_half is not None and k_free + k + 1 >= k_rot:
            opti.subject_to(ca.sumsqr(X[10:13, k + 1]) <= sin_half**2 + over[k])
        else:
            opti.subject_to(over[k] == 0)
    opti.subject_to(X[0:3, M] == 0)  # at rest: no velocity, no rate, forces settled
    opti.subject_to(X[6:9, M] == 0)
    opti.subject_to(X[N_STATES:, M] == U[:, M - 1])
    opti.minimize(peak2 + _PENALTY * ca.sum1(over) + 1e-6 * ca.sumsqr(X[10:13, :]) / M)  # least rotation last
    opti.solver("ipopt", {"print_time": False, "expand": True},
                {"print_level": 0, "sb": "yes", "max_iter": 3000, "tol": 1e-8})  # fmt: skip
    status = "not solved"
    for guess in (xs[0], xs[-1]):  # IPOPT's verdict is local: the hover it left, then where the loss took it
        opti.set_initial(X, np.tile(guess[:, None], (1, M + 1)))
        opti.set_initial(U, np.tile(held[:, None], (1, M)))
        opti.set_initial(peak2, max(before, 1e-4))
        try:
            opti.solve()
        except RuntimeError:
            pass  # the status says why
        status = str(opti.stats().get("return_status", "unknown"))
        if status in _SOLVED and float(np.sum(opti.value(over))) > 1e-6:
            status = "rotation bound exceeded"
        if status in _SOLVED:
            break
    else:
        return Recovery(rotor, detected_after_s, max_rotation_deg, None, None, None, None, status)
    Xs = np.hstack([np.reshape(xs[:-1], (-1, N_STATES + n)).T, np.asarray(opti.value(X))])
    dist = np.linalg.norm(Xs[3:6], axis=0)
    rotation = np.degrees(2 * np.arcsin(np.minimum(1.0, np.linalg.norm(Xs[10:13], axis=0))))
    return Recovery(rotor, detected_after_s, max_rotation_deg, float(dist.max()), float(dist.argmax() * step_s),
                      float(rotation[-1]), float(rotation.max()), status)  # fmt: skip

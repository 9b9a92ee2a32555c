"""The UKF, AKF, wrench-observer and fault-detector steps as CasADi functions (compiled once, called
through buffers).

They compute what the numpy reference code in :mod:`octospar.estimation.ukf`,
:mod:`octospar.estimation.akf`, :mod:`octospar.estimation.wrench` and :mod:`octospar.estimation.fault`
computes, in one native call each. Every number that a
setting can change (weights, Q, R, mass, sample time, ...) is an input, so one compiled
library serves every tuning candidate. The filters fall back to the numpy code when a step
returns non-finite numbers (a covariance that lost definiteness).
"""

from __future__ import annotations

from functools import cache
from typing import Any

import casadi as ca
import numpy as np

from octospar.model.quaternion import rotation

L = 7
#: UKF parameter vector: c, Wm0, Wm_i, Wc0, Wc_i, mass, gravity, drag, dt.
UKF_PARAMS = ("c", "Wm0", "Wmi", "Wc0", "Wci", "mass", "gravity", "drag", "dt")


def _quat_step(w, dt):
    """Matrix M with q (x) exp(w dt / 2) = M q."""
    n = ca.norm_2(w)
    half = 0.5 * n * dt
    s = ca.if_else(n > 1e-12, ca.sin(half) / ca.fmax(n, 1e-300), 0.5 * dt)
    a, b, c, d = ca.cos(half), s * w[0], s * w[1], s * w[2]
    return ca.vertcat(ca.horzcat(a, -b, -c, -d), ca.horzcat(b, a, d, -c), ca.horzcat(c, -d, a, b),
                      ca.horzcat(d, c, -b, a))  # fmt: skip


@cache
def ukf_predict_function() -> ca.Function:
    """(x, P, v, w, F, q_diag, p) -> (x, P): the unscented prediction of :meth:`UKF.predict`."""
    x, P = ca.SX.sym("x", L), ca.SX.sym("P", L, L)
    v, w, F = ca.SX.sym("v", 3), ca.SX.sym("w", 3), ca.SX.sym("F", 3)
    qd, p = ca.SX.sym("q_diag", L), ca.SX.sym("p", len(UKF_PARAMS))
    c, Wm0, Wmi, Wc0, Wci, mass, gravity, drag, dt = (p[i] for i in range(len(UKF_PARAMS)))
    R = ca.chol(c * P)  # upper triangular, R^T R = c P: its rows are the sigma offsets
    M = _quat_step(w, dt)
    points = [x] + [x + R[i, :].T for i in range(L)] + [x - R[i, :].T for i in range(L)]
    Y = []
    for chi in points:
        q = chi[3:]
        acc = ca.mtimes(rotation(q), F) / mass - drag * v / mass - ca.vertcat(0, 0, gravity)
        Y.append(ca.vertcat(chi[:3] + v * dt + 0.5 * dt * dt * acc, ca.mtimes(M, q)))
    mean = Y[0] + Wmi * sum(Y[i] - Y[0] for i in range(1, 2 * L + 1))
    cov = ca.diag(qd)
    for i, y in enumerate(Y):
        e = y - mean
        cov = cov + (Wc0 if i == 0 else Wci) * ca.mtimes(e, e.T)
    mean = ca.vertcat(mean[:3], mean[3:] / ca.norm_2(mean[3:]))
    del Wm0  # the central weight is implied: the sum is taken about Y[0]
    return ca.Function("ukf_predict", [x, P, v, w, F, qd, p], [mean, cov])


@cache
def ukf_update_function() -> ca.Function:
    """(x, P, z, r_diag) -> (x, P, innovation, S, nis): the Kalman update of :meth:`UKF.update`."""
    x, P, z, rd = ca.SX.sym("x", L), ca.SX.sym("P", L, L), ca.SX.sym("z", L), ca.SX.sym("r_diag", L)
    flip = ca.if_else(ca.dot(z[3:], x[3:]) < 0, -1.0, 1.0)
    nu = ca.vertcat(z[:3], flip * z[3:]) - x
    S = P + ca.diag(rd)
    Sinv = ca.inv(S)
    K = ca.mtimes(P, Sinv)
    xn = x + ca.mtimes(K, nu)
    Pn = P - ca.mtimes(ca.mtimes(K, S), K.T)
    Pn = 0.5 * (Pn + Pn.T)
    xn = ca.vertcat(xn[:3], xn[3:] / ca.norm_2(xn[3:]))
    nis = ca.mtimes(ca.mtimes(nu.T, Sinv), nu)
    return ca.Function("ukf_update", [x, P, z, rd], [xn, Pn, nu, S, nis])


@cache
def ukf_step_function() -> ca.Function:
    """(x, P, v, w, F, q_diag, p, z_p, z_q, r_diag, update) -> (x, P, innovation, S, nis): :func:`ukf_predict_function`,
    then, where ``update`` > 0.5, :func:`ukf_update_function` with the measured position z_p and attitude z_q, in
    one function (else x and P are the prediction's, and the innovation, S and nis mean nothing)."""
    x, P = ca.SX.sym("x", L), ca.SX.sym("P", L, L)
    v, w, F = ca.SX.sym("v", 3), ca.SX.sym("w", 3), ca.SX.sym("F", 3)
    qd, p = ca.SX.sym("q_diag", L), ca.SX.sym("p", len(UKF_PARAMS))
    zp, zq, rd, upd = ca.SX.sym("z_p", 3), ca.SX.sym("z_q", 4), ca.SX.sym("r_diag", L), ca.SX.sym("update")
    xp, Pp = ukf_predict_function()(x, P, v, w, F, qd, p)
    xu, Pu, nu, S, nis = ukf_update_function()(xp, Pp, ca.vertcat(zp, zq), rd)
    on = upd > 0.5
    return ca.Function("ukf_step", [x, P, v, w, F, qd, p, zp, zq, rd, upd],
                       [ca.if_else(on, xu, xp), ca.if_else(on, Pu, Pp), nu, S, nis])  # fmt: skip


#: AKF parameter vector: mass, drag, gravity, dt, b0, a1, a2, full (0/1), M (3), N (2).
AKF_PARAMS = 13


@cache
def akf_step_function(n_rotors: int) -> ca.Function:
    """(x, P, q, f_des, f1, f2, VF, z_rate, z, do_update, p) -> (x, P, f_p, nu, nis) for N rotors."""
    x, P = ca.SX.sym("x", 3), ca.SX.sym("P", 3, 3)
    n = n_rotors
    q, f_des, f1, f2 = ca.SX.sym("q", 4), ca.SX.sym("f", n), ca.SX.sym("f1", n), ca.SX.sym("f2", n)
    VF = ca.SX.sym("VF", 3, n)
    zr, zz, upd, p = ca.SX.sym("zr"), ca.SX.sym("z"), ca.SX.sym("upd"), ca.SX.sym("p", AKF_PARAMS)
    mass, drag, gravity, dt, b0, a1, a2, full = (p[i] for i in range(8))
    f_p = b0 * f_des + a1 * f1 + a2 * f2
    body = ca.mtimes(VF, f_p)
    Rz = rotation(q)[2, :]
    fz = ca.if_else(full > 0.5, ca.mtimes(Rz, body), Rz[2] * body[2])
    Ad = ca.SX.eye(3) + dt * ca.vertcat(ca.horzcat(-drag / mass, 0, 1 / mass), ca.horzcat(1, 0, 0), ca.horzcat(0, 0, 0))
    xp = ca.mtimes(Ad, x) + ca.vertcat(dt * (fz / mass - gravity), 0, 0)
    Pp = ca.mtimes(ca.mtimes(Ad, P), Ad.T) + ca.diag(p[8:11])
    nu = ca.vertcat(zr, zz) - xp[:2]
    S = Pp[:2, :2] + ca.diag(p[11:13])
    Sinv = ca.inv(S)
    K = ca.mtimes(Pp[:, :2], Sinv)
    on = upd > 0.5
    xu = ca.if_else(on, xp + ca.mtimes(K, nu), xp)
    Pu = ca.if_else(on, Pp - ca.mtimes(K, Pp[:2, :]), Pp)
    nis = ca.mtimes(ca.mtimes(nu.T, Sinv), nu)
    return ca.Function("akf_step", [x, P, q, f_des, f1, f2, VF, zr, zz, upd, p], [xu, Pu, f_p, nu, nis])


#: wrench-observer parameters: mass, gravity, drag, dt, b0, a1, a2, J (3), variances (6: q_v, q_F, r_v,
#: q_w, q_tau, r_w)
WRENCH_PARAMS = 16


def _kf6(x, P, rate, jac, gain, meas, upd, dt, q_s, q_d, r):
    """One step of the 6-state filter [s, d] of :mod:`octospar.estimation.wrench`."""
    A = ca.SX.eye(6)
    A[:3, :3] = A[:3, :3] + dt * jac
    A[:3, 3:] = dt * ca.diag(gain)
    xp = ca.vertcat(x[:3] + dt * (rate + gain * x[3:]), x[3:])
    Pp = ca.mtimes(ca.mtimes(A, P), A.T) + ca.diag(ca.vertcat(q_s, q_s, q_s, q_d, q_d, q_d))
    S = Pp[:3, :3] + r * ca.SX.eye(3)
    K = ca.mtimes(Pp[:, :3], ca.inv(S))
    xu = xp + ca.mtimes(K, meas - xp[:3])
    Pu = Pp - ca.mtimes(K, Pp[:3, :])
    Pu = 0.5 * (Pu + Pu.T)
    on = upd > 0.5
    return ca.if_else(on, xu, xp), ca.if_else(on, Pu, Pp)


@cache
def wrench_step_function(n_rotors: int) -> ca.Function:
    """(xf, Pf, xt, Pt, q, f_des, f1, f2, V, v_meas, w_meas, do_update, p) -> (xf, Pf, xt, Pt, f_p)."""
    n = n_rotors
    xf, Pf, xt, Pt = ca.SX.sym("xf", 6), ca.SX.sym("Pf", 6, 6), ca.SX.sym("xt", 6), ca.SX.sym("Pt", 6, 6)
    q, f_des, f1, f2 = ca.SX.sym("q", 4), ca.SX.sym("f", n), ca.SX.sym("f1", n), ca.SX.sym("f2", n)
    V, vm, wm, upd = ca.SX.sym("V", 6, n), ca.SX.sym("vm", 3), ca.SX.sym("wm", 3), ca.SX.sym("upd")
    p = ca.SX.sym("p", WRENCH_PARAMS)
    mass, gravity, drag, dt, b0, a1, a2 = (p[i] for i in range(7))
    J = p[7:10]
    q_v, q_F, r_v, q_w, q_tau, r_w = (p[10 + i] for i in range(6))
    f_p = b0 * f_des + a1 * f1 + a2 * f2
    wrench = ca.mtimes(V, f_p)
    vel, w = xf[:3], xt[:3]
    acc = ca.mtimes(rotation(q), wrench[:3]) / mass - ca.vertcat(0, 0, gravity) - drag * vel / mass
    gyro = ca.vertcat((J[2] - J[1]) * w[1] * w[2], (J[0] - J[2]) * w[2] * w[0], (J[1] - J[0]) * w[0] * w[1])
    w_dot = (wrench[3:] - gyro) / J
    diff = ca.vertcat(J[2] - J[1], J[0] - J[2], J[1] - J[0]) / J
    jac_w = -ca.vertcat(ca.horzcat(0, w[2], w[1]) * diff[0], ca.horzcat(w[2], 0, w[0]) * diff[1],
                        ca.horzcat(w[1], w[0], 0) * diff[2])  # fmt: skip
    xf_n, Pf_n = _kf6(xf, Pf, acc, -drag / mass * ca.SX.eye(3), ca.vertcat(1, 1, 1) / mass, vm, upd, dt,
                      q_v, q_F, r_v)  # fmt: skip
    xt_n, Pt_n = _kf6(xt, Pt, w_dot, jac_w, 1 / J, wm, upd, dt, q_w, q_tau, r_w)
    return ca.Function("wrench_step", [xf, Pf, xt, Pt, q, f_des, f1, f2, V, vm, wm, upd, p],
                       [xf_n, Pf_n, xt_n, Pt_n, f_p])  # fmt: skip


#: fault-detector residual parameters: mass, drag, gravity, dt, the rotor lag over dt, J (3)
RESIDUAL_PARAMS = 8


@cache
def residual_function(n_rotors: int) -> ca.Function:
    """(a, v, q, w, w_prev, before, acting, V, p) -> (forces, r): the rotor forces [N] after one sample of lag
    from ``before`` towards the command ``acting`` [N], and the residual wrench [N, N m] of
    :class:`~octospar.estimation.fault.WrenchResidual` (the IMU's body wrench less the CAM V times those forces,
    the torque's at the sample's mean), from the measured acceleration [m/s^2] and body rates now and before
    [rad/s], the estimate's velocity [m/s] and attitude, and p (:data:`RESIDUAL_PARAMS`: mass [kg], drag
    [N s/m], gravity [m/s^2], the sample time [s], the lag over it [-], J [kg m^2])."""
    n = n_rotors
    acc, vel, q, w, wp = (ca.SX.sym(k, s) for k, s in (("a", 3), ("v", 3), ("q", 4), ("w", 3), ("wp", 3)))
    before, acting, V = ca.SX.sym("before", n), ca.SX.sym("acting", n), ca.SX.sym("V", 6, n)
    p = ca.SX.sym("p", RESIDUAL_PARAMS)
    mass, drag, gravity, dt, lag = (p[i] for i in range(5))
    J = p[5:8]
    forces = lag * before + (1 - lag) * acting
    world = mass * (acc + ca.vertcat(0, 0, gravity)) + drag * vel
    mid = 0.5 * (w + wp)
    torque = J * (w - wp) / dt + ca.cross(mid, J * mid)
    r = ca.vertcat(ca.mtimes(rotation(q).T, world) - ca.mtimes(V[:3, :], forces),
                   torque - ca.mtimes(V[3:, :], 0.5 * (before + forces)))  # fmt: skip
    return ca.Function("fault_residual", [acc, vel, q, w, wp, before, acting, V, p], [forces, r])


@cache
def residual_statistics_function() -> ca.Function:
    """(r, mean, var, alpha, robust) -> (d, sigma, mean+, var+, d / sigma): the detector's robust running baseline
    and spread (:class:`~octospar.estimation.fault.FaultDetector`), the deviation clipped at 3 sigma where
    ``robust`` > 0.5 (else not at all), each entry by the numpy code's operations."""
    r, mean, var = ca.SX.sym("r", 6), ca.SX.sym("mean", 6), ca.SX.sym("var", 6)
    alpha, robust = ca.SX.sym("alpha"), ca.SX.sym("robust")
    d = r - mean
    sigma = ca.sqrt(var)
    bound = ca.if_else(robust > 0.5, 3 * sigma, ca.fabs(d))
    mean_n = mean + alpha * ca.fmin(ca.fmax(d, -bound), bound)
    var_n = var + alpha * (ca.fmin(d**2, bound**2) - var)
    return ca.Function("fault_statistics", [r, mean, var, alpha, robust], [d, sigma, mean_n, var_n, d / sigma])


def chain_layout(n_rotors: int, window: int) -> dict[str, tuple[int, tuple[int, ...]]]:
    """Where each state of :func:`estimation_chain_function` lies in its state vector: name -> (offset, shape).

    The UKF's x and P and the velocity and rates it predicts with; the detector's last rates, rotor forces,
    baseline, spread and window (``window`` rows, the newest last); the drop-out predictor's rotor forces; the
    wrench observer's filters and rotor model, last (so that what comes before them can be taken without them).
    """
    n = n_rotors
    shapes = {"x": (7,), "P": (7, 7), "v": (3,), "w": (3,), "w_prev": (3,), "forces": (n,), "mean": (6,),
              "var": (6,), "window": (window, 6), "predicted": (n,), "xf": (6,), "Pf": (6, 6), "xt": (6,),
              "Pt": (6, 6), "f1": (n,), "f2": (n,)}  # fmt: skip
    layout, at = {}, 0
    for k, shape in shapes.items():
        layout[k] = (at, shape)
        at += int(np.prod(shape))
    return layout


#: the inputs of :func:`estimation_chain_function`, in order
CHAIN_INPUTS = ("state", "y", "F", "acting", "acting_predicted", "commands", "flags", "alpha", "robust", "q_diag",
                "p_ukf", "r_diag", "V_residual", "p_residual", "V_observer", "p_observer", "lag_predicted")  # fmt: skip
#: its outputs, in order
CHAIN_OUTPUTS = ("state", "innovation", "S", "nis", "wrench", "info", "z", "d", "sigma")


def _finite(e: Any) -> Any:
    """1 where every entry of ``e`` is finite, else 0 (NaN and infinities make the sum's difference NaN)."""
    total = ca.sum1(ca.vec(e))
    return (total - total) == 0


def _window_mean_function(window: int) -> ca.Function:
    """(rows (window x 6), k) -> the mean of the last k rows (the oldest first, summed in order) times sqrt(k)."""
    rows, k = ca.SX.sym("rows", window, 6), ca.SX.sym("k")
    total = rows[0, :]
    for i in range(1, window):  # from the first of the last k rows on, the running sum; before it, the row alone
        total = ca.if_else(i > window - k, total + rows[i, :], rows[i, :])
    return ca.Function("window_mean", [rows, k], [(total / k * ca.sqrt(k)).T])


@cache
def estimation_chain_function(n_rotors: int, window: int) -> ca.Function:
    """One sample with a position fix through the UKF, the fault detector's residual, statistics and window, the
    drop-out predictor's rotor model and the wrench observer, states in and out as one vector (:func:`chain_layout`).

    It calls :func:`ukf_step_function` (with the update), :func:`residual_function`,
    :func:`residual_statistics_function` and :func:`wrench_step_function` as they are, so each number has the
    bits of the calls one by one. y is the measurement [p, v, a, w, q]; F the UKF's body force [N]; ``acting``
    and ``acting_predicted`` the rotor commands of the dead time ago in the detector's and in the drop-out
    predictor's rotor model, ``commands`` this sample's [N]; ``lag_predicted`` the latter's lag and its
    complement over the sample [-] (:class:`~octospar.estimation.blocks.RotorResponse`'s); flags: [the detector
    watches (no rotor found, armed for its statistics), armed for its window, no baseline yet (take the
    residual), the window's rows in use]; alpha and robust the statistics'
    (:meth:`~octospar.estimation.fault.FaultDetector.statistics_inputs`). info: [every number finite (the UKF's
    estimate, the measured v and w), the statistics taken, the window taken (its rows in use then one more, at
    most ``window``), the wrench finite, |z|^2 summed in order]; z the window's whitened mean times the square
    root of its length.
    """
    lay = chain_layout(n_rotors, window)
    size = sum(int(np.prod(shape)) for _, shape in lay.values())  # the vector's length
    ukf, res, stats, obs = (ukf_step_function(), residual_function(n_rotors), residual_statistics_function(),
                            wrench_step_function(n_rotors))  # fmt: skip
    z_in = ca.MX.sym("state", size)

    def part(k):
        at, shape = lay[k]
        m = z_in[at : at + int(np.prod(shape))]
        return ca.reshape(m, shape[0], shape[1]) if len(shape) == 2 else m

    st = {k: part(k) for k in lay}
    y, F = ca.MX.sym("y", 16), ca.MX.sym("F", 3)
    acting, acting_p, commands = (ca.MX.sym(k, n_rotors) for k in ("acting", "acting_predicted", "commands"))
    flags, lag_p = ca.MX.sym("flags", 4), ca.MX.sym("lag_predicted", 2)
    alpha, robust = ca.MX.sym("alpha"), ca.MX.sym("robust")
    const = [ukf.sparsity_in(5), ukf.sparsity_in(6), ukf.sparsity_in(9), res.sparsity_in(7), res.sparsity_in(8),
             obs.sparsity_in(8), obs.sparsity_in(12)]  # fmt: skip
    qd, pu, rd, Vr, pr, Vo, po = (ca.MX.sym(k, sp) for k, sp in zip(CHAIN_INPUTS[9:16], const))
    mp, mv, ma, mw, mq = y[0:3], y[3:6], y[6:9], y[9:12], y[12:16]
    x, P, nu, S, nis = ukf(st["x"], st["P"], st["v"], st["w"], F, qd, pu, mp, mq, rd, 1.0)
    q = x[3:]
    forces, r = res(ma, mv, q, mw, st["w_prev"], st["forces"], acting, Vr, pr)
    fresh = flags[2] > 0.5
    mean_in = ca.if_else(fresh, r, st["mean"])
    d, sigma, mean, var, z_now = stats(r, mean_in, st["var"], alpha, robust)
    gated = ca.logic_and(flags[0] > 0.5, _finite(r))
    appended = ca.logic_and(ca.logic_and(gated, flags[1] > 0.5), ca.mmin(sigma) > 0)
    W = st["window"]
    W_new = ca.if_else(appended, ca.vertcat(W[1:, :], z_now.T), W)
    k_new = ca.fmin(flags[3] + 1, window)
    zw = _window_mean_function(window)(W_new, k_new)
    xf, Pf, xt, Pt, f_p = obs(st["xf"], st["Pf"], st["xt"], st["Pt"], q, commands, st["f1"], st["f2"], Vo, mv, mw,
                              1.0, po)  # fmt: skip
    new = {"x": x, "P": P, "v": mv, "w": mw, "w_prev": mw, "forces": forces,
           "mean": ca.if_else(gated, mean, st["mean"]), "var": ca.if_else(gated, var, st["var"]), "window": W_new,
           "predicted": lag_p[0] * st["predicted"] + lag_p[1] * acting_p, "xf": xf, "Pf": Pf, "xt": xt, "Pt": Pt,
           "f1": f_p, "f2": st["f1"]}  # fmt: skip
    z_out = ca.vertcat(*(ca.vec(ca.densify(new[k])) for k in lay))
    ok = ca.logic_and(_finite(ca.vertcat(ca.vec(x), ca.vec(P))), _finite(ca.vertcat(mv, mw)))
    wrench = ca.vertcat(xf[3:], xt[3:])
    info = ca.vertcat(ok, gated, appended, _finite(wrench), ca.dot(zw, zw))
    outs = [z_out, nu, S, nis, wrench, info, zw, d, sigma]
    return ca.Function("estimation_chain", [z_in, y, F, acting, acting_p, commands, flags, alpha, robust, qd, pu, rd,
                                            Vr, pr, Vo, po, lag_p], [ca.densify(o) for o in outs], list(CHAIN_INPUTS),
                       [f"{k}_out" for k in CHAIN_OUTPUTS])  # fmt: skip

"""The pose NMPC's attitude reference: a trajectory with ``attitude`` is flown at that attitude."""

import math

import numpy as np
import pytest

from octospar.control.pose import attitude_reference
from octospar.design import vehicle_of
from octospar.loop import ClosedLoop, Reference
from octospar.model.layout import STATE
from octospar.model.quaternion import product_np
from octospar.params import preset
from octospar.sim.simulator import InitialState, Simulator
from octospar.studies.flights import SCENARIOS, scenario_config

YAW = math.radians(30.0)  # about z, the vertical
Q_YAW = np.array([math.cos(YAW / 2), 0.0, 0.0, math.sin(YAW / 2)])


class Positioned:
    """A trajectory as a mission would write one (``lookahead``, ``preview``, ``velocity``, ``acceleration``):
    the loop's Reference for the position, no attitude."""

    def __init__(self, reference: Reference):
        self.reference = reference

    def preview(self, t, n, step_s):
        return self.reference.preview(t, n, step_s)

    def velocity(self, t):
        return self.reference.velocity(t)

    def acceleration(self, t):
        return self.reference.acceleration(t)

    def lookahead(self, t, n, step_s):
        return self.reference.lookahead(t, n, step_s)


class Pointed(Positioned):
    """:class:`Positioned` with an attitude: ``q`` [q0, q1, q2, q3], or a function of t [s]."""

    def __init__(self, reference: Reference, q):
        super().__init__(reference)
        self.q = q

    def attitude(self, t):
        return self.q(np.asarray(t)) if callable(self.q) else np.broadcast_to(self.q, np.shape(t) + (4,))


def turning(rate_rad_s: float):
    """A yaw about z at ``rate_rad_s`` [rad/s] from level at t = 0."""
    return lambda t: np.stack([np.cos(rate_rad_s * t / 2), 0 * t, 0 * t, np.sin(rate_rad_s * t / 2)], axis=-1)


def yaw_deg(q: np.ndarray) -> np.ndarray:
    """The yaw (about z) of quaternions (n, 4) [deg]."""
    return np.degrees(np.arctan2(2 * (q[:, 0] * q[:, 3] + q[:, 1] * q[:, 2]), 1 - 2 * (q[:, 2] ** 2 + q[:, 3] ** 2)))


def hover(q, duration_s: float = 3.0, geometry: str = "duct", disturbance: float = 10.0):
    """A stabilization flight of the default preset (the pose NMPC) with the attitude ``q`` (:class:`Pointed`;
    None: none): the result and the reference."""
    cfg = scenario_config(preset("octospar"), "stabilization", disturbance=disturbance, geometry=geometry)
    r = cfg.reference
    reference = Reference(cfg.blade, SCENARIOS["stabilization"].speed_y_m_s, r.start_time_s, r.follow, r.velocity)
    vehicle = vehicle_of(cfg)
    loop = ClosedLoop(cfg, vehicle, Positioned(reference) if q is None else Pointed(reference, q))
    assert type(loop.controller).__name__ == "PoseController"
    result = Simulator(cfg, vehicle).run(duration_s, initial=InitialState.hover_at(), controller=loop, seed=4,
                                         control_period_s=loop.tick_s)  # fmt: skip
    return result, reference


def test_a_constant_yaw_is_flown_and_the_position_held():
    result, reference = hover(Q_YAW)
    q, p = result.x[:, STATE.slice("q")], result.x[:, STATE.slice("p")]
    angle = np.degrees(2 * np.arccos(np.minimum(1.0, np.abs(q @ Q_YAW))))  # to the reference, q and -q alike
    yaw = yaw_deg(q)
    late = result.t >= 1.0  # the random torques tilt it by up to 3.3 degrees, as in a level flight
    assert angle[0] == pytest.approx(30.0) and np.max(angle[late]) < 5.0 and np.all(np.abs(yaw[late] - 30.0) < 3.0)
    assert abs(yaw[-1] - 30.0) < 1.0
    assert np.max(np.linalg.norm(p - reference.position(result.t), axis=1)) < 0.1
    assert np.linalg.norm(p[-1] - reference.position(result.t[-1])) < 0.02


def test_a_turn_through_180_degrees_is_tracked():
    """1.5 rad/s of yaw: through q0 = 0 (the reference's and the estimate's hemisphere change) at 2.1 s; the
    reference body rate w_ref carries it there, where the q[1:4] error's stiffness about z, q0_ref, vanishes."""
    result, _ = hover(turning(1.5), geometry="thesis", disturbance=0.0)
    q = result.x[:, STATE.slice("q")]
    error = (yaw_deg(q) - np.degrees(1.5 * result.t) + 180.0) % 360.0 - 180.0
    assert np.max(np.abs(error[result.t >= 0.5])) < 2.0


def test_a_level_attitude_flies_as_no_attitude_bit_for_bit():
    level, _ = hover(np.array([1.0, 0.0, 0.0, 0.0]), duration_s=1.0)
    none, _ = hover(None, duration_s=1.0)
    np.testing.assert_array_equal(level.x, none.x)


def _numpy_parameters(c, ref, vel, acc, turned, toward, e):
    """The pose OCP's parameters written out in numpy: the reference for the parameter function."""
    from octospar.model import force_to_fly
    from octospar.model.quaternion import rotation_np

    par, sl, v = c._p.copy(), c.layout.slices, c.config.vehicle
    full = par[sl["ref"]].reshape(c.settings.Np, 12)
    full[:, :6] = ref
    if turned is not None:
        full[:, 6:] = turned
    q = e.q if e.q @ toward >= 0 else -e.q
    par[sl["x"]] = np.r_[e.v, e.p, e.w, q]
    par[sl["f"]], par[sl["pending"]], par[sl["u_last"]] = c.f_model, np.ravel(c.pending), c.command
    par[sl["wrench_ext"]] = e.wrench_ext
    wrench = np.empty((len(acc), 6))
    wrench[:, :3] = force_to_fly(acc, vel, e.wrench_ext[:3], mass=v.mass_kg, drag=v.drag_N_s_m,
                                 gravity=v.gravity_m_s2) @ rotation_np(q)  # fmt: skip
    wrench[:, 3:] = -e.wrench_ext[3:]
    par[sl["u_ff"]] = (wrench @ c.P.T).ravel()
    return par


@pytest.mark.parametrize("attitude", [None, turning(1.5)])
def test_the_compiled_parameters_are_the_numpy_ones(attitude):
    """The OCP parameters of one native call (:func:`~octospar.control.pose.parameter_function`) against the numpy
    code's, for estimates in either hemisphere, with and without an attitude reference, and after a lost rotor."""
    from octospar.model.blocks import Estimate

    cfg = scenario_config(preset("octospar"), "worst-case", disturbance=10.0, geometry="spar")
    r = cfg.reference
    reference = Reference(cfg.blade, 0.5, r.start_time_s, "centre_line", "trajectory")
    trajectory = Positioned(reference) if attitude is None else Pointed(reference, attitude)
    loop = ClosedLoop(cfg, vehicle_of(cfg), trajectory)
    c = loop.controller
    seen: list[tuple[np.ndarray, np.ndarray]] = []
    native = c._parameters

    def both(*args):
        want = _numpy_parameters(c, *args)
        got = native(*args)
        seen.append((got.copy(), want))
        return got

    c._parameters = both  # type: ignore[method-assign]
    rng = np.random.default_rng(3)
    for k in range(6):
        if k == 4:
            c.disable_rotor(2, 0.4)
        q = rng.normal(size=4)
        e = Estimate(3.0 + 0.01 * k, rng.normal(size=3), rng.normal(size=3), q / np.linalg.norm(q), rng.normal(size=3),
                     rng.normal(size=6))  # fmt: skip
        c.step(e.t, e, trajectory)
        got, want = seen[-1]
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(got[:13], want[:13])  # the state, its quaternion flipped alike
    assert not np.allclose(seen[0][0], seen[2][0])


def test_the_reference_rates_and_signs():
    """w_ref of a turning and nodding attitude satisfies dq/dt = q (x) [0, w] / 2 (Eq. 3.58); the quaternions stay
    continuous through q0 = 0, the first with q0 >= 0."""

    def attitude(t):
        q = np.stack([np.cos(0.35 * t), 0 * t, 0.2 * np.sin(0.3 * t), np.sin(0.35 * t)], axis=-1)
        return -q / np.linalg.norm(q, axis=-1, keepdims=True)  # the other sign: either will do

    ts = np.linspace(0.0, 20.0, 401)
    q, w = attitude_reference(attitude, ts)
    assert q[0, 0] > 0 and np.max(np.abs(np.diff(q, axis=0))) < 0.05  # 14 rad of yaw: q0 = 0 crossed twice
    dq = (attitude(ts + 1e-6) - attitude(ts - 1e-6)) / 2e-6 * np.sign(np.sum(q * attitude(ts), axis=1))[:, None]
    np.testing.assert_allclose(0.5 * product_np(q, np.c_[np.zeros(len(w)), w]), dq, atol=1e-4)

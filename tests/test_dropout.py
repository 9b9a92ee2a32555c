"""A drop-out of every sensor: the fault detector starts afresh, and the loop flies on its model."""

import dataclasses

import numpy as np
import pytest

from octospar.design import vehicle_of
from octospar.estimation.fault import FaultDetector
from octospar.model.blocks import Estimate, Measurement
from octospar.params import preset

LEVEL = np.array([1.0, 0, 0, 0])


class _Residual:
    """Stands in for the IMU residual: noise, and rotor ``rotor``'s signature, ``size`` N, at ``at``."""

    def __init__(self, cam: np.ndarray, forces: np.ndarray, at: set[int], rotor: int = 2, size: float = 3.0):
        self.cam, self.forces, self.dt = cam, forces, 0.01
        self.at, self.signature = at, -cam[:, rotor] * np.sign(forces[rotor]) * size
        self.rng, self.k = np.random.default_rng(21), -1

    def step(self, m, estimate, commands):
        self.k += 1
        if not m.valid:
            return None
        noise = self.rng.normal(0.0, 0.05, 6)
        return noise + self.signature if self.k in self.at else noise


def _watch(at: set[int], dropout: tuple[float, float], duration_s: float = 1.5):
    """The detector (persistence 50 ms, armed 0.2 s after the start or a drop-out) over a faked residual."""
    cfg = preset("octospar")
    settings = dataclasses.replace(cfg.fault_detection, persistence_s=0.05, arm_after_s=0.2)
    cam = vehicle_of(cfg).cam
    forces = vehicle_of(cfg).allocate(np.array([0, 0, cfg.vehicle.hover_force_N, 0, 0, 0]))
    det = FaultDetector(settings, cfg.vehicle, cfg.rotor, cam, 0.01)
    det.residual = _Residual(cam, forces, at)  # type: ignore[assignment]
    for k in range(round(duration_s / 0.01)):
        t = round(k * 0.01, 9)
        m = Measurement(t, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), LEVEL,
                        valid=not dropout[0] <= t < dropout[1])  # fmt: skip
        if det.step(m, Estimate(t, np.zeros(3), np.zeros(3), LEVEL, np.zeros(3)), forces) is not None:
            return det.rotor, t
    return None


def test_a_candidate_from_before_a_dropout_is_not_confirmed_by_one_sample_after_it():
    # the signature for 30 ms just before a drop-out of 0.5-0.6 s: a candidate, short of the 50 ms
    before = {47, 48, 49}
    assert _watch(before, (1.5, 1.5)) is None  # alone it is no fault
    # 0.79 s is the first sample watched after the drop-out (0.2 s after its last sample, 0.59 s)
    assert _watch(before, (0.5, 0.6)) is None  # its window held the samples from before (named at 0.79 s)
    assert _watch(before | {79}, (0.5, 0.6)) is None  # one sample does not complete the old candidate
    # a signature that persists after the drop-out is named, 50 ms after it begins
    assert _watch(before | set(range(79, 90)), (0.5, 0.6)) == (2, 0.84)


def test_the_reference_waits_in_ramp_time_while_the_blade_keeps_real_time():
    from octospar.environment import centre_line
    from octospar.loop import Reference
    from octospar.studies.flights import scenario_config

    cfg = scenario_config(preset("octospar"), "worst-case", disturbance=10.0, geometry="spar")
    ref = Reference(cfg.blade, 1.0, 1.0, follow="centre_line")
    waited = ref.waiting(3.0).waiting(3.0, 3.5).waiting(8.0, 9.0)
    t = np.array([0.5, 2.0, 3.0, 3.2, 3.5, 5.0, 8.5, 10.0])
    np.testing.assert_allclose(waited.ramp_time(t), [0.5, 2.0, 3.0, 3.0, 3.0, 4.5, 7.5, 8.5])
    p = waited.position(t)
    np.testing.assert_allclose(p[:, 1], [0.0, 1.0, 2.0, 2.0, 2.0, 3.5, 6.5, 7.5])  # resumes from where it stopped
    cx, cz = centre_line(cfg.blade, p[2:, 1], t[2:])  # the blade's own motion goes on in real time
    np.testing.assert_allclose(p[2:, 0], cx, atol=1e-12)
    np.testing.assert_allclose(p[2:, 2], cz, atol=1e-12)
    open_wait = ref.waiting(3.0)  # waiting still: the preview does not advance either
    np.testing.assert_allclose(open_wait.preview(3.2, 5, 0.1)[:, 4], 2.0)
    np.testing.assert_array_equal(ref.waiting(3.0, 3.0).position(t), ref.position(t))
    # slowing to a stop over 1 s, and speeding up as long after: the rate 1 - (t - 3) until 3.5 s, then
    # back to 1 by 4 s; 1 - (t - 8) until 9 s (at rest from there), then back to 1 by 10 s
    soft = dataclasses.replace(waited, stop_s=1.0)
    np.testing.assert_allclose(soft.ramp_time(t), [0.5, 2.0, 3.0, 3.18, 3.375, 4.75, 8.125, 8.75])
    # a wait that begins while the ramp speeds up again (rate 0.7 at 3.7 s) slows it from there (0 at 4.4 s)
    late = dataclasses.replace(ref, stop_s=1.0).waiting(3.0, 3.5).waiting(3.7)
    np.testing.assert_allclose(late.ramp_time([3.7, 4.4, 6.0]), [3.495, 3.74, 3.74])


def _dropout_flight(mode: str, scenario: str, *, preset_name="matched", disturbance=0.0, seed=21,
                    duration_s=2.6, **sensors):  # fmt: skip
    """A short flight of the cascade (preset ``matched``) with a drop-out of every sensor."""
    from octospar.studies.flights import fly

    cfg = preset(preset_name)
    cfg = dataclasses.replace(cfg, sensors=dataclasses.replace(cfg.sensors, **sensors),
                              loop=dataclasses.replace(cfg.loop, dropout_mode=mode))  # fmt: skip
    return cfg, fly(cfg, scenario, disturbance=disturbance, seed=seed, duration_s=duration_s)


def test_through_a_dropout_the_loop_flies_on_its_model_and_the_reference_waits():
    from octospar.environment import oscillation
    from octospar.model.layout import STATE

    errors = {}
    for mode in ("predict", "hold"):
        cfg, f = _dropout_flight(mode, "normal", dropout=(2.0, 0.5))  # 1.5 m/s along the blade, no random torques
        r, t = f.result, f.result.t
        gap = (t >= 2.0) & (t < 2.5)
        est_t, est_p = r.extra["est_t"], r.extra["est_pq"][:, :3]
        in_gap = (est_t >= 2.0) & (est_t < 2.5)
        truth = r.x[np.rint(est_t[in_gap] / cfg.simulation.dt_s).astype(int), STATE.slice("p")]
        errors[mode] = float(np.max(np.linalg.norm(est_p[in_gap] - truth, axis=1)))
        y = r.extra["ref_p"][:, 1]
        if mode == "predict":
            assert f.reference.pauses == ((2.0, 2.5),) and f.reference.stop_s == 1.0
            s = t[gap] - 2.0  # the ramp slows (to half its speed by the drop-out's end)...
            np.testing.assert_allclose(y[gap], 1.5 * (1.0 + s - s**2 / 2))
            assert y[-1] == pytest.approx(1.5 * (1.375 + 0.5 * 0.1 + 0.1**2 / 2))  # ...and speeds up again
            x, _ = oscillation(f.reference.blade, y[gap], t[gap])  # while the blade moves on in real time
            np.testing.assert_allclose(r.extra["ref_p"][gap, 0], x, atol=1e-12)
        else:
            assert f.reference.pauses == () and y[-1] == pytest.approx(1.5 * (t[-1] - 1.0))
    # the model and the loop's own commands: within the last measured velocity's noise times 0.5 s
    assert errors["predict"] < 0.04 and errors["hold"] > 2 * errors["predict"]


@pytest.mark.parametrize("seed", [21, 22, 24])
def test_a_dropout_of_half_a_second_that_the_old_mode_did_not_survive(seed):
    # stabilisation x10 with the cascade: holding the last rates, the attitude estimate runs off
    for mode, end in (("predict", "completed"), ("hold", "collision")):
        _, f = _dropout_flight(mode, "stabilization", disturbance=10.0, seed=seed, duration_s=6.5,
                               dropout_period_s=5.0, dropout_length_s=0.5)  # fmt: skip
        assert f.metrics["end_reason"] == end, mode


def test_without_a_dropout_both_modes_fly_the_same():
    a = _dropout_flight("predict", "normal", disturbance=10.0, duration_s=1.5)[1].result
    b = _dropout_flight("hold", "normal", disturbance=10.0, duration_s=1.5)[1].result
    np.testing.assert_array_equal(a.x, b.x)

"""Injected faults (rotors, sensors, model mismatch) and the detection of a failed rotor."""

import dataclasses

import numpy as np
import pytest

from octospar.design import vehicle_of
from octospar.params import Faults, Sensors, from_dict, preset, to_dict
from octospar.sensors import SensorSuite
from octospar.sim.events import EventKind
from octospar.sim.faults import RotorFault
from octospar.sim.openloop import run_openloop
from octospar.sim.plant import true_parameters
from octospar.sim.simulator import Simulator
from octospar.studies.flights import fly


def with_fault(cfg, **kw):
    return dataclasses.replace(cfg, faults=dataclasses.replace(cfg.faults, **kw))


@pytest.mark.parametrize(("kind", "expect"), [("failure", 0.0), ("loss", 1.5), ("stuck", 3.0)])
def test_rotor_fault_changes_one_rotor_from_its_step(kind, expect):
    fault = RotorFault(Faults(rotor=2, kind=kind, time_s=0.005, effectiveness=0.5), dt_s=0.001)
    held = np.full((4, 1), 3.0)  # one command held over a chunk of 10 steps, the fault at step 5
    out = fault.apply(held, 0, 10)
    assert out.shape == (4, 10) and np.all(out[[0, 2, 3]] == 3.0)
    assert np.all(out[1, :5] == 3.0) and np.all(out[1, 5:] == expect)
    later = fault.apply(np.full((4, 1), 6.0), 10, 10)  # after the fault: the stuck rotor keeps 3, loss halves
    assert later[1, 0] == {"failure": 0.0, "loss": 3.0, "stuck": 3.0}[kind] and later[0, 0] == 6.0
    assert fault.apply(held, 0, 5) is held  # before the fault nothing changes


def test_failed_rotor_force_decays_in_the_plant_and_is_an_event(thesis):
    cfg = with_fault(thesis, rotor=3, time_s=0.5)
    v = vehicle_of(cfg)
    r = run_openloop(cfg, v, (0, 0, 0, 0, 0, 0), duration_s=1.5)
    tau, dead = cfg.rotor.time_constant_s, cfg.rotor.dead_time_s
    k = np.searchsorted(r.t, [0.49, 0.5 + dead + 3 * tau])
    f0 = abs(r.rotor_forces[k[0], 2])
    assert f0 > 1.0  # it gave its hover share before
    assert abs(r.rotor_forces[k[1], 2]) < 0.1 * f0 and abs(r.rotor_forces[-1, 2]) < 0.01 * f0  # then decays
    assert np.all(r.commands[r.t >= 0.5 + dead + 1e-9, 2] == 0.0)
    fault = r.first(EventKind.ROTOR_FAULT)
    assert fault is not None and fault.time_s == 0.5 and fault.data == {"rotor": 3, "kind": "failure"}


def test_no_fault_before_its_time_changes_nothing(thesis):
    v = vehicle_of(thesis)
    a = run_openloop(thesis, v, (0, 0.1, 0, 0, 0, 0), duration_s=0.5)
    b = run_openloop(with_fault(thesis, rotor=1, time_s=2.0), v, (0, 0.1, 0, 0, 0, 0), duration_s=0.5)
    np.testing.assert_array_equal(a.x, b.x)


def test_fault_rotor_must_exist():
    d = to_dict(preset("thesis"))
    d["faults"]["rotor"] = 9
    with pytest.raises(Exception, match="faults.rotor is 9 but the vehicle has 8 rotors"):
        from_dict(d)


def test_periodic_dropouts_spikes_and_bias():
    s = Sensors(dropout_period_s=5.0, dropout_length_s=0.5)
    suite = SensorSuite(s, np.random.default_rng(0))
    assert [suite.in_dropout(t) for t in (4.99, 5.0, 5.49, 5.5, 10.2, 2.0)] == [False, True, True, False, True, False]
    state = np.r_[np.zeros(9), 1.0, 0, 0, 0]
    plain = SensorSuite(Sensors(), np.random.default_rng(1))
    spiky = SensorSuite(Sensors(outlier_probability=0.2, outlier_sigma=50.0, position_bias_m=(0.1, 0, 0),
                                position_drift_m_s=(0, 0.01, 0)), np.random.default_rng(1))  # fmt: skip
    ys = np.array([plain.measure(k * 0.01, state, np.zeros(3)).vector for k in range(500)])
    yb = np.array([spiky.measure(k * 0.01, state, np.zeros(3)).vector for k in range(500)])
    diff = yb - ys
    spikes = np.abs(diff[:, 6]) > 1.0  # acceleration entries: no bias, only spikes (50 sigma = 5 m/s^2)
    assert 0.12 < spikes.mean() < 0.28
    quiet = ~spikes  # where no spike hit, the same noise draws as without faults, plus the bias and its drift
    t = np.arange(500) * 0.01
    np.testing.assert_allclose(diff[quiet, 0], 0.1, atol=1e-12)
    np.testing.assert_allclose(diff[quiet, 1], 0.01 * t[quiet], atol=1e-12)


def test_position_dropout_keeps_the_imu_and_dead_reckons_velocity():
    from octospar.estimation.blocks import MeasuredState

    suite = SensorSuite(Sensors(dropout=(1.0, 0.5), dropout_channels="position", var_acceleration_m2_s4=0.0),
                        np.random.default_rng(0))  # fmt: skip
    state = np.r_[np.zeros(9), 1.0, 0, 0, 0]
    inside, outside = suite.measure(1.2, state, np.zeros(3)), suite.measure(1.6, state, np.zeros(3))
    assert inside.valid and not inside.position_valid and outside.valid and outside.position_valid
    all_lost = SensorSuite(Sensors(dropout=(1.0, 0.5)), np.random.default_rng(0)).measure(1.2, state, np.zeros(3))
    assert not all_lost.valid and not all_lost.position_valid
    # without a fix the raw-measurement estimator integrates the measured acceleration
    est = MeasuredState()
    fix = suite.measure(0.99, state, np.zeros(3))
    est.step(dataclasses.replace(fix, p=np.zeros(3), v=np.array([1.0, 0, 0])), np.zeros(3))
    gap = dataclasses.replace(suite.measure(1.09, state, np.array([0.0, 0.0, 2.0])), t=1.09)
    e = est.step(gap, np.zeros(3))
    np.testing.assert_allclose(e.v, [1.0, 0.0, 0.2], atol=1e-9)  # 2 m/s^2 for 0.1 s
    np.testing.assert_allclose(e.p, [0.1, 0.0, 0.0], atol=1e-9)  # the last fix's velocity for 0.1 s


def _synthetic_detection(gain_of_t, *, rotor=2, seed=0, duration_s=4.0, dropout=(0.0, 0.0), compiled=True):
    """Hover level on held commands with the believed vehicle; rotor ``rotor`` (0-based) realises
    gain_of_t(t) of its force from then on, through the rotors' lag. Returns (detector, first time)."""
    import math

    from octospar.estimation.fault import FaultDetector
    from octospar.model.blocks import Estimate, Measurement

    cfg = preset("octospar")
    v, cam, dt = cfg.vehicle, vehicle_of(cfg).cam, 0.01
    J, m, level = np.asarray(v.inertia_kg_m2), v.mass_kg, np.array([1.0, 0, 0, 0])
    det = FaultDetector(cfg.fault_detection, v, cfg.rotor, cam, dt, compiled=compiled)
    commands = vehicle_of(cfg).allocate(np.array([0, 0, m * v.gravity_m_s2, 0, 0, 0]))
    rng, w, f = np.random.default_rng(seed), np.zeros(3), commands.copy()
    lag = math.exp(-dt / cfg.rotor.time_constant_s)
    for k in range(round(duration_s / dt)):
        t = k * dt
        target = commands.copy()
        target[rotor] *= gain_of_t(t)
        f = lag * f + (1 - lag) * target
        w = w + dt * (cam[3:] @ f) / J
        a = cam[:3] @ f / m - np.array([0, 0, v.gravity_m_s2])
        sample = Measurement(t, np.zeros(3), np.zeros(3), a + rng.normal(0, 0.1, 3), w + rng.normal(0, 0.02, 3), level,
                             valid=not dropout[0] <= t < dropout[1])  # fmt: skip
        if det.step(sample, Estimate(t, np.zeros(3), np.zeros(3), level, w), commands) is not None:
            return det, round(t, 2)
    return det, None


def test_detector_names_a_lost_rotor_within_tens_of_ms_and_its_remaining_force():
    det, t = _synthetic_detection(lambda t: 0.0 if t >= 2.0 else 1.0)
    assert det.rotor == 2 and 2.0 < t <= 2.05
    lost = vehicle_of(preset("octospar")).allocate(np.array([0, 0, 8.26, 0, 0, 0]))[2]
    truth = lost * np.exp(-(t - 2.0 + 0.01) / preset("octospar").rotor.time_constant_s)
    assert lost < 0 and det.remaining_N == pytest.approx(truth, abs=0.4)  # a loss of 1-1.5 N so far


@pytest.mark.parametrize("rotor", [0, 5, 7])
def test_the_compiled_detector_computes_what_the_numpy_one_does(rotor):
    lost = lambda t: 0.0 if t >= 2.0 else 1.0  # noqa: E731
    (native, t_native), (numpy, t_numpy) = (_synthetic_detection(lost, rotor=rotor, seed=rotor, dropout=(1.0, 1.1),
                                                                 compiled=c) for c in (True, False))  # fmt: skip
    assert native.residual._fast is not None and numpy.residual._fast is None
    assert native.rotor == numpy.rotor == rotor and t_native == t_numpy
    assert native.remaining_N == pytest.approx(numpy.remaining_N, abs=1e-9)
    np.testing.assert_allclose(native._mean, numpy._mean, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(native._var, numpy._var, rtol=1e-10, atol=1e-14)
    assert native._count == numpy._count > 100


def test_detector_waits_after_a_dropout_of_every_sensor():
    lost = lambda t: 0.0 if t >= 2.5 else 1.0  # noqa: E731
    # 0.3 s after the drop-out: quiet while the estimates settle, then (arm_after_s later) the loss is named
    assert _synthetic_detection(lost, dropout=(2.0, 2.2))[1] == 3.2
    assert _synthetic_detection(lost, dropout=(1.0, 1.2))[1] == _synthetic_detection(lost)[1]  # 1.3 s after: as ever


@pytest.mark.parametrize(
    ("gain", "why"),
    [
        (lambda t: 0.9, "carried since before arming: a mismatch, not a fault"),
        (lambda t: 1.5 if t >= 2.0 else 1.0, "a rotor giving more is not a lost one"),
        (lambda t: 1.0, "noise alone, 4 s"),
        (lambda t: 0.97 if t >= 2.0 else 1.0, "3 % less: within the noise"),
    ],
)
def test_detector_ignores_what_is_no_loss(gain, why):
    assert _synthetic_detection(gain, seed=1)[1] is None, why


def test_mismatch_scales_the_believed_mass_and_inertia(thesis):
    cfg = dataclasses.replace(
        thesis, truth=dataclasses.replace(thesis.truth, mass_scale=1.1, inertia_scale=(0.8, 1, 1.2))
    )
    v, _, _ = true_parameters(cfg)
    assert v.mass_kg == pytest.approx(1.1 * thesis.vehicle.mass_kg)
    np.testing.assert_allclose(v.inertia_kg_m2, np.multiply(thesis.vehicle.inertia_kg_m2, (0.8, 1, 1.2)))


def test_without_rotor_keeps_indices_and_rank():
    v = vehicle_of(preset("thesis"))
    r = v.without_rotor(4)
    assert np.all(r.cam[:, 4] == 0) and np.all(np.delete(r.cam, 4, 1) == np.delete(v.cam, 4, 1))
    assert abs(r.allocate(np.array([0, 0, 8.0, 0, 0, 0]))[4]) < 1e-12 and np.linalg.matrix_rank(r.cam) == 6


@pytest.mark.slow
@pytest.mark.parametrize("rotor", [2, 7])
def test_failed_rotor_is_detected_and_flown_without(rotor):
    # a rotor giving a fifth of its commands: it realises zero only once the loop stops commanding it
    cfg = with_fault(preset("octospar"), rotor=rotor, time_s=3.0, kind="loss", effectiveness=0.2)
    f = fly(cfg, "stabilization", disturbance=10, duration_s=5.0, seed=3)
    found = [e for e in f.metrics["events"] if e["type"] == "fault_detected"]
    assert len(found) == 1 and found[0]["rotor"] == rotor and 3.0 < found[0]["time_s"] <= 3.3
    t = f.result.t
    acting = f.result.commands[:, rotor - 1]
    assert np.all(np.abs(acting[(t > 3.0 + 0.05) & (t < found[0]["time_s"])]) > 0.1)  # degraded, still commanded
    assert np.all(acting[t >= found[0]["time_s"] + 0.05] == 0.0)  # then the loop flies on without it
    assert f.metrics["end_reason"] == "completed"
    m = f.metrics
    assert m["fault_time_s"] == 3.0 and m["fault_detected_rotor"] == rotor
    assert m["fault_detection_time_s"] == pytest.approx(found[0]["time_s"] - 3.0)


#: reserved evaluation seeds (>= 10,000) above those the campaigns fly (10,000-10,019); checked below
FAILURE_SEEDS = (10_100, 10_101, 10_102)


def test_the_failure_seeds_are_in_no_campaign():
    from pathlib import Path

    from octospar.params.seeds import is_reserved
    from octospar.studies.campaign import expand, load_spec

    folder = Path(__file__).parents[1] / "configs" / "campaigns"
    flown = {r.seed for p in folder.glob("*.yaml") for r in expand(load_spec(p), folder, str(p))}
    assert flown and all(is_reserved(s) for s in FAILURE_SEEDS) and not flown & set(FAILURE_SEEDS)


@pytest.mark.slow
@pytest.mark.parametrize("seed", FAILURE_SEEDS)
def test_a_failed_rotor_costs_less_than_20_cm(seed):
    # Rotor 2 is one of the four whose loss pitches the vehicle hardest (docs/faults.md). The bound lies between
    # today's spread on these rotors (0.08-0.16 m over seeds 0-19 and 10,000-10,015) and the 0.32-0.41 m medians of
    # the detector before (named after 0.12-0.15 s): it fails on a return to late detection, not on a seed's spread.
    cfg = with_fault(preset("octospar"), rotor=2, time_s=4.0, kind="failure")
    m = fly(cfg, "stabilization", disturbance=10, duration_s=6.0, seed=seed).metrics
    assert m["end_reason"] == "completed" and m["fault_detected_rotor"] == 2
    assert m["fault_detection_time_s"] <= 0.1 and m["peak_pos_error_after_fault_m"] <= 0.2


def test_plant_dead_time_is_the_truth_s():
    cfg = dataclasses.replace(preset("thesis"), truth=dataclasses.replace(preset("thesis").truth, dead_time_s=0.05))
    assert (
        Simulator(cfg, vehicle_of(cfg)).dead_steps == 50
        and Simulator(preset("thesis"), vehicle_of(cfg)).dead_steps == 20
    )


def test_detection_alone_changes_nothing_in_the_flight():
    cfg = with_fault(preset("octospar"), rotor=4, time_s=1.0)
    cfg = dataclasses.replace(cfg, fault_detection=dataclasses.replace(cfg.fault_detection, reconfigure=False))
    off = dataclasses.replace(cfg, fault_detection=dataclasses.replace(cfg.fault_detection, enabled=False))
    a, b = (fly(c, "stabilization", disturbance=10, duration_s=2.0, seed=2) for c in (cfg, off))
    np.testing.assert_array_equal(a.result.x, b.result.x)
    assert a.metrics["fault_detected_rotor"] == 4 and b.metrics["fault_detected_rotor"] is None


@pytest.mark.parametrize("seed", [4, 5])
def test_no_false_detection_without_a_fault(seed):
    f = fly(preset("octospar"), "stabilization", disturbance=30, duration_s=6.0, seed=seed)
    assert not [e for e in f.metrics["events"] if e["type"] == "fault_detected"]  # seed 4: a start-up transient


def test_detection_needs_the_wrench_observer():
    cfg = with_fault(preset("matched"), rotor=2, time_s=1.0)
    f = fly(cfg, "stabilization", disturbance=10, duration_s=2.0)
    assert f.loop.detector is None and not [e for e in f.metrics["events"] if e["type"] == "fault_detected"]


def test_the_rotor_model_delays_pushed_commands_by_the_dead_time_and_refuses_before_its_start():
    from octospar.estimation.blocks import RotorResponse

    rotor = preset("octospar").rotor
    model = RotorResponse(rotor, 0.01)
    with pytest.raises(RuntimeError, match="before the first step"):
        model.push(np.ones(8))
    model.step(np.zeros(8))  # starts at zero, the queue full of it
    delay = round(rotor.dead_time_s / 0.01)
    acting = [model.push(np.full(8, k + 1.0))[0] for k in range(delay + 2)]
    assert acting == [0.0] * delay + [1.0, 2.0]

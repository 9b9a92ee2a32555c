"""The best recovery from a rotor failure: an optimal control problem on the one model."""

import math

import numpy as np
import pytest

from octospar.analysis import best_recovery
from octospar.design import vehicle_of
from octospar.errors import InputError

COARSE = dict(horizon_s=1.2, step_s=0.02)  # near the 0.01 s grid's answer: rotor 2 at 0.1 s, 0.125 against 0.116 m


@pytest.fixture(scope="module")
def vehicle(thesis):
    return vehicle_of(thesis)


def _drift_m(cfg, vehicle, rotor: int, t: float) -> float:
    """How far [m] the loss alone pushes the hovering vehicle in ``t`` [s], in closed form: the lost rotor's force
    decays as exp(-t / tau), so the force missing along its CAM column is f_hover (1 - exp(-t / tau)); integrated
    twice. Level and without drag (against solve_ivp on the full model: 1.3 % short at 0.06 s)."""
    hover = vehicle.allocate(np.array([0.0, 0.0, cfg.vehicle.hover_force_N, 0.0, 0.0, 0.0]))[rotor - 1]
    tau = cfg.rotor.time_constant_s
    accel = float(np.linalg.norm(vehicle.cam[:3, rotor - 1])) * abs(hover) / cfg.vehicle.mass_kg
    return accel * (t**2 / 2 - tau * t + tau**2 * (1 - math.exp(-t / tau)))


def test_a_controller_told_at_once_could_hold_position_and_later_cannot(thesis, vehicle):
    at_once = best_recovery(thesis, vehicle, 2, detected_after_s=0.0, max_rotation_deg=20.0, **COARSE)
    late = best_recovery(thesis, vehicle, 2, detected_after_s=0.05, max_rotation_deg=20.0, **COARSE)
    # told 50 ms late, its commands act a dead time later (on the grid: 0.06 s); until then the loss acts alone
    step = COARSE["step_s"]
    acts_s = math.floor((0.05 + thesis.rotor.dead_time_s) / step + 1e-9) * step
    unavoidable = _drift_m(thesis, vehicle, 2, acts_s)  # 1.6 mm
    # told at once, the others follow the decaying force with the same lag: it stays inside what the late one
    # cannot avoid; the late one goes beyond it (the momentum gained must be undone)
    assert at_once.peak_m < unavoidable < late.peak_m
    # and both recover: each peak is short of where the loss alone would have taken the vehicle by then
    assert at_once.peak_m < _drift_m(thesis, vehicle, 2, at_once.peak_time_s)
    assert late.peak_m < _drift_m(thesis, vehicle, 2, late.peak_time_s)
    assert at_once.rotation_max_deg <= 20.0 + 1e-6
    assert 0.07 < late.peak_time_s < 1.2 and late.rotation_end_deg <= 20.0 + 1e-6


def test_a_rotation_bound_too_tight_has_no_recovery(thesis, vehicle):
    b = best_recovery(thesis, vehicle, 1, detected_after_s=0.1, max_rotation_deg=1.0, horizon_s=0.8, step_s=0.04)
    assert b.peak_m is None and b.peak_time_s is None  # IPOPT: infeasible, or its best breaks the bound
    assert b.status in ("rotation bound exceeded", "Infeasible_Problem_Detected")


@pytest.mark.parametrize(
    ("rotor", "kwargs", "field"),
    [
        (9, {}, "rotor"),
        (0, {}, "rotor"),
        (2, {"detected_after_s": -0.1}, "detected_after_s"),
        (2, {"step_s": 0.5}, "step_s"),
    ],
)
def test_bad_arguments_name_their_field(thesis, vehicle, rotor, kwargs, field):
    with pytest.raises(InputError, match=field):
        best_recovery(thesis, vehicle, rotor, **{"detected_after_s": 0.0, **COARSE, **kwargs})


def test_cli_prints_the_recoveries_as_json(cli_json):
    rows = cli_json("fault-recovery", "--rotor", "2", "--max-rotation", "20", "--step", "0.04")
    assert [r["rotor"] for r in rows] == [2] and rows[0]["detected_after_s"] == 0.0
    assert rows[0]["max_rotation_deg"] == 20.0 and rows[0]["peak_m"] < 0.01


def test_cli_rotor_out_of_range_is_one_line(cli):
    code, out, err = cli("fault-recovery", "--rotor", "12")
    assert code == 2 and "rotor" in err and len(err.strip().splitlines()) == 1

"""The best recovery from a rotor failure: an optimal control problem on the one model."""

import pytest

from octospar.analysis import best_recovery
from octospar.design import vehicle_of
from octospar.errors import InputError

COARSE = dict(horizon_s=1.2, step_s=0.02)  # near the 0.01 s grid's answer: rotor 2 at 0.1 s, 0.125 against 0.116 m


@pytest.fixture(scope="module")
def vehicle(thesis):
    return vehicle_of(thesis)


def test_a_controller_told_at_once_could_hold_position_and_later_cannot(thesis, vehicle):
    at_once = best_recovery(thesis, vehicle, 2, detected_after_s=0.0, max_rotation_deg=20.0, **COARSE)
    late = best_recovery(thesis, vehicle, 2, detected_after_s=0.05, max_rotation_deg=20.0, **COARSE)
    # the others follow the decaying force with the same lag: only the tilt they need costs anything
    assert at_once.peak_m < 0.005 and at_once.rotation_max_deg <= 20.0 + 1e-6
    assert late.peak_m > 2 * at_once.peak_m  # 70 ms on the hover commands: the loss pushes it away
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

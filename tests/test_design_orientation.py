import dataclasses

import numpy as np
import pytest

from octospar.design import cam, condition_number, refine, search
from octospar.design.orientation import InfeasibleDesignError
from octospar.design.refine import _margins
from octospar.report.summary import _THESIS_CAM

# Eq. 2.19 with erratum E16: the four pitch entries printed as +-0.334 are +-0.3346 (MATLAB's
# short format), i.e. +-0.335 at three decimals.
EQ_2_19 = _THESIS_CAM.copy()
EQ_2_19[4, [1, 2, 5, 6]] = [-0.335, -0.335, 0.335, 0.335]


@pytest.fixture(scope="module")
def grid(thesis):
    return search(thesis.vehicle, thesis.rotor, thesis.design)


def test_reproduces_eq_2_19_to_three_decimals(grid):
    np.testing.assert_array_equal(np.round(grid.cam, 3), EQ_2_19)


def test_only_the_e16_entries_differ_from_the_printed_matrix(grid):
    diff = np.abs(np.round(grid.cam, 3) - _THESIS_CAM)
    assert set(zip(*np.nonzero(diff > 5e-4))) == {(4, 1), (4, 2), (4, 5), (4, 6)}
    assert np.all(np.abs(grid.cam[4, [1, 2, 5, 6]]) == pytest.approx(0.33457, abs=1e-5))


def test_counts_and_hover_forces(grid, thesis):
    assert grid.counts.candidates == 5**8 == 390_625
    c = grid.counts
    assert c.rejected_rows + c.rejected_condition + c.rejected_hover + c.feasible == c.candidates
    assert c.feasible == 19
    # Eq. 2.24: mean rotor force m g / v_z = 0.8422 * 9.8 / 2 = 4.13 N.
    assert np.mean(np.abs(grid.hover_forces_N)) == pytest.approx(4.13, abs=5e-3)
    wrench = grid.cam @ grid.hover_forces_N
    np.testing.assert_allclose(wrench, [0, 0, thesis.vehicle.hover_force_N, 0, 0, 0], atol=1e-9)


def test_chosen_design_satisfies_every_constraint(grid, thesis):
    d = thesis.design
    assert grid.condition_number < d.condition_max
    assert condition_number(grid.cam) == pytest.approx(grid.condition_number)
    assert np.abs(grid.cam[0]).min() > d.min_abs_vx
    assert np.abs(grid.cam[1:3]).min() > 0
    assert np.all(np.abs(thesis.rotor.K_F_N / 2 - np.abs(grid.hover_forces_N)) < d.hover_margin_N)
    np.testing.assert_allclose(np.linalg.norm(grid.directions, axis=0), 1.0, atol=1e-12)


def test_prefilter_and_chunking_do_not_change_the_answer(grid, thesis):
    plain = dataclasses.replace(thesis.design, prefilter=False, chunk_size=50_000)
    other = search(thesis.vehicle, thesis.rotor, plain)
    np.testing.assert_array_equal(other.cam, grid.cam)
    assert other.counts == grid.counts


def test_any_number_of_levels(thesis, grid):
    r = search(thesis.vehicle, thesis.rotor, dataclasses.replace(thesis.design, levels=6))
    assert r.counts.candidates == 6**8
    assert r.counts.feasible == 208
    assert r.objective > grid.objective  # a finer grid holds a better design


@pytest.mark.parametrize("change", [{"levels": 4}, {"condition_max": 1.01}])
def test_impossible_constraints_are_reported(thesis, change):
    # found by running it: no point of the 4-level grid meets all the constraints
    with pytest.raises(InfeasibleDesignError, match="no feasible design"):
        search(thesis.vehicle, thesis.rotor, dataclasses.replace(thesis.design, **change))


def test_real_cam_uses_rod_length_and_kappa(grid, thesis):
    X = grid.directions
    expected = cam(X, thesis.vehicle.rod_length_m * thesis.vehicle.positions(normalised=True), thesis.rotor.kappa_m)
    np.testing.assert_allclose(grid.cam_real, expected)
    np.testing.assert_array_equal(grid.cam_real[:3], grid.cam[:3])
    # torque rows: L_rod (P_hat x X) + kappa X, so they shrink but keep the drag term
    assert np.abs(grid.cam_real[3:]).max() < 0.06


def test_refinement_beats_grid_and_stays_feasible(grid, thesis):
    out = refine(grid, thesis.vehicle, thesis.rotor, thesis.design)
    assert out.improved
    assert out.objective > out.grid_objective
    assert np.all(_margins(out.result.directions, thesis.vehicle, thesis.rotor, thesis.design) > 0)
    assert out.result.objective == pytest.approx(out.objective)


# Eq. 3.49 (real CAM, torque rows) as printed
EQ_3_49_TORQUE = np.array([
    [-0.0054, -0.0252, 0.0252, 0.0054, -0.0054, -0.0252, 0.0252, 0.0054],
    [0.0441, -0.0327, -0.0327, 0.0441, -0.0441, 0.0327, 0.0327, -0.0441],
    [-0.0202, 0.0261, -0.0261, 0.0202, 0.0202, -0.0261, 0.0261, -0.0202],
])  # fmt: skip


def test_e3_real_cam_against_eq_3_49(grid, thesis):
    assert np.abs(grid.cam_real[3:] - EQ_3_49_TORQUE).max() < 9e-4
    kappa_e3 = 0.0118
    V = cam(grid.directions, thesis.vehicle.positions(), kappa_e3)
    np.testing.assert_allclose(V[3:], EQ_3_49_TORQUE, atol=5e-5)  # to the printed digits

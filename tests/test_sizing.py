import numpy as np
import pytest

from octospar.design import cuboid_inertia, size_vehicle, spar_height


def test_eq_2_27_and_table_2_4(thesis):
    s = size_vehicle(thesis.sizing, thesis.vehicle)
    assert s.D_casing_m * 1e3 == pytest.approx(147)
    assert s.L_diag_m * 1e3 == pytest.approx(103.92, abs=5e-3)
    # E6: Eq. 2.27 gives 124.5 mm, not Table 2.4's 113 mm
    assert round(s.L_rod_eq227_m * 1e3, 1) == 124.5
    assert any(n.startswith("E6") for n in s.notes)


def test_mass_budget_e5(thesis):
    s = size_vehicle(thesis.sizing, thesis.vehicle)
    assert s.mass_listed_sum_kg == pytest.approx(1.0186)
    assert s.mass_computed_sum_kg == pytest.approx(1.0226)  # the motor line: 8 x 0.0455 = 0.364
    assert sum(n.startswith("E5") for n in s.notes) == 2


def test_spar_fits_at_two_thirds_depth(thesis):
    assert spar_height(40.29) == pytest.approx(0.53)
    assert spar_height(41.35) == pytest.approx(0.50)
    s = size_vehicle(thesis.sizing, thesis.vehicle)
    assert s.fits_spar


def test_cuboid_inertia_matches_numerical_integration():
    m, sides = 0.9, (0.1, 0.2, 0.3)
    rng = np.random.default_rng(0)
    pts = (rng.random((200_000, 3)) - 0.5) * np.array(sides)
    x, y, z = pts.T
    numeric = m * np.array([np.mean(y**2 + z**2), np.mean(x**2 + z**2), np.mean(x**2 + y**2)])
    np.testing.assert_allclose(cuboid_inertia(m, sides), numeric, rtol=1e-2)
    # Eq. 3.40: I_zz = m (A^2 + B^2) / 12
    assert cuboid_inertia(m, sides)[2] == pytest.approx(m * (0.1**2 + 0.2**2) / 12)


def test_side_implied_by_thesis_inertia(thesis):
    s = size_vehicle(thesis.sizing, thesis.vehicle)
    a = s.cube_side_for_used_inertia_m
    assert cuboid_inertia(thesis.vehicle.mass_kg, (a, a, a))[0] == pytest.approx(0.0028)

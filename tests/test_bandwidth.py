import numpy as np
import pytest

from octospar.analysis import bandwidths, closed_loop_bandwidth, linearise


@pytest.fixture(scope="module")
def report(thesis):
    return bandwidths(thesis)


def test_table_4_2_to_two_significant_digits(report):
    assert f"{report.translational_rad_s:.2g}" == "1.6"
    assert f"{report.rotational_rad_s:.3g}" == "29.4"


def test_e7_quaternion_output_and_blade_frequency(report, thesis):
    # the quaternion component carries a factor 1/2: sqrt((1 + sqrt 2) / (2 I))
    I = thesis.vehicle.inertia_kg_m2[0]
    assert report.rotational_quaternion_rad_s == pytest.approx(np.sqrt((1 + np.sqrt(2)) / (2 * I)), rel=1e-6)
    assert report.rotational_rad_s == pytest.approx(np.sqrt((1 + np.sqrt(2)) / I), rel=1e-6)
    assert f"{report.blade_rad_s:.2f}" == "4.39"  # Eq. 4.18 prints 4.49


def test_jacobians_are_the_hover_linearisation(thesis):
    A, B, _ = linearise(thesis)
    m, cd, g = thesis.vehicle.mass_kg, thesis.vehicle.drag_N_s_m, thesis.vehicle.gravity_m_s2
    np.testing.assert_allclose(np.diag(A)[:3], -cd / m)
    np.testing.assert_allclose(A[3:6, 0:3], np.eye(3))
    np.testing.assert_allclose(A[10:13, 6:9], 0.5 * np.eye(3))
    # tilting the hover thrust: d(ax)/d(q2) = 2 g, d(ay)/d(q1) = -2 g
    assert A[0, 11] == pytest.approx(2 * g) and A[1, 10] == pytest.approx(-2 * g)
    np.testing.assert_allclose(B[0:3, 0:3], np.eye(3) / m)


def test_closed_loop_bandwidth_of_a_first_order_system():
    # G = 1/s closes to 1/(s + 1): bandwidth 1 rad/s
    A = np.zeros((1, 1))
    assert closed_loop_bandwidth(A, np.ones(1), np.ones(1)) == pytest.approx(1.0, rel=1e-6)
    assert np.isnan(closed_loop_bandwidth(A, np.zeros(1), np.ones(1)))

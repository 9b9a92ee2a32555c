import numpy as np
import pytest

from octospar.design import feasibility, search

# Table B.3: angle, v_x, v_y, v_z, v_roll, v_pitch, v_yaw
TABLE_B3 = [
    (-90, 6.71, 2, 3.87, 1.08, 1.64, 2.72), (-80, 6.71, 1.97, 3.81, 1.08, 1.61, 2.68),
    (-70, 6.71, 1.88, 3.64, 1.08, 1.54, 2.55), (-60, 6.71, 1.94, 3.35, 1.08, 1.42, 2.35),
    (-50, 6.71, 2.49, 2.97, 1.08, 1.75, 2.08), (-40, 6.71, 2.97, 2.49, 1.08, 2.08, 1.75),
    (-30, 6.71, 3.35, 1.94, 1.08, 2.35, 1.42), (-20, 6.71, 3.64, 1.88, 1.08, 2.55, 1.54),
    (-10, 6.71, 3.81, 1.97, 1.08, 2.68, 1.61), (0, 6.71, 3.87, 2, 1.08, 2.72, 1.64),
    (10, 6.71, 3.81, 1.97, 1.08, 2.68, 1.61), (20, 6.71, 3.64, 1.88, 1.08, 2.55, 1.54),
    (30, 6.71, 3.35, 1.94, 1.08, 2.35, 1.42), (40, 6.71, 2.97, 2.49, 1.08, 2.08, 1.75),
    (50, 6.71, 2.49, 2.97, 1.08, 1.75, 2.08), (60, 6.71, 1.94, 3.35, 1.08, 1.42, 2.35),
    (70, 6.71, 1.88, 3.64, 1.08, 1.54, 2.55), (80, 6.71, 1.97, 3.81, 1.08, 1.61, 2.68),
    (90, 6.71, 2, 3.87, 1.08, 1.64, 2.72),
]  # fmt: skip


@pytest.fixture(scope="module")
def rows(thesis):
    grid = search(thesis.vehicle, thesis.rotor, thesis.design)
    return feasibility(grid.directions, thesis.vehicle.positions(normalised=True), thesis.rotor.kappa_m,
                       thesis.feasibility)  # fmt: skip


def test_reproduces_table_b3_to_two_decimals(rows):
    got = np.array([[r.angle_deg, r.vx, r.vy, r.vz, r.vroll, r.vpitch, r.vyaw] for r in rows])
    np.testing.assert_array_equal(np.round(got, 2), np.array(TABLE_B3, dtype=float))


def test_roll_about_x_leaves_x_rows_alone(rows):
    # R_x(phi) does not touch x components: force-x and roll-torque sums are invariant.
    assert np.ptp([r.vx for r in rows]) < 1e-12
    assert np.ptp([r.vroll for r in rows]) < 1e-12
    # and swaps y and z at +-90 degrees
    assert rows[0].vy == pytest.approx(rows[9].vz)
    assert rows[0].vz == pytest.approx(rows[9].vy)

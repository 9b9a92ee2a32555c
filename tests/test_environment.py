import dataclasses

import casadi as ca
import numpy as np
import pytest

from octospar.environment import TorqueProcess, centre_line, find_collision, half_width, oscillation, thrust_factor
from octospar.environment.ground_effect import rotor_wall_wrench
from octospar.params import Blade, Disturbance, GroundEffect, Sensors
from octospar.sensors import SensorSuite


def test_trajectory_variants_e10():
    code = Blade(trajectory="code")
    eq = Blade(trajectory="equation")
    y, t = 61.5, 1.0 + 0.25 / 0.699  # quarter period after the phase origin: sin = 1
    xc, zc = oscillation(code, y, t)
    xe, ze = oscillation(eq, y, t)
    assert xe == pytest.approx(6.0) and ze == pytest.approx(0.0, abs=1e-12)  # Eq. 2.1-2.2
    assert xc == pytest.approx(0.0, abs=1e-12) and zc == pytest.approx(-0.4)  # App. G.2: half, phases swapped
    assert oscillation(code, 0.0, 3.3) == (0.0, 0.0)


def test_thesis_walls_are_eq_3_41():
    b = Blade()
    assert half_width(b, 0.0) == pytest.approx(0.615)
    assert half_width(b, 24.79) == pytest.approx(5 * 0.0635, abs=1e-3)
    assert half_width(b, 51.25) == pytest.approx(0.0, abs=1e-9)


def test_spar_geometry_uses_table_b2_and_radius():
    b = Blade(geometry="spar", deflection_x_m=0.0, deflection_z_m=0.0)
    assert half_width(b, 40.29) == pytest.approx(0.265)
    t = np.zeros(3)
    y = np.full(3, 40.29)
    cx, cz = centre_line(b, y, t)
    assert cx[0] == pytest.approx(-0.525 + 0.633)  # Table B.1 centre, relative to the first section
    # 0.25 m radius + 0.016 m offset reaches the 0.265 m half side; 0.014 m does not
    hit = find_collision(b, t, cx + np.array([0.0, 0.014, 0.016]), y, cz)
    assert hit is not None and hit.wall == "wall +x" and hit.index == 2
    assert find_collision(b, t, cx, y, cz) is None


def test_collision_reports_the_first_wall():
    b = Blade(deflection_x_m=0.0, deflection_z_m=0.0)
    t = np.arange(5.0)
    z = np.array([0.0, 0.3, 0.62, -0.7, 0.0])
    hit = find_collision(b, t, np.zeros(5), np.zeros(5), z)
    assert (hit.index, hit.wall, hit.time_s) == (2, "ceiling", 2.0)


def test_ground_and_ceiling_factors_eq_3_46_to_3_48():
    ge = GroundEffect()
    R = ge.rotor_radius_m
    far = float(thrust_factor(1.0, 1.0, ge))
    assert far == 1.0
    g = float(thrust_factor(0.1, 1.0, ge))
    assert g == pytest.approx(1 / (1 - (R / 0.4) ** 2))
    c = float(thrust_factor(1.0, 0.1, ge))
    assert c == pytest.approx(1 / (1 - (1 / 0.9) * (R / 0.6) ** 2))
    assert float(thrust_factor(0.1, 0.1, ge)) == pytest.approx(g * c)
    capped = float(thrust_factor(R / 4, 1.0, dataclasses.replace(ge, max_factor=2.0)))
    assert capped == 2.0 and float(thrust_factor(R / 4, 1.0, ge)) > 1e4


def _rotor_walls(rot, forces, positions, directions, walls):
    force, torque = rotor_wall_wrench(ca.DM(rot), ca.DM(forces), np.asarray(positions, float),
                                      np.asarray(directions, float), walls, GroundEffect())  # fmt: skip
    return np.array(ca.evalf(force)).ravel(), np.array(ca.evalf(torque)).ravel()


def test_rotor_disc_walls_reduce_to_eq_3_46_and_push_or_pull():
    ge = GroundEffect()
    up = [[0.0], [0.0], [1.0]]
    floor, ceiling = ((0.0, 0.0, 1.0), 0.1), ((0.0, 0.0, -1.0), 1.0)
    # one upward rotor at the centre, 0.1 m above the floor: the thesis's factor on its thrust
    force, torque = _rotor_walls(np.eye(3), [5.0], [[0.0], [0.0], [0.0]], up, [floor, ceiling])
    assert force == pytest.approx([0, 0, 5.0 * (float(thrust_factor(0.1, 1.0, ge)) - 1)])
    assert torque == pytest.approx(np.zeros(3))
    # the disc's own offset counts: 0.05 m lower is 0.05 m nearer
    lower, _ = _rotor_walls(np.eye(3), [5.0], [[0.0], [0.0], [-0.05]], up, [floor])
    assert lower[2] == pytest.approx(5.0 * (float(thrust_factor(0.05, 1.0, ge)) - 1))
    # a side wall at -x: a rotor pushing +x blows onto it (pushed away), one pushing -x is drawn to it
    wall = ((1.0, 0.0, 0.0), 0.1)
    away, _ = _rotor_walls(np.eye(3), [5.0], [[0.0], [0.0], [0.0]], [[1.0], [0.0], [0.0]], [wall])
    towards, _ = _rotor_walls(np.eye(3), [5.0], [[0.0], [0.0], [0.0]], [[-1.0], [0.0], [0.0]], [wall])
    assert away[0] == pytest.approx(5.0 * (float(thrust_factor(0.1, 1.0, ge)) - 1)) and away[0] > 0
    assert towards[0] == pytest.approx(-5.0 * (float(thrust_factor(1.0, 0.1, ge)) - 1)) and towards[0] < 0
    # two upward rotors at +-x over the floor, pitched so that the +x disc is lower: more lift there,
    # a torque that levels the vehicle (negative about body y for a positive pitch)
    pitch = 0.2
    rot = np.array([[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]])
    _, torque = _rotor_walls(rot, [5.0, 5.0], [[0.1, -0.1], [0, 0], [0, 0]], [[0, 0], [0, 0], [1, 1]], [floor])
    assert torque[1] < -1e-4 * 5 and abs(torque[0]) < 1e-12 and abs(torque[2]) < 1e-12


def test_torque_process_variance_hold_and_chunking():
    d = Disturbance(multiplier=10.0)
    a = TorqueProcess(d, 0.001, np.random.default_rng(1)).sample(0, 200_000)
    assert np.all(a[:, :10] == a[:, :1])  # held for 10 steps at 100 Hz
    draws = a[:, ::10]
    np.testing.assert_allclose(draws.var(axis=1), 10 * np.array(d.torque_variance_Nm2), rtol=0.03)
    p = TorqueProcess(d, 0.001, np.random.default_rng(1))
    b = np.hstack([p.sample(0, 7), p.sample(7, 1000), p.sample(1007, 198_993)])
    np.testing.assert_array_equal(a, b)
    assert not TorqueProcess(Disturbance(multiplier=0.0), 0.001, np.random.default_rng(1)).sample(0, 10).any()


def test_sensor_noise_variances_and_dropout():
    s = Sensors(dropout=(1.0, 0.5))
    suite = SensorSuite(s, np.random.default_rng(0))
    x = np.zeros(13)
    x[9] = 1.0
    y = np.array([suite.measure(0.0, x, np.zeros(3)).vector for _ in range(20_000)])
    expected = np.repeat([4e-4, 1e-3, 1e-2, 4e-4, 4e-4], [3, 3, 3, 3, 4])
    np.testing.assert_allclose(y.var(axis=0), expected, rtol=0.05)
    assert y[:, 12].mean() == pytest.approx(1.0, abs=1e-3)
    assert suite.in_dropout(1.2) and not suite.in_dropout(1.5) and not suite.in_dropout(0.99)

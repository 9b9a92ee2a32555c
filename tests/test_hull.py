"""The vehicle's hull against the walls (blade.hull): the sphere of D_max, or the casings and the case."""

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from octospar.environment import use_geometry
from octospar.environment.blade import centre_line, clearance_expr, clearances, find_collision
from octospar.environment.hull import casings, hull_of
from octospar.errors import InputError
from octospar.params import from_dict, preset


def _spar(hull: str, still: bool = False):
    cfg = preset()
    blade = dataclasses.replace(use_geometry(cfg.blade, "spar"), hull=hull)
    if still:
        blade = dataclasses.replace(blade, deflection_x_m=0.0, deflection_z_m=0.0)
    return dataclasses.replace(cfg, blade=blade)


def _about_y(angle: float) -> np.ndarray:
    return np.array([math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0])


def test_the_thesis_casings_span_0_35_m_level_inside_the_d_max_sphere():
    h = hull_of(_spar("casings"))
    assert hull_of(_spar("sphere")) is None
    # casings of D_rotor/2 + L_slack = 0.0735 m at 0.25 - 0.0735 m along the cube's diagonals, the case's 0.052 m
    np.testing.assert_allclose(h.radii_m, [math.sqrt(3) * 0.03] + [0.0735] * 8)
    np.testing.assert_allclose(np.linalg.norm(h.centres_m[1:], axis=1) + h.radii_m[1:], 0.25)
    for axis in range(3):
        assert h.extent_m(axis) == pytest.approx(0.1765 / math.sqrt(3) + 0.0735, abs=1e-12)
    with pytest.raises(InputError, match="does not hold casings") as err:
        casings(0.07, np.eye(3), 0.127, 0.01, 0.06)
    assert err.value.field == "blade.vehicle_radius_m"


def test_the_hull_turns_with_the_attitude():
    cfg = _spar("casings", still=True)
    h = hull_of(cfg)
    y = np.array([5.0])  # the box before the spar's first section: the same walls about every sphere
    x, z = (np.array([c]) for c in centre_line(cfg.blade, 5.0, 0.0))
    half = 1.23 / 2
    level = clearances(cfg.blade, np.zeros(1), x, y, z, _about_y(0.0)[:, None], h)
    assert level["wall +x"][0] == pytest.approx(half - h.extent_m(0), abs=1e-12)
    # turned 45 degrees about y, two casings line up along x: the span grows to sqrt(2) * 0.1019 + 0.0735
    turned = clearances(cfg.blade, np.zeros(1), x, y, z, _about_y(math.pi / 4)[:, None], h)
    assert turned["wall +x"][0] == pytest.approx(half - (math.sqrt(2) * 0.1765 / math.sqrt(3) + 0.0735), abs=1e-12)


def test_the_compiled_screen_and_the_exact_test_agree():
    cfg = _spar("casings")
    h = hull_of(cfg)
    rng = np.random.default_rng(4)
    s = ca.SX.sym("s", 8)
    expr = clearance_expr(cfg.blade, s[0], s[1], s[2], s[3], s[4:8], h)
    f = ca.Function("c", [s], [expr])
    for _ in range(20):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        x, y, z, t = rng.uniform(-0.3, 0.3), rng.uniform(0, 45), rng.uniform(-0.3, 0.3), rng.uniform(0, 10)
        exact = clearances(cfg.blade, np.array([t]), np.array([x]), np.array([y]), np.array([z]), q[:, None], h)
        assert float(f(np.r_[x, y, z, t, q])) == pytest.approx(min(float(v[0]) for v in exact.values()), abs=1e-12)


def test_the_casings_fly_where_the_sphere_touches():
    sphere, hulled = _spar("sphere", still=True), _spar("casings", still=True)
    y = np.linspace(40.0, 46.0, 601)
    t, level = np.zeros_like(y), np.tile(_about_y(0.0)[:, None], (1, y.size))
    x, z = centre_line(sphere.blade, y, t)  # along the centre line
    hit = find_collision(sphere.blade, t, x, y, z)
    assert hit is not None and hit.y_m == pytest.approx(41.35, abs=0.02)  # the spar narrows to 0.5 m
    assert find_collision(hulled.blade, t, x, y, z, level, hull_of(hulled)) is None


def test_an_unknown_hull_names_the_field():
    with pytest.raises(InputError, match="blade.hull"):
        from_dict({"blade": {"hull": "box"}})


def test_a_mission_plans_with_the_hull_where_the_sphere_does_not_fit():
    from octospar.inspection import parse_mission
    from octospar.inspection.fly import mission_config
    from octospar.inspection.plan import plan

    for hull, fits in (("sphere", False), ("casings", True)):
        spec = parse_mission({"base": {"set": {"blade.hull": hull}}, "geometry": "spar", "stations": [{"depth_m": 44}]})
        cfg = mission_config(spec)
        if fits:
            assert plan(cfg.blade, spec, hull_of(cfg)).duration_s > 0
        else:
            with pytest.raises(InputError, match="does not fit at 44 m"):
                plan(cfg.blade, spec, hull_of(cfg))

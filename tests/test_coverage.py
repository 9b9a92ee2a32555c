"""The camera's coverage of the wall: what a cone of view sees, against geometry and a patch-by-patch check."""

import dataclasses
import json

import numpy as np
import pytest

import octospar
from octospar.environment import centre_line, geometry_of, use_geometry
from octospar.inspection.coverage import Coverage, coverage
from octospar.inspection.spec import Camera
from octospar.model.quaternion import rotation_np

LEVEL = [1.0, 0.0, 0.0, 0.0]


def _blade(geometry: str, still: bool = True):
    blade = use_geometry(octospar.load_config("octospar").blade, geometry)
    return dataclasses.replace(blade, deflection_x_m=0.0, deflection_z_m=0.0) if still else blade


def _hover(y: float, q=LEVEL, x: float = 0.0, z: float = 0.0):
    return [0.0, 1.0], [[x, y, z]] * 2, [q] * 2


@pytest.mark.parametrize("fov, reach", [(60.0, 2.0), (70.0, 0.6), (40.0, 0.55)])
def test_a_camera_facing_the_duct_wall_sees_the_disc_its_cone_and_range_cut(fov, reach):
    blade = _blade("duct")
    c = coverage(blade, Camera(direction=(1, 0, 0), fov_deg=fov, range_m=reach), *_hover(10.0), (8, 12), patch_m=0.025)
    d = 0.5  # the +x wall from the centre line
    radius = min(d * np.tan(np.radians(fov / 2)), np.sqrt(reach**2 - d**2))
    assert c.seen_area_m2 == pytest.approx(np.pi * radius**2, rel=0.1)
    centres = c.patch_centres(blade)[c.seen]
    assert np.allclose(centres[:, 0], 0.5) and np.all(np.hypot(centres[:, 1] - 10, centres[:, 2]) < radius + 0.03)
    assert c.wall_area_m2 == pytest.approx(2 * (1.0 + 0.8) * 4, rel=1e-9)
    assert c.fraction == pytest.approx(c.seen_area_m2 / c.wall_area_m2)


def test_the_walls_move_with_the_blade_and_the_camera_is_counted_about_them():
    still, moving = _blade("duct"), _blade("duct", still=False)
    cam = Camera(direction=(1, 0, 0), fov_deg=60, range_m=2)
    t = np.linspace(0.0, 3.0, 301)
    cx, cz = centre_line(moving, np.full_like(t, 15.0), t)
    assert np.ptp(cx) > 0.05  # it does move
    p = np.column_stack([cx, np.full_like(t, 15.0), cz])
    a = coverage(moving, cam, t, p, np.tile(LEVEL, (len(t), 1)), (13, 17))
    b = coverage(still, cam, *_hover(15.0), (13, 17))
    assert a.seen.any() and np.array_equal(a.seen, b.seen)
    off = coverage(still, cam, t, p, np.tile(LEVEL, (len(t), 1)), (13, 17))  # the still walls: the swing counts
    assert not np.array_equal(off.seen, b.seen)


def test_a_range_short_of_every_wall_sees_nothing():
    blade = _blade("duct")  # nearest walls (floor, ceiling) 0.4 m from the centre line
    for direction in ((1, 0, 0), (0, 0, 1), (0, 1, 0)):
        c = coverage(blade, Camera(direction=direction, fov_deg=170, range_m=0.39), *_hover(10.0), (0, 20))
        assert c.fraction == 0.0 and not c.seen.any() and c.wall_area_m2 > 0


def test_a_wide_view_through_the_whole_span_sees_all_that_faces_it():
    blade = _blade("duct")
    t = np.linspace(0.0, 20.0, 2001)
    p = np.column_stack([np.zeros_like(t), t, np.zeros_like(t)])
    q = np.tile(LEVEL, (len(t), 1))
    ahead = coverage(blade, Camera(direction=(0, 1, 0), fov_deg=179, range_m=100), t, p, q, (0, 19.5))
    assert ahead.fraction > 0.99
    # looking at +x from the centre line: the +x wall and the +x halves of floor and ceiling face it
    across = coverage(blade, Camera(direction=(1, 0, 0), fov_deg=179, range_m=100), t, p, q, (0, 19.5))
    assert across.fraction == pytest.approx((0.8 + 2 * 0.5) / (2 * (1.0 + 0.8)), abs=0.02)
    x = across.patch_centres(blade)[..., 0]
    assert not across.seen[x < -0.01].any() and across.seen[x > 0.01].mean() > 0.98


def test_a_patch_behind_the_camera_is_not_seen():
    blade = _blade("duct")
    c = coverage(blade, Camera(direction=(0, 1, 0), fov_deg=170, range_m=5), *_hover(10.0), (5, 15))
    y = (c.depth_edges_m[:-1] + c.depth_edges_m[1:]) / 2
    assert not c.seen[y < 10].any() and c.seen[(y > 10.5) & (y < 14)].all()
    turned = coverage(blade, Camera(direction=(0, -1, 0), fov_deg=170, range_m=5), *_hover(10.0), (5, 15))
    assert not turned.seen[y > 10].any() and turned.seen[(y < 9.5) & (y > 6)].all()


def _quaternions(rng, n):
    q = rng.normal(size=(n, 4)) * [1.0, 0.3, 0.3, 0.6] + [2.0, 0, 0, 0]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _inward_normals(blade, centres):
    """The walls' inward unit normals at points on them, from the geometry's sizes alone."""
    g, e = geometry_of(blade), 1e-4
    ex, y, ez = centres[..., 0], centres[..., 1], centres[..., 2]
    (hx0, hz0), (hx1, hz1) = g.half_sizes(y - e), g.half_sizes(y + e)
    dz = (hz1 - hz0) / (2 * e)
    if g.shape == "circle":
        r = np.hypot(ex, ez)
        n = np.stack([-ex / r, dz, -ez / r], axis=-1)
    else:
        hx, hz = g.half_sizes(y)
        side = np.zeros(ex.shape, bool) if hx is None else np.isclose(np.abs(ex), hx) & (np.abs(ez) < hz - 1e-9)
        dx = np.zeros_like(dz) if hx is None else (hx1 - hx0) / (2 * e)
        n = np.stack([np.where(side, -np.sign(ex), 0.0), np.where(side, dx, dz), np.where(side, 0.0, -np.sign(ez))], -1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


@pytest.mark.parametrize("geometry", ["spar", "pipe", "thesis"])
def test_it_agrees_with_a_patch_by_patch_check(geometry):
    """Each patch against each sample with the model's own rotation matrix, on a short wandering flight."""
    blade, rng = _blade(geometry, still=False), np.random.default_rng(3)
    t = np.linspace(0.0, 2.0, 21)
    y = 12.0 + 1.5 * t
    cx, cz = centre_line(blade, y, t)
    p = np.column_stack([cx + rng.uniform(-0.15, 0.15, len(t)), y, cz + rng.uniform(-0.15, 0.15, len(t))])
    q = _quaternions(rng, len(t))
    cam = Camera(direction=(0.3, 1.0, -0.2), fov_deg=70, range_m=1.2)
    c = coverage(blade, cam, t, p, q, (11, 17), every_s=0.1, patch_m=0.2)
    centres = c.patch_centres(blade)
    normals, seen = _inward_normals(blade, centres), np.zeros(c.seen.shape, bool)
    for k in range(len(t)):
        axis = rotation_np(q[k]) @ (np.array(cam.direction) / np.linalg.norm(cam.direction))
        d = centres - np.array([p[k, 0] - cx[k], p[k, 1], p[k, 2] - cz[k]])
        dist = np.linalg.norm(d, axis=-1)
        cos = np.sum(d * axis, -1) / dist
        seen |= (dist <= cam.range_m) & (cos >= np.cos(np.radians(cam.fov_deg / 2))) & (np.sum(d * normals, -1) < 0)
    assert seen.any() and not seen.all()
    assert np.array_equal(seen, c.seen)


def test_fraction_is_a_fraction_and_the_same_inputs_give_the_same_coverage():
    blade, rng = _blade("spar", still=False), np.random.default_rng(7)
    for _ in range(3):
        t = np.linspace(0.0, 10.0, 1001)
        y = 10.0 + np.cumsum(rng.uniform(-0.02, 0.05, len(t)))
        cx, cz = centre_line(blade, y, t)
        p = np.column_stack([cx + 0.1 * np.sin(t), y, cz + 0.1 * np.cos(2 * t)])
        q = _quaternions(rng, len(t))
        cam = Camera(direction=tuple(rng.normal(size=3)), fov_deg=float(rng.uniform(20, 150)), range_m=1.0)
        a, b = (coverage(blade, cam, t, p, q, (9, 30)) for _ in range(2))
        assert 0.0 <= a.fraction <= 1.0 and a.seen_area_m2 <= a.wall_area_m2
        assert a.fraction == b.fraction and np.array_equal(a.seen, b.seen)


def test_wall_areas_follow_the_geometry():
    L = 6.0
    pipe = coverage(_blade("pipe"), Camera(), *_hover(3.0), (1, 1 + L))
    assert pipe.wall_area_m2 == pytest.approx(np.pi * 0.8 * L, rel=1e-9) and pipe.walls == ("wall",)
    tube_blade = _blade("thesis")
    tube = coverage(tube_blade, Camera(), *_hover(3.0), (1, 1 + L))
    hz = lambda y: tube_blade.wall_offset_m - tube_blade.wall_slope * y  # noqa: E731
    slant = np.sqrt(1 + tube_blade.wall_slope**2)
    exact = 2 * 2 * (hz(1 + L / 2) + 0.4) * L * slant  # floor and ceiling, each 2 (hz + 0.4) wide, linear in y
    assert tube.walls == ("floor", "ceiling") and tube.wall_area_m2 == pytest.approx(exact, rel=1e-9)
    spar = _blade("spar")
    coarse = coverage(spar, Camera(), *_hover(12.0), (5, 45))
    fine = coverage(spar, Camera(), *_hover(12.0), (5, 45), patch_m=0.02)
    ys = np.linspace(5, 45, 40001)
    hx, hzs = geometry_of(spar).half_sizes(ys)
    assert coarse.wall_area_m2 == pytest.approx(np.trapezoid(4 * (hx + hzs), ys), rel=2e-3)
    assert fine.wall_area_m2 == pytest.approx(coarse.wall_area_m2, rel=2e-3)
    assert coarse.seen.shape == (400, len(coarse.around_edges_m) - 1)


@pytest.mark.parametrize("geometry", ["spar", "pipe", "thesis"])
def test_the_patches_lie_on_the_walls_and_survive_json(geometry):
    blade = _blade(geometry)
    c = coverage(blade, Camera(direction=(1, 1, 0)), *_hover(12.0), (10, 14))
    centres = c.patch_centres(blade)
    hx, hz = geometry_of(blade).half_sizes(centres[..., 1])
    if geometry == "pipe":
        assert np.allclose(np.hypot(centres[..., 0], centres[..., 2]), hz)
    elif geometry == "thesis":
        assert np.allclose(np.abs(centres[..., 2]), hz) and np.all(np.abs(centres[..., 0]) <= hz + 0.4)
    else:
        assert np.allclose(np.maximum(np.abs(centres[..., 0]) / hx, np.abs(centres[..., 2]) / hz), 1.0)
    back = Coverage.from_dict(json.loads(json.dumps(c.to_dict())))
    assert np.array_equal(back.seen, c.seen) and back.fraction == c.fraction and back.walls == c.walls
    np.testing.assert_allclose(back.patch_centres(blade), centres, atol=1e-5)
    assert set("".join(c.to_dict()["seen"])) <= {"0", "1"}


def test_a_wall_seen_from_outside_is_not_seen():
    """The facing test: from beyond the +x wall, looking back across, only the -x wall's inside faces the camera."""
    blade = _blade("duct")
    cam = Camera(direction=(-1, 0, 0), fov_deg=60, range_m=3)
    c = coverage(blade, cam, *_hover(10.0, x=0.7), (8, 12), patch_m=0.05)
    x = c.patch_centres(blade)[..., 0]
    assert c.seen[np.isclose(x, -0.5)].any() and not c.seen[np.isclose(x, 0.5)].any()

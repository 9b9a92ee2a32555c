"""The exported C controllers (``octospar.export``) compute what the Python controllers compute."""

import dataclasses
import functools
import json
import shutil
import subprocess

import numpy as np
import pytest

from octospar.errors import InputError
from octospar.export import export_c
from octospar.params import Config, preset
from octospar.studies.flights import fly

needs_cc = pytest.mark.skipif(shutil.which("cc") is None or shutil.which("make") is None,
                              reason="building the exported C needs `cc` and `make` on PATH")  # fmt: skip
STATUS = {"ok": 0, "max_iter": 1, "qp_failed": 2, "nonfinite": 3}


def cascade(name: str) -> Config:
    """The preset flown with the cascade (``octospar`` flies the pose NMPC by default)."""
    cfg = preset(name)
    return dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, controller="cascade"))


@functools.cache
def recorded(name: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """2 s of stabilisation at 30 % disturbance: per controller the inputs of every call (attitude:
    w, q, tau_ext; position: the OCP's p) and Python's [command, status, iterations]."""
    calls: dict[str, tuple[list, list]] = {"attitude": ([], []), "position": ([], [])}

    def instrument(loop) -> None:
        att, horizon = loop.controller.att, loop.controller.pos.horizon
        step, solve = att.step, horizon.solve

        def att_step(w, q, tau_ext=None):
            u, info = step(w, q, tau_ext)
            calls["attitude"][0].append(np.r_[w, q, np.zeros(3) if tau_ext is None else tau_ext])
            calls["attitude"][1].append(np.r_[u, STATUS[info.status], info.iterations])
            return u, info

        def pos_solve(p):
            u, info = solve(p)
            calls["position"][0].append(np.array(p))
            calls["position"][1].append(np.r_[u, STATUS[info.status], info.iterations])
            return u, info

        att.step, horizon.solve = att_step, pos_solve

    fly(cascade(name), "stabilization", disturbance=30, duration_s=2.0, instrument=instrument)
    return {k: (np.array(rows), np.array(out)) for k, (rows, out) in calls.items()}


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """export_c(controller, cascade(name)) into a folder of its own, once per module."""
    return functools.cache(lambda name, controller: export_c(controller, cascade(name),
                                                             tmp_path_factory.mktemp(f"{name}_{controller}")))  # fmt: skip


def replay(example, rows: np.ndarray) -> np.ndarray:
    """The example's ``--stdin`` output for the rows (numbers written so they read back exactly)."""
    text = "".join(" ".join(repr(float(x)) for x in row) + "\n" for row in rows)
    proc = subprocess.run([str(example), "--stdin"], input=text, capture_output=True, text=True, check=True, timeout=60)
    return np.array([[float(x) for x in line.split()] for line in proc.stdout.splitlines()])


@needs_cc
@pytest.mark.parametrize(("name", "controller"), [("thesis", "attitude"), ("thesis", "position"),
                                                  ("octospar", "attitude")])  # fmt: skip
def test_exported_controller_matches_python(exported, name, controller):
    rows, py = recorded(name)[controller]
    result = exported(name, controller)
    assert result.library is not None and result.library.is_file() and result.header.is_file()
    c = replay(result.example, rows)
    nu = py.shape[1] - 2
    assert c.shape == py.shape and len(c) > 10
    scale = np.abs(py[:, :nu]).max()
    assert scale > 0  # the flight did command something
    np.testing.assert_allclose(c[:, :nu], py[:, :nu], rtol=1e-8, atol=1e-8 * scale)
    np.testing.assert_array_equal(c[:, nu:], py[:, nu:])  # the same statuses and SQP iterations


@needs_cc
def test_example_demo_and_bench(exported):
    result = exported("thesis", "attitude")
    json.dumps(result.to_dict())
    assert set(result.to_dict()) == {"dir", "library", "example", "header"}
    demo = subprocess.run([str(result.example)], capture_output=True, text=True, check=True, timeout=60).stdout
    assert "tau_x [Nm]" in demo and len(demo.splitlines()) > 10
    bench = subprocess.run([str(result.example), "--bench", "50"], capture_output=True, text=True, check=True)
    timing = json.loads(bench.stdout)
    assert timing["calls"] == 50 and 0 < timing["p50_us"] <= timing["p99_us"]


def test_pose_export_writes_the_sources(tmp_path):
    result = export_c("pose", preset("octospar"), tmp_path, build=False)
    assert result.library is None and result.example.name == "example.c"
    header = result.header.read_text()
    assert "#define OCTO_POSE_P_X 0" in header and "int octo_pose_solve(" in header
    for name in ("octo_pose.c", "octo_pose_rti.c", "Makefile", "README.md"):
        assert (tmp_path / name).is_file()
    blocked = dataclasses.replace(preset("octospar"), pose_mpc=dataclasses.replace(
        preset("octospar").pose_mpc, Nc=4, move_steps=2, solver="condensed"))  # fmt: skip
    result = export_c("pose", blocked, tmp_path / "blocked", build=False)  # the condensed SQP, as it flies
    assert (tmp_path / "blocked" / "octo_pose_casadi.c").is_file()


class Turning:
    """The flight's trajectory with an attitude: a yaw about z at 2.5 rad/s from level at t = 0."""

    def __init__(self, trajectory):
        self.trajectory = trajectory

    def __getattr__(self, name):  # lookahead, preview, velocity, acceleration: the flight's
        return getattr(self.trajectory, name)

    def attitude(self, t):
        t = np.asarray(t)
        return np.stack([np.cos(1.25 * t), 0 * t, 0 * t, np.sin(1.25 * t)], axis=-1)


def pose_problems(cfg: Config, attitude: bool) -> tuple[np.ndarray, np.ndarray]:
    """The pose NMPC's p of every solve of 1.5 s of the spar's worst case x10 (its trajectory :class:`Turning`
    if ``attitude``), and Python's [command, status, iterations]."""
    rows, out = [], []

    def instrument(loop) -> None:
        solve, step = loop.controller.horizon.solve, loop.controller.step

        def recorded_solve(p):
            u, info = solve(p)
            rows.append(np.array(p))
            out.append(np.r_[u, STATUS[info.status], info.iterations])
            return u, info

        loop.controller.horizon.solve = recorded_solve
        if attitude:
            loop.controller.step = lambda t, estimate, trajectory: step(t, estimate, Turning(trajectory))

    fly(cfg, "worst-case", disturbance=10, geometry="spar", duration_s=1.5, seed=10_202, instrument=instrument)
    return np.array(rows), np.array(out)


@needs_cc
def test_exported_pose_nmpc_is_bitwise_the_python_one(tmp_path):
    cfg = preset("octospar")
    rows, out = pose_problems(cfg, attitude=False)
    result = export_c("pose", cfg, tmp_path)
    c = replay(result.example, rows)
    assert len(c) == len(out) >= 100
    np.testing.assert_array_equal(c, out)  # every command bit for bit, statuses and iterations
    rows, out = pose_problems(cfg, attitude=True)  # the attitude reference, through q0 = 0 at 1.26 s
    q = rows[:, 9:13]
    assert np.sum(np.sum(q[1:] * q[:-1], axis=1) < 0) == 1  # x's quaternion changed hemisphere, once
    np.testing.assert_array_equal(replay(result.example, rows), out)
    bench = json.loads(subprocess.run([str(result.example), "--bench", "50"], capture_output=True, text=True,
                                      check=True).stdout)  # fmt: skip
    assert bench["calls"] == 50 and 0 < bench["p50_us"] <= bench["p99_us"]


def test_unknown_controller_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="unknown controller 'yaw'") as err:
        export_c("yaw", preset("thesis"), tmp_path)
    assert err.value.field == "controller"

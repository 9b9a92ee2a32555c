import json

import numpy as np
import pytest
import scipy.io

from octospar.design import vehicle_of
from octospar.params import preset
from octospar.sim.openloop import run_openloop, with_options
from octospar.sim.simulator import InitialState, Simulator


def test_result_saves_npz_csv_mat(tmp_path):
    r = run_openloop(
        with_options(preset("thesis"), disturbance=1.0, walls=False),
        vehicle_of(preset("thesis")),
        (0, 0.1, 0, 0, 0, 0),
        duration_s=0.2,
    )
    paths = r.save(tmp_path / "run")
    npz = np.load(paths[0])
    np.testing.assert_array_equal(npz["y"], r.x[:, 4])
    header = paths[1].read_text().splitlines()[0].split(",")
    assert header[:5] == ["t", "vx", "vy", "vz", "x"]
    mat = scipy.io.loadmat(paths[2])
    np.testing.assert_allclose(mat["q0"].ravel(), r.x[:, 9])
    assert json.loads(paths[3].read_text())["info"]["seed"] == 0


def test_nan_state_is_a_divergence_event():
    sim = Simulator(with_options(preset("thesis"), disturbance=0.0), vehicle_of(preset("thesis")))
    start = InitialState.hover_at()
    start.x[0] = np.nan
    r = sim.run(1.0, initial=start, commands=np.zeros(8))
    assert [e.kind.value for e in r.events] == ["divergence"]
    assert r.t[-1] < 0.01


def test_nonfinite_command_is_recorded_and_held():
    class Bad:
        def __init__(self):
            self.n = 0

        def step(self, t, m):
            self.n += 1
            return np.full(8, np.nan) if self.n == 5 else np.full(8, 4.0) * np.sign(np.arange(8) % 2 - 0.5)

    sim = Simulator(with_options(preset("thesis"), disturbance=0.0, walls=False), vehicle_of(preset("thesis")))
    r = sim.run(0.2, initial=InitialState.hover_at(), controller=Bad())
    assert [e.kind.value for e in r.events] == ["nonfinite_command"]
    assert np.all(np.isfinite(r.x))


def test_controller_is_called_at_the_sensor_rate():
    calls = []

    class Count:
        def step(self, t, m):
            calls.append(t)
            return np.zeros(8)

    sim = Simulator(with_options(preset("thesis"), disturbance=0.0, walls=False), vehicle_of(preset("thesis")))
    sim.run(1.0, initial=InitialState.hover_at(), controller=Count())
    assert len(calls) == 100
    np.testing.assert_allclose(np.diff(calls), 0.01)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--wrench", "1", "2", "3", "4", "5"], "requires 6 arguments"),
        (["--duration", "-1"], "--duration: must be > 0 s"),
        (["--case", "loop"], "--case: unknown case 'loop'"),
        (["--disturbance", "-2"], "--disturbance: must be >= 0"),
    ],
)
def test_openloop_bad_input(cli, args, message):
    code, out, err = cli("openloop", *args)
    assert code == 2 and out == "" and err.count("\n") == 1 and message in err


def test_openloop_json_negative_wrench(cli_json):
    out = cli_json("openloop", "--wrench", "-0.1", "0", "0", "0", "0", "0", "--duration", "1", "--ideal",
                   "--no-walls")  # fmt: skip
    assert set(out["final_state"]) == {"vx", "vy", "vz", "x", "y", "z", "p", "q", "r", "q0", "q1", "q2", "q3"}
    assert out["final_state"]["x"] < 0 and abs(out["final_state"]["y"]) < 1e-9
    assert out["events"] == [] and out["elapsed_s"] > 0


def test_openloop_cases_and_plots(cli, tmp_path):
    code, _, err = cli("openloop", "--case", "drop", "--duration", "1", "--plots", str(tmp_path), "--out",
                       str(tmp_path / "run"))  # fmt: skip
    assert code == 0, err
    assert (tmp_path / "drop_rotor_model.png").exists() and (tmp_path / "run" / "timeseries.mat").exists()


def test_bandwidth_and_demo_cli(cli_json):
    bw = cli_json("bandwidth")
    assert round(bw["translational_rad_s"], 1) == 1.6 and round(bw["rotational_rad_s"], 1) == 29.4
    demo = cli_json("ground-effect-demo")
    assert demo["collided"] and demo["events"][0]["wall"] == "ceiling"


def test_no_hover_flag_drops(cli_json):
    out = cli_json("openloop", "--no-hover", "--duration", "0.5", "--ideal", "--no-walls")
    assert out["final_state"]["z"] == pytest.approx(-9.8 * 0.5**2 / 2, rel=0.2)

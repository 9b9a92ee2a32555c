"""The Python API at the package's top level, blocks of one's own, and the examples that use them."""

import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import octospar
from octospar.control.allocation import Allocator
from octospar.errors import InputError
from octospar.studies.flights import fly as fly_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


class Hover(octospar.WrenchController):
    """A PD on position with feed-forward, and a level attitude: the control law alone."""

    def wrench(self, t, est, ref):
        v_ref, p_ref = np.split(ref.preview(t, 1, self.sample_time_s)[0], 2)
        force = self.mass_kg * (25 * (p_ref - est.p) + 10 * (v_ref - est.v)) + [0, 0, self.weight_N]
        return self.body_wrench(est, force - est.wrench_ext[:3], self.level_torque(est))


def test_load_config_takes_a_preset_a_mapping_a_file_or_a_config(tmp_path):
    assert octospar.preset() == octospar.load_config() == octospar.load_config("octospar")
    assert octospar.load_config("thesis") == octospar.preset("thesis") != octospar.preset()
    mapped = octospar.load_config({"pose_mpc": {"R": 2.0}})
    assert mapped.pose_mpc.R == 2.0 and mapped.loop == octospar.preset().loop  # over the default preset
    (tmp_path / "c.yaml").write_text("preset: matched\nvehicle: {mass_kg: 0.9}\n")
    loaded = octospar.load_config(tmp_path / "c.yaml")
    assert loaded.vehicle.mass_kg == 0.9 and loaded.ukf == octospar.preset("matched").ukf
    assert octospar.load_config(loaded) is loaded
    with pytest.raises(InputError, match="'nosuch' is neither a preset"):
        octospar.load_config("nosuch")
    with pytest.raises(InputError, match="vehicle.mas_kg: unknown key"):
        octospar.load_config({"vehicle": {"mas_kg": 1}})


def test_a_controller_class_of_ones_own_flies_saves_and_replays(tmp_path, cli):
    flight = octospar.fly(None, "worst-case", geometry="spar", disturbance=10, duration_s=3.0, seed=4,
                          controller=Hover)  # fmt: skip
    m = flight.metrics
    assert m["end_reason"] == "completed" and m["distance_m"] > 1.5  # the ramp starts at 1 s, 1 m/s
    assert 0.0 < m["peak_pos_error_m"] < 0.15 and m["own_blocks"] == {"controller": f"{__name__}.Hover"}
    assert type(flight.loop.controller) is Hover and flight.loop.controller.summary()["custom"]["calls"] == 300
    folder = flight.save(tmp_path / "run")
    html = octospar.replay(folder)
    assert html == folder / "replay.html" and html.stat().st_size > 1e5
    code, out, _ = cli("replay", str(folder), "--out", str(tmp_path / "r.html"))
    assert code == 0 and (tmp_path / "r.html").is_file()
    again = octospar.refly(folder)  # this test module can be imported, so the class is found again
    assert again.metrics["peak_pos_error_m"] == m["peak_pos_error_m"]
    (folder / "flight.json").write_text((folder / "flight.json").read_text().replace(__name__, "no_such_module"))
    code, _, err = cli("refly", str(folder))
    assert code == 2 and err.count("\n") == 1 and "a controller of one's own, no_such_module.Hover" in err, err


def test_a_block_object_flies_as_its_configured_twin():
    """The pinv allocator passed in as an object gives the same flight as ``loop.allocator: pinv``."""

    class Counting(Allocator):
        calls = 0

        def __call__(self, wrench):
            Counting.calls += 1
            return super().__call__(wrench)

    cfg = octospar.load_config({"loop": {"allocator": "pinv", "controller": "cascade"}})
    named = octospar.fly(cfg, "stabilization", duration_s=1.0, seed=2).metrics
    given = octospar.fly(cfg, "stabilization", duration_s=1.0, seed=2, allocator=Counting(octospar.design_vehicle(cfg)))
    assert given.metrics["sse"] == named["sse"] and given.metrics["peak_pos_error_m"] == named["peak_pos_error_m"]
    assert type(given.loop.allocator) is Counting and Counting.calls > 100  # it was the one flown
    with pytest.raises(InputError, match="unknown block slot 'planner'"):
        fly_scenario(cfg, "stabilization", duration_s=0.1, blocks={"planner": object()})


def test_a_controller_that_returns_nan_is_reported_not_flown():
    class Broken(Hover):
        def wrench(self, t, est, ref):
            return np.full(6, np.nan) if t > 0.5 else super().wrench(t, est, ref)

    m = octospar.fly(None, "stabilization", duration_s=1.0, controller=Broken).metrics
    failures = [e for e in m["events"] if e["type"] == "solver_failure"]
    assert failures and failures[0]["time_s"] > 0.5 and failures[0]["status"] == "nonfinite"


def test_the_lqr_example_flies_stabilisation():
    example = runpy.run_path(str(EXAMPLES / "lqr_controller.py"), run_name="example")
    m = example["main"](3.0)
    # within twice the thesis's NMPC cascade (stabilisation x10: about 0.06 m and 0.1, §7.4.1)
    assert m["end_reason"] == "completed" and 0 < m["peak_pos_error_m"] < 0.12 and 0 < m["peak_q_error"] < 0.2


def test_the_ten_line_script_flies_the_spar_and_its_folder_replays(tmp_path):
    script = EXAMPLES / "ten_lines.py"
    assert len(script.read_text().splitlines()) <= 10
    done = subprocess.run([sys.executable, str(script), "3"], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.startswith("completed"), done.stderr
    replay = subprocess.run([sys.executable, "-m", "octospar", "replay", "run-pd"], cwd=tmp_path,
                            capture_output=True, text=True)  # fmt: skip
    assert replay.returncode == 0 and (tmp_path / "run-pd" / "replay.html").is_file(), replay.stderr

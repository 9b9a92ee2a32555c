"""Results one can trust: blocks built from a belief (no truth, no faults), and seeds reserved for evaluation."""

import dataclasses
import textwrap
from pathlib import Path

import pytest

from octospar.design import vehicle_of
from octospar.loop import ClosedLoop, Reference, blocks
from octospar.params import Belief, Config, preset
from octospar.params.seeds import EVALUATION_SEED_MIN, is_reserved
from octospar.params.settings import WORLD_ONLY
from octospar.studies.tuning.spec import ObjectiveSpec, parse_tuning_spec


def test_a_belief_is_the_config_without_the_world():
    config_fields = {f.name for f in dataclasses.fields(Config)}
    belief_fields = {f.name for f in dataclasses.fields(Belief)}
    assert belief_fields == config_fields - set(WORLD_ONLY) and set(WORLD_ONLY) <= config_fields
    cfg = preset("octospar")
    b = cfg.belief()
    assert all(getattr(b, name) == getattr(cfg, name) for name in belief_fields)
    for name in WORLD_ONLY:
        with pytest.raises(AttributeError):
            getattr(b, name)


@pytest.mark.parametrize(("registry", "key", "reads"), [("CONTROLLERS", "cascade", "truth"),
                                                        ("DISTURBANCE_OBSERVERS", "wrench", "faults")])  # fmt: skip
def test_a_block_that_reads_the_world_fails_at_construction(monkeypatch, registry, key, reads):
    table = dict(getattr(blocks, registry))
    real = table[key]

    def peeking(cfg, *args):
        getattr(cfg, reads)  # a block that tries to learn the plant's parameters or the injected fault
        return real(cfg, *args)

    table[key] = peeking
    monkeypatch.setattr(blocks, registry, table)
    cfg = preset("octospar")
    cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, controller="cascade"),
                              faults=dataclasses.replace(cfg.faults, rotor=3))  # fmt: skip
    with pytest.raises(AttributeError, match=reads):
        ClosedLoop(cfg, vehicle_of(cfg), Reference(cfg.blade, 0.0))
    table[key] = real  # the same loop without the peeking block builds
    assert ClosedLoop(cfg, vehicle_of(cfg), Reference(cfg.blade, 0.0)).config == cfg.belief()


def test_a_block_that_reads_the_world_fails_at_type_check(tmp_path, monkeypatch):
    mypy_api = pytest.importorskip("mypy.api")
    monkeypatch.setenv("MYPYPATH", str(Path(__file__).resolve().parents[1] / "src"))  # the editable install's
    src = tmp_path / "leak.py"
    src.write_text(
        textwrap.dedent("""
        from octospar.params import Belief

        def peek(config: Belief) -> float:
            return config.truth.mass_scale
    """)
    )
    out, _, status = mypy_api.run([str(src), "--no-incremental", "--ignore-missing-imports", "--follow-imports=silent"])
    assert status == 1 and '"Belief" has no attribute "truth"' in out, out


def test_reserved_seeds_are_refused_by_tuning_and_calibration(cli):
    assert not is_reserved(EVALUATION_SEED_MIN - 1) and is_reserved(EVALUATION_SEED_MIN)
    spec = {"name": "t", "controller": "pose", "objective": {"kind": "peak", "seeds": [0, EVALUATION_SEED_MIN + 3]}}
    with pytest.raises(Exception, match=r"^spec: objective.seeds: seed 10003 is reserved for evaluation"):
        parse_tuning_spec(spec)
    spec["objective"]["seeds"] = [0, 9999]
    assert parse_tuning_spec(spec).objective.seeds == [0, 9999]
    # the best config's validation flights (tune --validate) rebuild the objective on reserved seeds
    assert ObjectiveSpec.model_validate({**spec["objective"], "seeds": [10000, 10001]}).seeds == [10000, 10001]
    code, _, err = cli("tune-ukf", "--seed", "10000")
    assert code == 2 and err.count("\n") == 1 and "--seed: seed 10000 is reserved for evaluation" in err, err
    code, _, err = cli("tune", "pose", "--seeds", "1,12345", "--trials", "1")
    assert code == 2 and err.count("\n") == 1 and "seed 12345 is reserved for evaluation" in err, err

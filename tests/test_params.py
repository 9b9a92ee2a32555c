import dataclasses
import json

import pytest
import yaml

from octospar.errors import InputError
from octospar.params import Config, from_dict, json_schema, load_config, preset, to_yaml


def test_thesis_preset_has_spec_values(thesis):
    v, r = thesis.vehicle, thesis.rotor
    assert (v.mass_kg, v.gravity_m_s2, v.drag_N_s_m, v.inertia_kg_m2) == (0.8422, 9.8, 0.5, (0.0028,) * 3)
    assert (r.K_F_N, r.K_tau_Nm) == (10.414, 0.1123)
    assert f"{r.kappa_m:.5f}" == "0.01078"
    assert (r.time_constant_s, r.dead_time_s, r.reversal_time_constant_s, r.reversal_duration_s) == (
        0.085, 0.02, 5.0, 0.18)  # fmt: skip
    assert v.positions()[:, 0] == pytest.approx([0.113 / 3**0.5] * 3)


def test_consistent_preset_uses_the_component_sum():
    assert preset("consistent").vehicle.mass_kg == pytest.approx(1.0186)


def test_yaml_round_trip(tmp_path, thesis):
    path = tmp_path / "c.yaml"
    path.write_text(to_yaml(thesis))
    assert load_config(path) == thesis


def test_partial_file_overrides_the_preset(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("vehicle:\n  mass_kg: 1.2\ndesign:\n  levels: 7\n")
    cfg = load_config(path)
    assert cfg.vehicle.mass_kg == 1.2 and cfg.design.levels == 7
    assert cfg.rotor == preset().rotor


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("vehicle:\n  mas_kg: 1.0\n", "vehicle.mas_kg: unknown key"),
        ("vehicle:\n  mass_kg: -1.0\n", "vehicle.mass_kg: Input should be greater than 0 (got -1.0)"),
        ("vehicle:\n  mass_kg: .nan\n", "vehicle.mass_kg: must be a finite number"),
        ("rotor:\n  K_F_N: .inf\n", "rotor.K_F_N: must be a finite number"),
        ("design:\n  levels: 1\n", "design.levels: Input should be greater than or equal to 2"),
        ("nonsense: 3\n", "nonsense: unknown key"),
        ("vehicle: [1, 2\n", "line 2"),
        ("preset: nosuch\n", "unknown preset 'nosuch'"),
        ("design:\n  pair_signs: [[1, 1]]\n", "design.pair_signs has 1 pairs but the vehicle has 8 rotors"),
    ],
)
def test_bad_config_names_the_field(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_config(path)
    assert message in str(info.value)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    "text", ["vehicle:\n  mass_kgg: 1\n", "vehicle:\n  mass_kg: -0.5\n", "vehicle:\n  mass_kg: .nan\n"]
)
@pytest.mark.parametrize("command", ["design", "feasibility", "rotors", "sizing", "mission"])
def test_every_command_rejects_a_bad_config_with_exit_2(tmp_path, cli, text, command):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    code, out, err = cli(command, "--config", str(path))
    assert code == 2
    assert err.startswith(f"error: {path}: vehicle.mass_kg") and err.count("\n") == 1
    assert out == ""


def test_config_show_and_schema(cli, thesis):
    code, out, _ = cli("config", "show", "thesis")
    assert code == 0 and from_dict(yaml.safe_load(out)) == thesis
    code, out, _ = cli("config", "schema")
    schema = json.loads(out)
    assert code == 0 and {"vehicle", "rotor", "design"} <= set(schema["properties"])
    assert schema == json_schema()


def test_unknown_preset_on_the_command_line(cli):
    code, _, err = cli("config", "show", "nosuch")
    assert code == 2 and "unknown preset 'nosuch'" in err


def test_configs_are_frozen(thesis):
    with pytest.raises(dataclasses.FrozenInstanceError):
        thesis.vehicle.mass_kg = 2.0
    assert isinstance(thesis, Config)

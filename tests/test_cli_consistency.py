"""The command line's rough edges of issue 24, each with a test that fails if it comes back: one default
preset, --preset wherever --config is, choices checked and listed, "did you mean", errors that name the
option as typed, --version and -h, --out and --workers with one meaning each, notices while compiling."""

import json
import re
import typing
from pathlib import Path

import pytest
import typer

from octospar.cli import app as cli_app
from octospar.cli.main import app, show_notices

ROOT = Path(__file__).resolve().parents[1]


def commands():
    """Every leaf command as (name, click command)."""

    def leaves(cmd, prefix=""):
        subs = getattr(cmd, "commands", None)
        if subs is None:
            yield prefix.strip(), cmd
            return
        for name, sub in subs.items():
            yield from leaves(sub, f"{prefix} {name}")

    return list(leaves(typer.main.get_command(app)))


def options(cmd) -> set[str]:
    return {o for p in cmd.params for o in [*getattr(p, "opts", []), *getattr(p, "secondary_opts", [])]}


def test_version_and_short_help(cli):
    from octospar import __version__

    code, out, _ = cli("--version")
    assert code == 0 and out == f"octospar {__version__}\n"
    for args in (["-h"], ["fly", "-h"], ["config", "show", "-h"]):
        code, out, err = cli(*args)
        assert code == 0 and out.startswith("Usage: octospar") and err == "", args


def test_one_default_preset_for_the_library_and_every_command(tmp_path, cli):
    import octospar
    from octospar.params import from_dict, load_config, preset
    from octospar.params.config import DEFAULT_PRESET

    assert DEFAULT_PRESET == octospar.DEFAULT_PRESET == "octospar"
    octo = preset("octospar")
    bare = tmp_path / "bare.yaml"
    bare.write_text("vehicle:\n  mass_kg: 0.8422\n")  # no preset: line
    assert preset() == from_dict({}) == load_config(bare) == load_config(None) == octo
    code, out, _ = cli("config", "show", "--config", str(bare), "--json")
    assert code == 0 and from_dict(json.loads(out)) == octo
    code, out, _ = cli("config", "show", "--json")
    assert code == 0 and from_dict(json.loads(out)) == octo
    # every command that reads a config takes --preset beside --config
    missing = [name for name, c in commands() if "--config" in options(c) and "--preset" not in options(c)
               and name != "config show"]  # fmt: skip  # its NAME is the preset
    assert not missing, f"--config without --preset: {missing}"


def test_design_numbers_are_the_same_under_both_presets(cli_json):
    """The design sections are the thesis's in both presets, so the thesis's tables reproduce by default."""
    assert cli_json("sizing") == cli_json("sizing", "--preset", "thesis")
    assert (
        cli_json("design", "--levels", "5", "--no-refine")["design"]["cam"]
        == cli_json("design", "--levels", "5", "--no-refine", "--preset", "thesis")["design"]["cam"]
    )


def test_preset_and_config_file_must_not_disagree(cli):
    matched = str(ROOT / "configs" / "matched.yaml")
    code, out, err = cli("config", "show", "octospar", "--config", matched)
    assert code == 2 and out == "" and "says `preset: matched`" in err and err.count("\n") == 1
    code, out, err = cli("sizing", "--preset", "thesis", "--config", matched)
    assert code == 2 and err.startswith("error: --preset: 'thesis' asked for, but") and err.count("\n") == 1
    code, out, _ = cli("config", "show", "matched", "--config", matched, "--json")
    assert code == 0
    code, out2, _ = cli("config", "show", "--config", matched, "--json")  # the file's own preset
    assert code == 0 and out == out2


def test_errors_name_the_option_as_typed(cli):
    code, out, err = cli("design", "--levels", "0")
    assert code == 2 and err == "error: --levels: Input should be greater than or equal to 2 (got 0)\n"
    code, _, err = cli("tune-ukf", "--levels", "1")
    assert code == 2 and err.startswith("error: --levels: ") and "ukf_tuning" not in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["fyl"], "No such command 'fyl'. Did you mean 'fly'?"),
        (["fly", "stabilization", "--durration", "3"], "No such option: --durration (Possible options: --duration)"),
        (["fly", "stabilisaton"], "SCENARIO: unknown scenario 'stabilisaton' (did you mean 'stabilization'?)"),
        (["fly", "normal", "--preset", "tesis"], "--preset: unknown preset 'tesis' (did you mean 'thesis'?)"),
        (["config", "show", "matchd"], "NAME: unknown preset 'matchd' (did you mean 'matched'?)"),
        (["openloop", "--case", "rol"], "--case: unknown case 'rol' (did you mean 'roll'?); choose one of: hover,"),
        (["tune", "atitude"], "CONTROLLER: unknown controller 'atitude' (did you mean 'attitude'?)"),
        (["tune", "pose", "--mode", "surogate"], "--mode: unknown mode 'surogate' (did you mean 'surrogate'?)"),
        (["tune", "pose", "--sampler", "tpee"], "--sampler: unknown sampler 'tpee' (did you mean 'tpe'?)"),
        (["tune", "pose", "--objective", "reech"], "--objective: unknown objective 'reech' (did you mean 'reach'?)"),
        (["tune", "pose", "--compare", "eiplus,rnadom"], "--compare: unknown sampler 'rnadom' (did you mean"),
        (["export-c", "--out", "x", "--controller", "poze"], "--controller: unknown controller 'poze'"),
        (["mission", "--compare", "thesis,matchd"], "--compare: unknown preset 'matchd' (did you mean 'matched'?)"),
        (["fly", "normal", "--disturbance", "ten"], "--disturbance: expected a number such as 10 or x10"),
    ],
)
def test_did_you_mean(cli, args, message):
    code, out, err = cli(*args)
    assert code == 2 and out == "" and err.count("\n") == 1 and message in err, err


def test_unknown_config_key_suggests_the_field(tmp_path, cli):
    bad = tmp_path / "bad.yaml"
    bad.write_text("vehicle:\n  mas_kg: 1\nloop:\n  controler: pose\n")
    code, _, err = cli("sizing", "--config", str(bad))
    assert code == 2 and err.strip().endswith("vehicle.mas_kg: unknown key (did you mean 'mass_kg'?) (and 1 more)")
    bad.write_text("loop:\n  controler: pose\n")
    code, _, err = cli("sizing", "--config", str(bad))
    assert err.strip().endswith("loop.controler: unknown key (did you mean 'controller'?)")
    bad.write_text("vehicel: {}\n")
    code, _, err = cli("sizing", "--config", str(bad))
    assert err.strip().endswith("vehicel: unknown key (did you mean 'vehicle'?)")


def test_fixed_choices_are_listed_in_the_help(cli):
    expected = {
        ("fly", "SCENARIO"): "stabilization|normal|worst-case",
        ("tune", "CONTROLLER"): "attitude|position|pose",
        ("tune", "--mode"): "closed-loop|surrogate",
        ("tune", "--sampler"): "eiplus|tpe|random|gp",
        ("tune", "--objective"): "eq7.6|eq7.12|peak|reach",
        ("openloop", "--case"): "hover|force-x|force-y|force-z|roll|pitch|yaw|drop",
        ("export-c", "--controller"): "attitude|position|pose",
    }
    for (command, option), listed in expected.items():
        code, out, _ = cli(*command.split(), "--help")
        line = " ".join(out.split())
        assert code == 0 and f"{option} <{listed}>" in line, (command, option)
    code, out, _ = cli("config", "show", "--help")
    assert all(name in out for name in ("thesis", "table", "consistent", "matched", "octospar"))


def test_the_choices_are_the_librarys():
    from octospar.cli import design_cmds, flight_cmds, plant_cmds, tune_cmds
    from octospar.export import CONTROLLERS
    from octospar.params.config import PRESETS
    from octospar.sim.openloop import CASES
    from octospar.studies.flights import SCENARIOS
    from octospar.studies.tuning.spec import Kind, TuningSpec

    assert cli_app.PRESET_NAMES == tuple(PRESETS) == typing.get_args(cli_app.PresetName)
    assert flight_cmds.SCENARIO_NAMES == tuple(SCENARIOS) == typing.get_args(flight_cmds.Scenario)
    assert plant_cmds.CASE_NAMES == tuple(CASES) == typing.get_args(plant_cmds.Case)
    fields = TuningSpec.model_fields
    assert tune_cmds.CONTROLLERS == typing.get_args(fields["controller"].annotation) == tuple(CONTROLLERS)
    assert tune_cmds.MODES == typing.get_args(fields["mode"].annotation) == typing.get_args(tune_cmds.Mode)
    assert tune_cmds.SAMPLERS == typing.get_args(fields["sampler"].annotation)
    assert tune_cmds.OBJECTIVES == typing.get_args(Kind) == typing.get_args(tune_cmds.Objective)
    assert design_cmds.PRESET_NAMES == cli_app.PRESET_NAMES


def test_help_shows_no_types_and_no_flag_that_cannot_be_turned_off(cli):
    import click

    for name, cmd in commands():
        code, out, _ = cli(*name.split(), "--help")
        assert code == 0, name
        assert "[default: True]" not in " ".join(out.split()), name  # a flag shown as on that nothing turns off
        ctx = click.Context(cmd, info_name=name)
        for p in cmd.params:
            assert p.help, (name, p.name)  # --seed had none
            if p.param_type_name != "option" or "--geometry" in p.opts:  # --geometry: being reworked elsewhere
                continue
            shown = p.get_help_record(ctx)[0]
            for leak in ("list[", "range>", "float,float", "<int>", "<float>", "<str>", "<path>"):
                assert leak not in shown, (name, shown)


def test_stabilisation_and_x10_are_read(cli_json):
    m = cli_json("fly", "stabilisation", "--disturbance", "x10", "--duration", "0.2", "--preset", "thesis")
    assert m["scenario"] == "stabilization" and m["disturbance"] == 10.0
    assert cli_app.multiplier("×30") == cli_app.multiplier("X30") == cli_app.multiplier("30") == 30.0


def test_out_is_a_folder_and_a_name_with_the_suffix_is_the_file(tmp_path, cli):
    code, out, err = cli("design", "--levels", "5", "--no-refine", "--out", str(tmp_path / "d"), "--json")
    assert code == 0, err
    assert (
        json.loads(out)["vehicle"] == str(tmp_path / "d" / "vehicle.json") and (tmp_path / "d/vehicle.json").is_file()
    )
    code, out, err = cli("design", "--levels", "5", "--no-refine", "--out", str(tmp_path / "v.json"), "--json")
    assert code == 0 and (tmp_path / "v.json").is_file()  # as before --out was a folder
    assert cli_app.out_file(tmp_path / "r", "replay.html") == tmp_path / "r" / "replay.html"
    assert cli_app.out_file(tmp_path / "x.HTML", "replay.html") == tmp_path / "x.HTML"
    assert cli_app.out_file(tmp_path / "u.yml", "ukf.yaml") == tmp_path / "u.yml"
    for name, cmd in commands():  # every --out says which it is
        for p in cmd.params:
            if "--out" in getattr(p, "opts", []):
                assert p.metavar == "DIR" and ("folder" in p.help.lower() or "DIR/" in p.help), name


def test_workers_mean_flights_at_once_everywhere(tmp_path, cli, monkeypatch):
    import octospar.studies.campaign as campaign
    import octospar.studies.tuning as tuning

    seen = {}

    class Stop(Exception):
        pass

    def record(key):
        def fake(*args, **kwargs):
            seen[key] = kwargs["workers"]
            raise Stop

        return fake

    monkeypatch.setattr(campaign, "run_campaign", record("campaign"))
    monkeypatch.setattr(tuning, "tune", record("tune"))
    spec = tmp_path / "c.yaml"
    spec.write_text("name: w\nflight: {duration_s: 0.1}\naxes: {seed: [0]}\n")
    for args, key, lib in ((["campaign", str(spec), "--workers", "1", "--json"], "campaign", 0),
                           (["campaign", str(spec), "--workers", "3", "--json"], "campaign", 3),
                           (["tune", "pose", "--workers", "0", "--trials", "1", "--json"], "tune", 1),
                           (["tune", "pose", "--workers", "2", "--trials", "1", "--json"], "tune", 2)):  # fmt: skip
        with pytest.raises(Stop):
            cli(*args, "--out", str(tmp_path / key))
        assert seen[key] == lib, args
    for name, cmd in commands():
        for p in cmd.params:
            if "--workers" in getattr(p, "opts", []):
                assert "at once" in p.help and "one after another" in p.help, name


def test_json_schema_has_the_preset_and_the_shipped_configs_validate(tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    import yaml

    from octospar.params import json_schema
    from octospar.params.config import PRESETS

    schema = json_schema()
    assert schema["properties"]["preset"]["enum"] == list(PRESETS)
    files = sorted((ROOT / "configs").glob("*.yaml"))
    assert files
    for path in files:
        jsonschema.validate(yaml.safe_load(path.read_text()), schema)  # an editor would accept them
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"preset": "nosuch"}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"vehicle": {"mas_kg": 1}}, schema)


def test_the_readme_names_only_options_the_commands_take():
    """Every `octospar CMD --option` in the README's command blocks is an option of CMD."""
    by_name = dict(commands())
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```sh\n(.*?)```", text, flags=re.S)
    checked = 0
    for line in (ln.split("#")[0].split() for b in blocks for ln in b.splitlines()):
        if len(line) < 2 or line[0] != "octospar":
            continue
        name = " ".join(line[1:3]) if " ".join(line[1:3]) in by_name else line[1]
        assert name in by_name, line
        for word in line[2:]:
            if word.startswith("--") and word not in ("--help", "--version"):
                assert word.split("=")[0] in options(by_name[name]), (name, word)
                checked += 1
    assert checked > 20


def test_notices_are_shown_by_the_command_line_only(capsys, monkeypatch):
    import shutil

    import casadi as ca

    from octospar.model import codegen

    show_notices()
    monkeypatch.setattr(codegen, "_ANNOUNCED", [False])
    codegen._notice("pose_ocp_rj_0123456789abcdef", 3_300_000, Path("/cache/mpc"))
    err = capsys.readouterr().err
    assert err == ("note: compiling the model's functions to C (first run only, cached in /cache)\n"
                   "note: compiling the pose NMPC to C (3.3 MB of code): 1-3 minutes, once\n")  # fmt: skip
    monkeypatch.setattr(codegen, "_WARNED_UNCOMPILED", [False])
    monkeypatch.setattr(shutil, "which", lambda name: None)
    x = ca.SX.sym("x")
    fn = codegen.content_named(ca.Function("twice", [x], [2 * x]))
    assert codegen._compile(fn, "test") is None and codegen._compile(fn, "test") is None
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("warning: no C compiler (gcc or cc) found: running uncompiled")


def test_bench_times_a_preset_as_it_does_a_file(cli, monkeypatch):
    from octospar.params import load_config, preset
    from octospar.studies import bench

    calls = []

    def case(name, *args):
        (path,) = [a for a in args if isinstance(a, str) and a.endswith(".yaml")]  # read while it exists
        calls.append((name, load_config(path)))
        return {}

    monkeypatch.setattr(bench, "in_subprocess", case)
    code, out, err = cli("bench", "--preset", "thesis", "--quick")
    assert code == 0, err
    data = json.loads(out)
    assert data["preset"] == "thesis" and data["config"] is None
    assert {case for case, _ in calls} == {"design", "plant", "estimation", "flight"}
    assert all(cfg == preset("thesis") for _, cfg in calls)  # every case times the thesis, not the default


def test_every_command_takes_json():
    missing = [name for name, c in commands()
               if "--json" not in [o for p in c.params for o in getattr(p, "opts", [])]]  # fmt: skip
    assert not missing, f"commands without --json: {missing}"

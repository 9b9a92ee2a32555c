import json

import pytest

from octospar.cli.main import main
from octospar.params import preset


@pytest.fixture(scope="session")
def thesis():
    return preset("thesis")


@pytest.fixture
def cli(capsys):
    """Run ``octospar ARGS`` in-process; return (exit status, stdout, stderr)."""

    def run(*args):
        try:
            main(list(args))
            code = 0
        except SystemExit as exc:
            code = exc.code
        out, err = capsys.readouterr()
        return code, out, err

    return run


@pytest.fixture
def cli_json(cli):
    def run(*args):
        code, out, err = cli(*args, "--json")
        assert code == 0, err
        return json.loads(out)

    return run

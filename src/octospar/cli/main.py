"""``octospar``: the command line, a thin layer over the library. The commands that read a config take
``--config FILE`` and ``--preset NAME`` (default ``octospar``); every command exits 2 with one line on bad
input, naming the option as typed."""

from __future__ import annotations

import logging
import re
import sys

import typer
from pydantic import ValidationError

from octospar.cli import (  # noqa: F401  (register the commands)
    campaign_cmds,
    codesign_cmds,
    design_cmds,
    estimation_cmds,
    export_cmds,
    flight_cmds,
    inspect_cmds,
    plant_cmds,
    tune_cmds,
)
from octospar.cli.app import app
from octospar.errors import InputError
from octospar.params.config import describe_validation_error

#: library argument names and the command-line options that set them
OPTION_OF = {"duration_s": "--duration", "disturbance": "--disturbance", "geometry": "--geometry",
             "wrench": "--wrench", "dropout": "--dropout", "controller": "--controller", "out": "--out",
             "scheduler": "--scheduler", "storage": "--storage", "resume": "--resume", "sampler": "--sampler",
             "training": "--training", "preset": "--preset", "workers": "--workers",
             "probability": "--probability", "runs": "--runs"}  # fmt: skip


class _Stderr(logging.Handler):
    """The library's notices (``octospar`` logger, INFO and up) as one line each on the stderr of the moment
    (a progress bar or a test may have replaced it)."""

    def emit(self, record: logging.LogRecord) -> None:
        word = "warning" if record.levelno >= logging.WARNING else "note"
        sys.stderr.write(f"{word}: {record.getMessage()}\n")
        sys.stderr.flush()


def show_notices() -> None:
    """Print the library's notices (a long compile starting, no C compiler) on stderr; once per process."""
    log = logging.getLogger("octospar")
    if not any(isinstance(h, _Stderr) for h in log.handlers):
        log.addHandler(_Stderr())
        log.setLevel(logging.INFO)
        log.propagate = False


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the app; bad input becomes one line on stderr and exit status 2."""
    show_notices()
    try:
        code = app(args=argv, prog_name="octospar", standalone_mode=False)
    except InputError as exc:
        flag = OPTION_OF.get(exc.field or "")
        _fail(f"{flag}: {exc.detail}" if flag else str(exc))
    except ValidationError as exc:
        _fail(describe_validation_error(exc, "options"))
    except typer.Abort:
        sys.stderr.write("aborted\n")
        sys.exit(130)
    except Exception as exc:
        # Usage errors (bad option, missing argument) are click exceptions; typer may carry its
        # own copy of click, so recognise them by their interface rather than their class.
        if hasattr(exc, "format_message") and isinstance(getattr(exc, "exit_code", None), int):
            # "Invalid value for '--case': ..." as "--case: ...", like every other message; a parser's
            # ValueError reaches here through pydantic, which prefixes "Value error, "
            text = " ".join(exc.format_message().replace("Value error, ", "").split())
            _fail(re.sub(r"^Invalid value for '([^']+)': ", r"\1: ", text))
        raise
    sys.exit(code if isinstance(code, int) else 0)


def _fail(message: str) -> None:
    sys.stderr.write(f"error: {message}\n")
    sys.exit(2)

"""Exceptions that the command line turns into a one-line message and exit status 2."""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """Bad user input: a config value, a data file or an argument.

    The message must name the offending field, column or line; the CLI prints it on one line and
    exits with status 2. ``field`` names a function argument the error is about (library
    wording, e.g. ``duration_s``); the CLI shows it as the option that set it (``--duration``).
    """

    def __init__(self, message: str, field: str | None = None):
        super().__init__(f"{field}: {message}" if field else message)
        self.field = field
        self.detail = message


def read_input(path: str | Path, what: str) -> str:
    """The text of a user's file; a missing or unreadable one is an :class:`InputError` naming it.

    Parameters
    ----------
    what
        What the file is, for the message ("config", "vehicle file").
    """
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read {what} ({exc.strerror})") from None

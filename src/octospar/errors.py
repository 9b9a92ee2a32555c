"""Exceptions that the command line turns into a one-line message and exit status 2."""


class InputError(ValueError):
    """Bad user input: a config value, a data file or a command-line argument.

    The message must name the offending field, column or line; the CLI prints it on one
    line and exits with status 2.
    """

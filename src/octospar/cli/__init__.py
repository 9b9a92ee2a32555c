"""The ``octospar`` command line."""
